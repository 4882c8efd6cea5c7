# Floor harness: one scene in memory and its run (the scene and its checks,
# the packing, the shear run and its checkpoint, a binary collision, the
# kernels by name). The kernels reach the floors above through the registry's
# header alone (names, facts, make_kernel); the kernel library is private.
add_library(shearbench_harness checkpoint_format.cpp collision.cpp disordered_packing.cpp
                               memory_estimate.cpp packing.cpp scene_fields.cpp shear_run.cpp shear_scene.cpp stability.cpp)
target_include_directories(shearbench_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_harness PUBLIC shearbench_io shearbench_kernel_registry shearbench_reference
                                         PRIVATE shearbench_kernels shearbench_options)
