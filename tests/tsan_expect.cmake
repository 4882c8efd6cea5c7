# Runs tests/tsan_race_control.cpp in one mode and checks what ThreadSanitizer
# and Archer printed (cmake -DDRIVER=path -DMODE=racy|clean -P tsan_expect.cmake,
# with TSAN_OPTIONS and ARCHER_OPTIONS=verbose=1 set by the test).
#   racy:  exit status 66 (TSAN_OPTIONS exitcode=66), a data race reported in
#          lost_update_race: ThreadSanitizer sees a race inside an OpenMP region.
#   clean: exit status 0 and no report at all.
# Both: Archer announced itself, so OpenMP's barriers and atomics were known
# to ThreadSanitizer (without it, `clean` would report false races).
execute_process(COMMAND "${DRIVER}" "${MODE}" RESULT_VARIABLE status OUTPUT_VARIABLE output ERROR_VARIABLE output)
message("${output}")
if(NOT output MATCHES "Archer detected OpenMP application with TSan")
  message(FATAL_ERROR "Archer (libarcher.so) was not loaded by the OpenMP runtime: ThreadSanitizer cannot see "
                      "OpenMP's synchronisation. Is the test built with clang and libomp (CMake preset tsan)?")
endif()
if(MODE STREQUAL "racy")
  if(NOT status EQUAL 66)
    message(FATAL_ERROR "the racy pass exited with ${status}, not ThreadSanitizer's 66")
  endif()
  if(NOT output MATCHES "WARNING: ThreadSanitizer: data race")
    message(FATAL_ERROR "ThreadSanitizer did not report the lost update's data race")
  endif()
  if(NOT output MATCHES "lost_update_race")
    message(FATAL_ERROR "ThreadSanitizer reported a race, but not in lost_update_race")
  endif()
elseif(MODE STREQUAL "clean")
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "the synchronised variants exited with ${status}")
  endif()
  if(output MATCHES "ThreadSanitizer")
    message(FATAL_ERROR "ThreadSanitizer reported something for the synchronised variants")
  endif()
else()
  message(FATAL_ERROR "MODE is '${MODE}': it must be racy or clean")
endif()
