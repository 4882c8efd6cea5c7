# The suite's floors are enforced by the build (suite/CMakeLists.txt): a floor
# sees the headers of the floors below it and not those above. For each floor
# with one above it, two sources compiled against that floor's library alone,
# at test time: one that includes a header of its own floor and of the floor
# below (it must compile: the control), and one that includes a header of the
# floor above (it must fail, and for that reason: the header is not found).
# They are EXCLUDE_FROM_ALL, built by the tests through `cmake --build`, one at
# a time (RESOURCE_LOCK: one build tree).
set(floor_probe_dir ${CMAKE_CURRENT_BINARY_DIR}/probes)
# floor, a header of it, the floor below and one of its headers, the floor above and one of its headers
set(floor_probes
    "io|io/atomic_file.hpp|io|io/validate.hpp|harness|harness/shear_run.hpp"
    "harness|harness/shear_run.hpp|io|io/atomic_file.hpp|analysis|analysis/statistics.hpp"
    "analysis|analysis/statistics.hpp|harness|harness/shear_scene.hpp|formats|formats/scene_file.hpp"
    "formats|formats/scene_file.hpp|analysis|analysis/statistics.hpp|runs|runs/plan.hpp")
foreach(probe IN LISTS floor_probes)
  string(REPLACE "|" ";" fields "${probe}")
  list(GET fields 0 floor)
  list(GET fields 1 own_header)
  list(GET fields 3 below_header)
  list(GET fields 4 above)
  list(GET fields 5 above_header)
  file(WRITE ${floor_probe_dir}/${floor}_sees_below.cpp
       "#include <shearbench/${own_header}>\n#include <shearbench/${below_header}>\n")
  file(WRITE ${floor_probe_dir}/${floor}_reaches_up.cpp "#include <shearbench/${above_header}>\n")
  foreach(kind sees_below reaches_up)
    add_library(floor_probe_${floor}_${kind} OBJECT EXCLUDE_FROM_ALL ${floor_probe_dir}/${floor}_${kind}.cpp)
    target_link_libraries(floor_probe_${floor}_${kind} PRIVATE shearbench_${floor})
    add_test(NAME Floors.${floor}_${kind}
             COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target floor_probe_${floor}_${kind})
    set_tests_properties(Floors.${floor}_${kind} PROPERTIES RESOURCE_LOCK build_tree TIMEOUT 300
                                                          ENVIRONMENT LC_ALL=C)
  endforeach()
  # Fails for the one reason that the floor above's header is not on this floor's path.
  set_tests_properties(Floors.${floor}_reaches_up PROPERTIES
                       PASS_REGULAR_EXPRESSION "shearbench/${above_header}: No such file or directory")
endforeach()

# Above the kernels, only the registry's header is seen: not a kernel's own
# headers (kernels/ is the kernel library's private include path).
file(WRITE ${floor_probe_dir}/runs_reaches_a_kernel.cpp "#include <aos/aos_kernel.hpp>\n")
add_library(floor_probe_runs_reaches_a_kernel OBJECT EXCLUDE_FROM_ALL ${floor_probe_dir}/runs_reaches_a_kernel.cpp)
target_link_libraries(floor_probe_runs_reaches_a_kernel PRIVATE shearbench_runs)
add_test(NAME Floors.runs_reaches_a_kernel
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target floor_probe_runs_reaches_a_kernel)
set_tests_properties(Floors.runs_reaches_a_kernel PROPERTIES RESOURCE_LOCK build_tree TIMEOUT 300 ENVIRONMENT LC_ALL=C
                     PASS_REGULAR_EXPRESSION "aos/aos_kernel.hpp: No such file or directory")
