# Floor runs: resumable runs into folders (a shear run with its locks,
# checkpoints and signals; a rheology point) and studies, and the plan of a
# scene (kernel, threads and precision from the measured benchmarks).
add_library(shearbench_runs plan.cpp rheology_point.cpp rheology_study.cpp rheology_tables.cpp run_driver.cpp
                            study_runner.cpp)
target_include_directories(shearbench_runs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_runs PUBLIC shearbench_formats
                                      PRIVATE shearbench_build_info tomlplusplus::tomlplusplus
                                              shearbench_options)
