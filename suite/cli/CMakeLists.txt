# Floor cli: one file per command, which parses its options, calls the floors
# below and prints; main.cpp puts them together.
add_executable(shearbench
  main.cpp
  command_accuracy.cpp
  command_analyse.cpp
  command_collide.cpp
  command_crosscheck.cpp
  command_curves.cpp
  command_export_lammps.cpp
  command_figures.cpp
  command_kernels.cpp
  command_rheology.cpp
  command_scene.cpp
  command_shear.cpp
)
target_link_libraries(shearbench PRIVATE shearbench_runs shearbench_build_info CLI11::CLI11 shearbench_options)

# The planner's measured table beside the program (runs/plan.hpp,
# find_benchmark_table): the binary reads nothing from the source tree, and a
# build folder copied elsewhere keeps its table. Copied again when the main job
# rewrites it.
set(shearbench_benchmark_table ${CMAKE_SOURCE_DIR}/results/benchmarks.csv)
if(EXISTS ${shearbench_benchmark_table})
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/benchmarks.csv
                     COMMAND ${CMAKE_COMMAND} -E copy ${shearbench_benchmark_table} ${CMAKE_CURRENT_BINARY_DIR}/benchmarks.csv
                     DEPENDS ${shearbench_benchmark_table}
                     COMMENT "The planner's benchmark table beside shearbench")
  add_custom_target(shearbench_benchmark_table ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/benchmarks.csv)
  add_dependencies(shearbench shearbench_benchmark_table)
endif()
