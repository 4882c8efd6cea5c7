#pragma once
// Turns SIGINT and SIGTERM into a request to stop at the next step boundary, so
// that a long run can write its checkpoint before it exits. Restores the
// previous handlers when it goes out of scope.

#include <atomic>
#include <csignal>

namespace shearbench {

class StopOnSignal {
 public:
  explicit StopOnSignal(bool enabled) : enabled_(enabled) {
    if (!enabled_) return;
    flag().store(false);
    previous_int_ = std::signal(SIGINT, &StopOnSignal::handle);
    previous_term_ = std::signal(SIGTERM, &StopOnSignal::handle);
  }
  ~StopOnSignal() {
    if (!enabled_) return;
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  [[nodiscard]] const std::atomic<bool>& requested() const noexcept { return flag(); }

 private:
  static std::atomic<bool>& flag() noexcept {
    static std::atomic<bool> stop{false};
    return stop;
  }
  static void handle(int) noexcept { flag().store(true); }

  bool enabled_;
  void (*previous_int_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};

static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");

}  // namespace shearbench
