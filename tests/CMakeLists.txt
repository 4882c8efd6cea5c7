find_package(GTest REQUIRED)
include(GoogleTest)

# The fast subset that CI also runs under AddressSanitizer and
# UndefinedBehaviorSanitizer (scripts/sanitize.sh, label sanitize_subset): the
# model and its analytic solutions, the statistics, the contact schemes, every
# kernel against the oracle on 1 and 2 threads, the registry's facts, and a
# resumed study point.
set(SHEARBENCH_SANITIZE_SUBSET reference_test kinetic_theory_test statistics_test physics_test collision_test
                               contact_scheme_test kernel_crosscheck_test kernel_registry_test rheology_test)
# The subset that CI runs under ThreadSanitizer with clang and LLVM's OpenMP
# runtime (scripts/tsan.sh, label tsan_subset): every threaded kernel on 1 to 4
# threads at small N, and (SHEARBENCH_TSAN only) the race controls below.
set(SHEARBENCH_TSAN_SUBSET kernel_thread_count_test)
# ignore_noninstrumented_modules=1, as Archer asks: libomp itself is not
# instrumented, so ThreadSanitizer sees its internal locks and lock-free
# handshakes (the first parallel region's mutex set-up in libomp.so, reported
# as a race between pthread_mutex_init and pthread_mutex_lock) without their
# order; Archer reports to ThreadSanitizer what the OpenMP constructs
# synchronise, which is what the project's code relies on. Accesses made by
# the project's own (instrumented) code are all still checked. exitcode=66:
# the status a report leaves, which the negative control checks.
set(SHEARBENCH_TSAN_OPTIONS "ignore_noninstrumented_modules=1:exitcode=66")

# One executable per area; each test case is registered with ctest separately.
function(shearbench_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} shearbench_options GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(labels "")
  if(name IN_LIST SHEARBENCH_SANITIZE_SUBSET)
    set(labels LABELS sanitize_subset)
  elseif(name IN_LIST SHEARBENCH_TSAN_SUBSET)
    set(labels LABELS tsan_subset)
  endif()
  set(environment "")
  if(SHEARBENCH_TSAN)
    set(environment ENVIRONMENT "TSAN_OPTIONS=${SHEARBENCH_TSAN_OPTIONS}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ${labels} ${environment})
endfunction()

shearbench_test(reference_test SOURCES reference_test.cpp LIBS shearbench_reference)
shearbench_test(kinetic_theory_test SOURCES kinetic_theory_test.cpp LIBS shearbench_reference)
shearbench_test(statistics_test SOURCES statistics_test.cpp LIBS shearbench_suite)
shearbench_test(rheology_test SOURCES rheology_test.cpp LIBS shearbench_suite shearbench_build_info
                                                           nlohmann_json::nlohmann_json)
target_compile_definitions(rheology_test PRIVATE SHEARBENCH_VERSION="${PROJECT_VERSION}")
shearbench_test(rheology_table_test SOURCES rheology_table_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(rheology_table_test PRIVATE SHEARBENCH_EXECUTABLE="$<TARGET_FILE:shearbench>"
                                                       SHEARBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(rheology_table_test shearbench)
shearbench_test(physics_test SOURCES physics_test.cpp LIBS shearbench_physics)
shearbench_test(packing_test SOURCES packing_test.cpp LIBS shearbench_suite)
shearbench_test(collision_test SOURCES collision_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(contact_scheme_test SOURCES contact_scheme_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(shear_test SOURCES shear_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(cli_test SOURCES cli_test.cpp LIBS shearbench_kernels shearbench_suite nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE SHEARBENCH_EXECUTABLE="$<TARGET_FILE:shearbench>"
                                           SHEARBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(cli_test shearbench)
shearbench_test(bad_input_test SOURCES bad_input_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(bad_input_test PRIVATE SHEARBENCH_EXECUTABLE="$<TARGET_FILE:shearbench>")
add_dependencies(bad_input_test shearbench)
shearbench_test(file_safety_test SOURCES file_safety_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(file_safety_test PRIVATE SHEARBENCH_EXECUTABLE="$<TARGET_FILE:shearbench>")
add_dependencies(file_safety_test shearbench)
shearbench_test(openmp_defaults_test SOURCES openmp_defaults_test.cpp LIBS shearbench_suite nlohmann_json::nlohmann_json)
target_compile_definitions(openmp_defaults_test PRIVATE SHEARBENCH_EXECUTABLE="$<TARGET_FILE:shearbench>")
add_dependencies(openmp_defaults_test shearbench)
shearbench_test(kernel_crosscheck_test SOURCES kernel_crosscheck_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(kernel_registry_test SOURCES kernel_registry_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(kernel_race_test SOURCES kernel_race_test.cpp LIBS shearbench_kernels shearbench_suite shearbench_race_variants)
shearbench_test(kernel_thread_count_test SOURCES kernel_thread_count_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(kernel_phase_times_test SOURCES kernel_phase_times_test.cpp LIBS shearbench_kernels shearbench_suite)
# A kernel-internal part (kernels/common/), tested on its own.
shearbench_test(cell_sort_test SOURCES cell_sort_test.cpp LIBS shearbench_kernels)
target_include_directories(cell_sort_test PRIVATE ${CMAKE_SOURCE_DIR}/kernels)
shearbench_test(team_policy_test SOURCES team_policy_test.cpp LIBS shearbench_kernels)
target_include_directories(team_policy_test PRIVATE ${CMAKE_SOURCE_DIR}/kernels)
shearbench_test(list_chassis_test SOURCES list_chassis_test.cpp LIBS shearbench_kernels)
target_include_directories(list_chassis_test PRIVATE ${CMAKE_SOURCE_DIR}/kernels)

# The ThreadSanitizer run's controls (tests/tsan_race_control.cpp): a pass with
# a deliberate lost-update race, which ThreadSanitizer must report, and the
# benchmarks' synchronised variants, which it must not.
if(SHEARBENCH_TSAN)
  add_executable(tsan_race_control tsan_race_control.cpp)
  target_link_libraries(tsan_race_control PRIVATE shearbench_kernels shearbench_suite shearbench_race_variants shearbench_options)
  foreach(mode racy clean)
    add_test(NAME ThreadSanitizer.RaceControl_${mode}
             COMMAND ${CMAKE_COMMAND} -DDRIVER=$<TARGET_FILE:tsan_race_control> -DMODE=${mode}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/tsan_expect.cmake)
    set_tests_properties(ThreadSanitizer.RaceControl_${mode} PROPERTIES
                         TIMEOUT 120 LABELS tsan_subset
                         ENVIRONMENT "TSAN_OPTIONS=${SHEARBENCH_TSAN_OPTIONS};ARCHER_OPTIONS=verbose=1")
  endforeach()
  list(APPEND SHEARBENCH_TSAN_SUBSET tsan_race_control)
endif()

# shearbench-lammps against the suite (built only when LAMMPS was found). The
# 2-rank cases run the driver under mpirun from inside the test; as root (CI
# containers) the test sets OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# on that command itself (lammps/lammps_support.cpp), because gtest_discover_tests
# splits a two-variable ENVIRONMENT property into two properties.
if(TARGET shearbench-lammps)
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_library(shearbench_lammps_test_support STATIC lammps/lammps_support.cpp)
  target_include_directories(shearbench_lammps_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(shearbench_lammps_test_support PUBLIC shearbench_physics PRIVATE shearbench_options)
  target_compile_definitions(shearbench_lammps_test_support PRIVATE
    SHEARBENCH_LAMMPS_DRIVER="$<TARGET_FILE:shearbench-lammps>"
    SHEARBENCH_MPIEXEC="${MPIEXEC_EXECUTABLE}"
    SHEARBENCH_LAMMPS_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/lammps_work")
  target_compile_definitions(shearbench_lammps_test_support PUBLIC
    SHEARBENCH_LAMMPS_EXAMPLES="${PROJECT_SOURCE_DIR}/suite/lammps/examples")
  foreach(name lammps_collision_test lammps_driver_test lammps_shear_test lammps_stress_test)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE shearbench_lammps_test_support shearbench_kernels shearbench_suite
                                          shearbench_options GTest::gtest_main)
    add_dependencies(${name} shearbench-lammps)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 300 LABELS lammps)
  endforeach()
endif()
shearbench_test(scene_test SOURCES scene_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(scene_fields_test SOURCES scene_fields_test.cpp LIBS shearbench_suite)
target_compile_definitions(scene_test PRIVATE SHEARBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
shearbench_test(stability_test SOURCES stability_test.cpp LIBS shearbench_suite)
shearbench_test(float_precision_test SOURCES float_precision_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(kernel_statistics_test SOURCES kernel_statistics_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(kernel_fault_test SOURCES kernel_fault_test.cpp LIBS shearbench_kernels shearbench_suite)
shearbench_test(kernel_resume_test SOURCES kernel_resume_test.cpp LIBS shearbench_kernels shearbench_suite)

# Python tests of the files the suite writes, read with the field's own readers
# (pandas, ASE), and of the scripts. Debian's interpreter, which sees python3-pandas,
# python3-ase and python3-scipy (scripts/setup.sh), rather than a pyenv or venv python3 earlier in PATH.
find_program(SHEARBENCH_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SHEARBENCH_PYTHON3)
  find_program(SHEARBENCH_PYTHON3 NAMES python3 REQUIRED)
endif()
add_test(NAME csv_format_test
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/csv_format_test.py $<TARGET_FILE:shearbench>
                 ${CMAKE_SOURCE_DIR}/results)
set_tests_properties(csv_format_test PROPERTIES TIMEOUT 300)
add_test(NAME xyz_dump_test COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/xyz_dump_test.py
                                    $<TARGET_FILE:shearbench>)
set_tests_properties(xyz_dump_test PROPERTIES TIMEOUT 300)
# The scripts' tests import the package scripts/shearbench_reports and run its
# modules (python3 -m); the reports that run shearbench get this build's from
# SHEARBENCH, never a path of their own.
add_test(NAME Scripts.BenchCompareFindsAKnownGapAndFlagsNoise
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/bench_compare_test.py)
add_test(NAME Scripts.BenchReportRangesRanksAndMachineState
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/bench_report_test.py)
add_test(NAME Scripts.LammpsReportNamesRevisionLoadAndRepeatRange
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/lammps_report_test.py)
add_test(NAME Scripts.TradeoffReportResolvesAKnownDifference
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tradeoff_report_test.py)
add_test(NAME Scripts.BenchUnderLoadReportFindsTheSlowerSide
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/bench_under_load_report_test.py)
add_test(NAME Scripts.TransitionReportFindsAKnownJump
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/transition_report_test.py)
add_test(NAME Scripts.MuOfIReportRecoversAKnownFrictionLaw
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/mu_of_i_report_test.py)
add_test(NAME Scripts.LammpsObservablesFindsAKnownOffsetWithTheSuitesStatistics
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/lammps_observables_test.py
                 $<TARGET_FILE:shearbench>)
set_tests_properties(Scripts.LammpsObservablesFindsAKnownOffsetWithTheSuitesStatistics PROPERTIES TIMEOUT 300)
add_test(NAME Scripts.AtomicWriteLeavesAReadableFileAndNoTemporary
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/atomic_write_test.py)
add_test(NAME Scripts.RunSeriesReadsBothFormatsUnderOneSetOfNames
         COMMAND ${SHEARBENCH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_series_test.py)
set_tests_properties(Scripts.BenchCompareFindsAKnownGapAndFlagsNoise Scripts.BenchReportRangesRanksAndMachineState
                     Scripts.LammpsReportNamesRevisionLoadAndRepeatRange Scripts.TradeoffReportResolvesAKnownDifference
                     Scripts.BenchUnderLoadReportFindsTheSlowerSide Scripts.TransitionReportFindsAKnownJump
                     Scripts.MuOfIReportRecoversAKnownFrictionLaw
                     Scripts.LammpsObservablesFindsAKnownOffsetWithTheSuitesStatistics
                     Scripts.AtomicWriteLeavesAReadableFileAndNoTemporary
                     Scripts.RunSeriesReadsBothFormatsUnderOneSetOfNames
                     PROPERTIES ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/scripts;SHEARBENCH=$<TARGET_FILE:shearbench>")

add_subdirectory(floors)

add_custom_target(sanitize_subset DEPENDS ${SHEARBENCH_SANITIZE_SUBSET})
add_custom_target(tsan_subset DEPENDS ${SHEARBENCH_TSAN_SUBSET})
