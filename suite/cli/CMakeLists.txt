add_executable(shearbench
  main.cpp
  command_accuracy.cpp
  command_collide.cpp
  command_crosscheck.cpp
  command_curves.cpp
  command_export_lammps.cpp
  command_figures.cpp
  command_kernels.cpp
  command_rheology.cpp
  command_scene.cpp
  command_shear.cpp
  output_lock.cpp
  shear_execution.cpp
  json_output.cpp
)
target_link_libraries(shearbench PRIVATE shearbench_suite shearbench_build_info CLI11::CLI11 nlohmann_json::nlohmann_json shearbench_options)
# The flags every project source is compiled with: CMake's for the build type
# (CMAKE_CXX_FLAGS_RELEASE: the variable's suffix is upper case) and the
# project's own (shearbench_options: warnings, -march=native, sanitizers).
string(TOUPPER "${CMAKE_BUILD_TYPE}" shearbench_build_type)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${shearbench_build_type}}" shearbench_cmake_flags)
target_compile_definitions(shearbench PRIVATE "SHEARBENCH_CXX_FLAGS=\"${shearbench_cmake_flags} $<JOIN:$<TARGET_PROPERTY:shearbench_options,INTERFACE_COMPILE_OPTIONS>, >\""
                                              SHEARBENCH_VERSION="${PROJECT_VERSION}"
                                              SHEARBENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                                              SHEARBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
