add_library(shearbench_kernels
  registry.cpp
  common/lees_edwards_cells.cpp
  common/list_system.cpp
  common/setup_check.cpp
  oracle/oracle_kernel.cpp
  aos/aos_kernel.cpp
  cells_coloured/coloured_cell_kernel.cpp
  cells_coloured/coloured_grid.cpp
  soa/soa_kernel.cpp
  simd/simd_kernel.cpp
)
# soa: the pair loop vectorises only without errno semantics for sqrt, and uses
# whole AVX-512 vectors where the target has them (GCC prefers 256 bits). The
# same for the list kernels' step loops (kick, drift), shared by soa and simd.
set_source_files_properties(soa/soa_kernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-mprefer-vector-width=512")
set_source_files_properties(common/list_system.cpp PROPERTIES COMPILE_OPTIONS "-mprefer-vector-width=512")
target_include_directories(shearbench_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearbench_kernels PUBLIC shearbench_physics OpenMP::OpenMP_CXX PRIVATE shearbench_options)
