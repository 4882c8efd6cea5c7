#include <shearbench/io/output_lock.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace shearbench {
namespace {

std::string holder_of(const std::filesystem::path& lock_file) {
  std::ifstream file(lock_file);
  long long pid = 0;
  return file >> pid && pid > 0 ? fmt::format(", process {},", pid) : std::string();
}

}  // namespace

OutputLock::OutputLock(const std::filesystem::path& folder, const std::string& lock_name, const std::string& what) {
  const std::filesystem::path dir = folder.empty() ? std::filesystem::path(".") : folder;
  if (std::filesystem::exists(dir) && !std::filesystem::is_directory(dir)) {
    throw std::invalid_argument(fmt::format("{}: {} is not a folder", what, dir.string()));
  }
  for (std::filesystem::path missing = dir; !missing.empty() && !std::filesystem::exists(missing);
       missing = missing.parent_path()) {
    created_.push_back(missing);
    if (!missing.has_parent_path() || missing.parent_path() == missing) break;
  }
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    release();
    throw std::runtime_error(fmt::format("cannot create folder {} for {}: {}", dir.string(), what, error.message()));
  }
  path_ = dir / lock_name;
  // The holder before us removes the file when it is done; if it did so between
  // our open and our lock, we hold a lock on a file no longer there: retry.
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ < 0) {
      const int code = errno;
      release();
      throw std::runtime_error(fmt::format("cannot create lock file {}: {}", path_.string(), std::strerror(code)));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int code = errno;
      ::close(fd_);
      fd_ = -1;
      const std::filesystem::path held = path_;
      path_.clear();  // not ours to remove
      release();
      if (code == EWOULDBLOCK) {
        throw std::invalid_argument(fmt::format(
            "{} is in use by another shearbench run{} which holds the lock {}: wait for that run to finish, or "
            "write elsewhere",
            what, holder_of(held), held.string()));
      }
      throw std::runtime_error(fmt::format("cannot lock {}: {}", held.string(), std::strerror(code)));
    }
    struct stat opened {
    }, named{};
    if (::fstat(fd_, &opened) == 0 && ::stat(path_.c_str(), &named) == 0 && opened.st_dev == named.st_dev &&
        opened.st_ino == named.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd_, 0) == 0) (void)!::write(fd_, pid.data(), pid.size());
      return;
    }
    ::close(fd_);
    fd_ = -1;
  }
  const std::filesystem::path held = path_;
  path_.clear();
  release();
  throw std::runtime_error(fmt::format("cannot lock {}: it keeps being replaced", held.string()));
}

void OutputLock::release() noexcept {
  if (fd_ >= 0) {
    // Removed while still locked, so that no one locks the old file after us.
    ::unlink(path_.c_str());
    ::close(fd_);
    fd_ = -1;
  }
  for (const std::filesystem::path& dir : created_) {
    std::error_code ignored;
    std::filesystem::remove(dir, ignored);  // only when empty
  }
  created_.clear();
}

}  // namespace shearbench
