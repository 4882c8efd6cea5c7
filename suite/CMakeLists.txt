# The suite in floors (README.md, "Layout"): each a library that links only the
# floors below it, so that an include against the direction does not compile
# (each floor's headers are on the include path of the floors above it alone;
# tests/floors checks it). From the bottom:
#   io        files, locks, signals, input checks, the process's OpenMP settings
#   harness   one scene in memory and its run: packing, the shear run, collisions, the kernels by name
#   analysis  numbers from results, without files: statistics, fits, order, bands, accuracy
#   formats   the files the suite reads and writes: scene files, summaries, dumps, LAMMPS data
#   runs      resumable runs into folders and studies, and the plan of a scene
#   cli       one file per command: parses, calls, prints
add_subdirectory(build_info)
add_subdirectory(io)
add_subdirectory(harness)
add_subdirectory(analysis)
add_subdirectory(formats)
add_subdirectory(runs)

# Every floor, for the benchmarks and the tests.
add_library(shearbench_suite INTERFACE)
target_link_libraries(shearbench_suite INTERFACE shearbench_runs)

add_subdirectory(cli)
add_subdirectory(bench)
