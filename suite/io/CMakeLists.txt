# Floor io: files (atomic writes, whole reads), output locks, the stop flag of
# SIGINT/SIGTERM, input checks with their messages, the process's OpenMP
# settings, progress on a terminal. Links nothing of the suite.
add_library(shearbench_io atomic_file.cpp openmp_defaults.cpp output_lock.cpp program_location.cpp progress.cpp read_file.cpp
                          validate.cpp)
target_include_directories(shearbench_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_io PUBLIC fmt::fmt PRIVATE shearbench_options)
