# The kernel contract (include/: the Kernel interface, KernelSetup, the state
# types): what the harness's public headers speak in.
add_library(shearbench_kernel_contract INTERFACE)
target_include_directories(shearbench_kernel_contract INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_kernel_contract INTERFACE shearbench_physics)

# The registry's header (registry/include: names, facts, make_kernel), which
# the floors above the kernels read the kernels through: it speaks in the
# kernel contract only.
add_library(shearbench_kernel_registry INTERFACE)
target_include_directories(shearbench_kernel_registry INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/registry/include)
target_link_libraries(shearbench_kernel_registry INTERFACE shearbench_kernel_contract)

# The kernels and the registry's definitions: every kernel folder's sources, so
# that a new kernel is its folder and its line in registry.cpp (README.md,
# "Adding a kernel"). The harness links this privately: no floor above the
# kernels includes a kernel's own headers (the folder is not on their include
# path); the benchmarks and the tests link it themselves.
file(GLOB shearbench_kernel_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(shearbench_kernels registry.cpp ${shearbench_kernel_sources})
# soa: the pair loop vectorises only without errno semantics for sqrt, and uses
# whole AVX-512 vectors where the target has them (GCC prefers 256 bits). The
# same for the list kernels' step loops (kick, drift), shared by soa and simd.
set_source_files_properties(soa/soa_kernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-mprefer-vector-width=512")
set_source_files_properties(common/list_system.cpp PROPERTIES COMPILE_OPTIONS "-mprefer-vector-width=512")
target_include_directories(shearbench_kernels PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shearbench_kernels PUBLIC shearbench_kernel_registry OpenMP::OpenMP_CXX
                                         PRIVATE shearbench_options)
