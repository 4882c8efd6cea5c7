#pragma once
// Where this program's own file is, so that what the build puts beside it (the
// planner's benchmark table) is found wherever the build folder is, and never
// through the source tree it was built from.

#include <filesystem>

namespace shearbench {

// The folder of the running executable (/proc/self/exe), or an empty path when
// the system does not say.
[[nodiscard]] std::filesystem::path program_directory();

}  // namespace shearbench
