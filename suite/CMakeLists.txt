add_library(shearbench_suite
  src/atomic_file.cpp
  src/checkpoint_format.cpp
  src/accuracy_study.cpp
  src/shear_accuracy.cpp
  src/collision.cpp
  src/configuration_dump.cpp
  src/constitutive_fit.cpp
  src/convergence.cpp
  src/kernel_catalogue.cpp
  src/disordered_packing.cpp
  src/lammps_export.cpp
  src/memory_estimate.cpp
  src/openmp_defaults.cpp
  src/packing.cpp
  src/plan.cpp
  src/read_file.cpp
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
# The kernel library is private: the harness's headers speak in the kernel
# contract only, and its users reach the kernels through kernel_catalogue.hpp.
target_link_libraries(shearbench_suite PUBLIC shearbench_kernel_contract shearbench_reference fmt::fmt
                                       PRIVATE shearbench_kernels tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                                       PRIVATE shearbench_options shearbench_build_info)
# A point's summary.json names the version and revision of every build that ran it.
set_source_files_properties(src/rheology_point.cpp PROPERTIES COMPILE_DEFINITIONS
                            SHEARBENCH_VERSION="${PROJECT_VERSION}")

add_subdirectory(build_info)
add_subdirectory(cli)
add_subdirectory(bench)
