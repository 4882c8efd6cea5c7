# The physics every kernel shares: contact laws, the Lees-Edwards box, the
# integrator's per-particle update and the canonical system state. Header-only so
# that kernels inline it into their inner loops.
add_library(shearbench_physics INTERFACE)
target_include_directories(shearbench_physics INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_physics INTERFACE Eigen3::Eigen)
