find_package(benchmark REQUIRED)
add_executable(shearbench_bench kernel_bench.cpp)
target_link_libraries(shearbench_bench PRIVATE shearbench_kernels shearbench_suite shearbench_build_info benchmark::benchmark shearbench_options)


# Race-avoidance variants of the contact pass's force accumulation: header-only,
# for the benchmarks and their test (tests/kernel_race_test.cpp), not part of any kernel.
add_library(shearbench_race_variants INTERFACE)
target_include_directories(shearbench_race_variants INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/race_variants/include)
target_link_libraries(shearbench_race_variants INTERFACE shearbench_physics OpenMP::OpenMP_CXX)

# The race-avoidance variants side by side; checks every variant against the
# serial reference before timing.
add_executable(shearbench_race_bench race_bench.cpp)
target_link_libraries(shearbench_race_bench PRIVATE shearbench_suite shearbench_build_info shearbench_race_variants benchmark::benchmark
                                                    shearbench_options)
