# The git revision recorded in every output (--version, summary.json, benchmark
# context), found at build time, not at configure time: an incremental build
# after a commit must not label its results with the revision it was configured
# at. The generated source is rewritten only when the revision changes, so an
# unchanged tree relinks nothing.
set(revision_source ${CMAKE_CURRENT_BINARY_DIR}/git_revision.cpp)
add_custom_target(shearbench_git_revision_source
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${revision_source}
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/write_git_revision.cmake
                  BYPRODUCTS ${revision_source}
                  VERBATIM)
add_library(shearbench_build_info STATIC ${revision_source})
add_dependencies(shearbench_build_info shearbench_git_revision_source)
target_include_directories(shearbench_build_info PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
