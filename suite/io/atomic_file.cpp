#include <shearbench/io/atomic_file.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

#include <fmt/format.h>

namespace shearbench {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, int error) {
  throw std::runtime_error(fmt::format("cannot write {}: {}", path.string(), std::strerror(error)));
}

// Follows a chain of symbolic links, dangling ones included, to the path they
// finally name, so that the file written is the link's target.
std::filesystem::path resolve_links(const std::filesystem::path& given) {
  std::filesystem::path path = given;
  for (int hop = 0; hop < 40; ++hop) {
    std::error_code error;
    if (!std::filesystem::is_symlink(std::filesystem::symlink_status(path, error))) return path;
    const std::filesystem::path target = std::filesystem::read_symlink(path, error);
    if (error) fail(path, error.value());
    path = target.is_absolute() ? target : path.parent_path() / target;
  }
  fail(given, ELOOP);
}

// All of `contents` to `fd`, through partial writes and interruptions.
void write_all(int fd, std::string_view contents, const std::filesystem::path& path) {
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      ::close(fd);
      fail(path, error);
    }
    done += static_cast<std::size_t>(n);
  }
}

// A device, FIFO or terminal is written in place: renaming a file over it would
// replace the node.
void write_through(const std::filesystem::path& path, std::string_view contents) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) fail(path, errno);
  write_all(fd, contents, path);
  if (::close(fd) != 0) fail(path, errno);
}

// `<name>.tmp.<pid>[.<n>]` of a process that no longer runs is a leftover of a killed
// write; a live process's own temporary is left alone.
void remove_stale_temporaries(const std::filesystem::path& target) {
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : ".";
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code error;
  for (std::filesystem::directory_iterator entry(folder, error), end; !error && entry != end; entry.increment(error)) {
    const std::string name = entry->path().filename().string();
    if (!name.starts_with(prefix) || name.size() == prefix.size()) continue;
    // PID, or PID.N (a thread's write).
    pid_t pid = 0;
    const char* first = name.data() + prefix.size();
    const char* last = name.data() + name.size();
    const auto [at, parsed] = std::from_chars(first, last, pid);
    if (parsed != std::errc() || pid <= 0 || pid == ::getpid()) continue;
    if (at != last) {
      unsigned serial = 0;
      const auto [serial_end, serial_parsed] = std::from_chars(at + 1, last, serial);
      if (*at != '.' || serial_parsed != std::errc() || serial_end != last) continue;
    }
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code ignored;
    std::filesystem::remove(entry->path(), ignored);
  }
}

void write_replacing(const std::filesystem::path& target, std::string_view contents, const struct stat* existing) {
  if (target.has_parent_path()) {
    std::error_code error;
    std::filesystem::create_directories(target.parent_path(), error);
    if (error) fail(target, error.value());
  }
  remove_stale_temporaries(target);
  // Unique to this write, so that threads writing at once cannot share one.
  static std::atomic<unsigned> serial{0};
  std::filesystem::path temporary = target;
  temporary += fmt::format(".tmp.{}.{}", ::getpid(), serial++);
  ::unlink(temporary.c_str());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail(target, errno);
  // A replaced file keeps its permissions.
  if (existing != nullptr) (void)::fchmod(fd, existing->st_mode & 07777);
  try {
    write_all(fd, contents, target);
  } catch (...) {
    ::unlink(temporary.c_str());
    throw;
  }
  const bool synced = ::fsync(fd) == 0;
  const int sync_error = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced || !closed) {
    const int error = !synced ? sync_error : errno;
    ::unlink(temporary.c_str());
    fail(target, error);
  }
  if (::rename(temporary.c_str(), target.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error(
        fmt::format("cannot rename {} to {}: {}", temporary.string(), target.string(), std::strerror(error)));
  }
}

}  // namespace

void require_output_path(std::string_view what, const std::filesystem::path& path) {
  if (path.empty()) {
    throw std::invalid_argument(
        fmt::format("{} = \"\" is empty: it must name a file or folder (\".\" for the current folder)", what));
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view contents) {
  require_output_path("output path", path);
  struct stat status {};
  if (::stat(path.c_str(), &status) == 0) {
    if (S_ISDIR(status.st_mode)) {
      throw std::invalid_argument(fmt::format("cannot write {}: it is a folder, not a file", path.string()));
    }
    if (!S_ISREG(status.st_mode)) {
      write_through(path, contents);
      return;
    }
    write_replacing(resolve_links(path), contents, &status);
    return;
  }
  if (errno != ENOENT) fail(path, errno);
  write_replacing(resolve_links(path), contents, nullptr);
}

}  // namespace shearbench
