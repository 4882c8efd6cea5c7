#pragma once
// One writer per output: an advisory lock (flock(2)) on a lock file, held for a
// run's lifetime, so that a second run into the same folder is refused instead
// of resuming the first's live checkpoint. The lock is released by the kernel
// when the process dies, however it dies; the lock file itself is removed on
// release, and so are the folders the lock had to create, when the run left
// them empty.

#include <filesystem>
#include <string>
#include <vector>

namespace shearbench {

class OutputLock {
 public:
  // Locks `folder`/`lock_name`, creating `folder` when missing. Throws
  // std::invalid_argument naming `what` (the output, e.g. "output folder D")
  // when another process holds the lock, std::runtime_error when the lock file
  // cannot be made.
  OutputLock(const std::filesystem::path& folder, const std::string& lock_name, const std::string& what);
  ~OutputLock() { release(); }
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  // Idempotent; called by the destructor, and by hand before std::exit.
  void release() noexcept;

 private:
  std::filesystem::path path_;
  std::vector<std::filesystem::path> created_;  // deepest first
  int fd_ = -1;
};

// The lock file of an output folder.
inline constexpr const char* kFolderLockName = ".shearbench.lock";

}  // namespace shearbench
