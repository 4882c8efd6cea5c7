#include <shearbench/io/program_location.hpp>

#include <system_error>

namespace shearbench {

std::filesystem::path program_directory() {
  std::error_code error;
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path() : program.parent_path();
}

}  // namespace shearbench
