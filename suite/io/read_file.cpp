#include <shearbench/io/read_file.hpp>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace shearbench {

std::string read_file_whole(const std::filesystem::path& path, std::string_view what) {
  const auto refuse = [&](std::string_view reason) {
    throw std::invalid_argument(fmt::format("{} {} cannot be read: {}", what, path.string(), reason));
  };
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error) refuse(error.message());
  if (std::filesystem::is_directory(status)) refuse("it is a folder");
  errno = 0;
  std::ifstream file(path, std::ios::binary);
  if (!file) refuse(errno != 0 ? std::strerror(errno) : "it cannot be opened");
  std::string bytes;
  try {
    bytes.assign(std::istreambuf_iterator<char>(file), {});
  } catch (const std::exception&) {
    // libstdc++ throws from underflow on a failed read(2); errno still holds why.
    refuse(errno != 0 ? std::strerror(errno) : "reading failed");
  }
  if (file.bad()) refuse(errno != 0 ? std::strerror(errno) : "reading failed");
  return bytes;
}

}  // namespace shearbench
