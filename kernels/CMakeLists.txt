add_library(shearbench_kernels
  registry.cpp
  oracle/oracle_kernel.cpp
  aos/aos_kernel.cpp
  aos/lees_edwards_cells.cpp
)
target_include_directories(shearbench_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearbench_kernels PUBLIC shearbench_physics OpenMP::OpenMP_CXX PRIVATE shearbench_options)
