#include <shearbench/build_info/build_facts.hpp>

// The values are given by CMake (suite/build_info/CMakeLists.txt), to this one
// file: a change of flags recompiles it alone.
namespace shearbench {

const char* project_version() noexcept { return SHEARBENCH_VERSION; }
const char* build_type() noexcept { return SHEARBENCH_BUILD_TYPE; }
const char* cxx_flags() noexcept { return SHEARBENCH_CXX_FLAGS; }

}  // namespace shearbench
