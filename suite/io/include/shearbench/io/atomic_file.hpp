#pragma once
// Results are written whole or not at all: to a temporary file beside the
// target, flushed, then renamed over it (rename is atomic on POSIX).
//
// What the target is decides how:
// - a regular file, or a name not yet taken: temporary `<name>.tmp.<pid>.<n>`
//   in the target's folder (n counts this process's writes), renamed onto it (keeping an existing file's permissions);
//   missing folders above it are created only now, when there is something to
//   write;
// - a symbolic link: followed to its final target, which is then written as
//   above, so the link stays a link;
// - anything else (a device such as /dev/null, a FIFO, a terminal): written
//   through in place, since renaming would replace the node with a file.
// Temporaries `<name>.tmp.<pid>[.<n>]` of processes no longer alive (a run that
// was killed) are removed when `<name>` is next written.

#include <filesystem>
#include <string_view>

namespace shearbench {

// Throws std::invalid_argument for an empty path, and std::runtime_error naming
// the path and the system's reason when the file cannot be written completely
// (a full disk, a full device, a closed pipe).
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

// Throws std::invalid_argument naming `what` (an option or a key) when an output
// path is empty: an empty path would otherwise mean the current folder.
void require_output_path(std::string_view what, const std::filesystem::path& path);

}  // namespace shearbench
