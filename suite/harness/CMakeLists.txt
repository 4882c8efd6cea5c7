# Floor harness: one scene in memory and its run (the scene and its checks,
# the packing, the shear run and its checkpoint, a binary collision, the
# kernels by name). The kernel library is private: the harness's headers speak
# in the kernel contract only, and its users reach the kernels through
# kernel_catalogue.hpp.
add_library(shearbench_harness checkpoint_format.cpp collision.cpp disordered_packing.cpp kernel_catalogue.cpp
                               memory_estimate.cpp packing.cpp shear_run.cpp shear_scene.cpp stability.cpp)
target_include_directories(shearbench_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_harness PUBLIC shearbench_io shearbench_kernel_contract shearbench_reference
                                         PRIVATE shearbench_kernels shearbench_options)
