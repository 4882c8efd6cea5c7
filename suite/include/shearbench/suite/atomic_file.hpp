#pragma once
// Results are written whole or not at all: to a temporary file beside the
// target, flushed, then renamed over it (rename is atomic on POSIX).

#include <filesystem>
#include <string_view>

namespace shearbench {

// Throws std::runtime_error naming the path when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace shearbench
