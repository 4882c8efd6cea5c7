#pragma once
// Reading an input file whole, with errors that name it: the standard library's
// own ("basic_filebuf::underflow error reading the file") name neither the file
// nor what it was for.

#include <filesystem>
#include <string>
#include <string_view>

namespace shearbench {

// The file's bytes. Throws std::invalid_argument "<what> <path> cannot be read:
// <reason>" for a path that is missing, a folder, or a file whose reading fails
// part way (an I/O error, a file the system will not read).
[[nodiscard]] std::string read_file_whole(const std::filesystem::path& path, std::string_view what);

}  // namespace shearbench
