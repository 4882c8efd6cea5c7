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
add_library(shearbench_build_info STATIC ${revision_source} build_facts.cpp)
add_dependencies(shearbench_build_info shearbench_git_revision_source)
target_include_directories(shearbench_build_info PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The flags every project source is compiled with: CMake's for the build type
# (CMAKE_CXX_FLAGS_RELEASE: the variable's suffix is upper case) and the
# project's own (shearbench_options: warnings, -march=native, sanitizers).
string(TOUPPER "${CMAKE_BUILD_TYPE}" shearbench_build_type)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${shearbench_build_type}}" shearbench_cmake_flags)
target_compile_definitions(shearbench_build_info
  PRIVATE "SHEARBENCH_CXX_FLAGS=\"${shearbench_cmake_flags} $<JOIN:$<TARGET_PROPERTY:shearbench_options,INTERFACE_COMPILE_OPTIONS>, >\""
          SHEARBENCH_VERSION="${PROJECT_VERSION}" SHEARBENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(shearbench_build_info PRIVATE shearbench_options)
