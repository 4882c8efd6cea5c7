add_library(shearbench_suite
  src/atomic_file.cpp
  src/checkpoint_format.cpp
  src/accuracy_study.cpp
  src/shear_accuracy.cpp
  src/collision.cpp
  src/configuration_dump.cpp
  src/constitutive_fit.cpp
  src/convergence.cpp
  src/disordered_packing.cpp
  src/lammps_export.cpp
  src/memory_estimate.cpp
  src/packing.cpp
  src/plan.cpp
  src/order_parameter.cpp
  src/progress.cpp
  src/rheology_point.cpp
  src/rheology_study.cpp
  src/scene_file.cpp
  src/shear_run.cpp
  src/shear_band.cpp
  src/shear_scene.cpp
  src/stability.cpp
  src/statistics.cpp
  src/validate.cpp
)
target_include_directories(shearbench_suite PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_suite PUBLIC shearbench_kernels shearbench_reference fmt::fmt
                                       PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                                       PRIVATE shearbench_options)

add_subdirectory(cli)
add_subdirectory(bench)
