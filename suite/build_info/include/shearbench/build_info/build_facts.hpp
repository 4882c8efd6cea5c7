#pragma once
// What this build is: the project's version, CMake's build type and the flags
// every project source was compiled with (CMake's for the build type and the
// project's own: warnings, -march=native, sanitizers). Recorded in every
// output that names its build (--version, summary.json, benchmark context).

namespace shearbench {

[[nodiscard]] const char* project_version() noexcept;
[[nodiscard]] const char* build_type() noexcept;
[[nodiscard]] const char* cxx_flags() noexcept;

}  // namespace shearbench
