#pragma once
// Turns SIGINT and SIGTERM, and SIGHUP (a closed terminal), SIGQUIT and
// SIGUSR1 likewise, into a request to stop at the next step boundary (or sweep
// of the packing), so that a long run can write its checkpoint and release its
// folder before it exits. Restores the previous handlers when it goes out of
// scope.

#include <array>
#include <atomic>
#include <csignal>
#include <cstddef>

namespace shearbench {

class StopOnSignal {
 public:
  static constexpr std::array<int, 5> kSignals{SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1};

  explicit StopOnSignal(bool enabled) : enabled_(enabled) {
    if (!enabled_) return;
    flag().store(false);
    for (std::size_t k = 0; k < kSignals.size(); ++k) previous_[k] = std::signal(kSignals[k], &StopOnSignal::handle);
  }
  ~StopOnSignal() {
    if (!enabled_) return;
    for (std::size_t k = 0; k < kSignals.size(); ++k) std::signal(kSignals[k], previous_[k]);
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
  std::array<void (*)(int), kSignals.size()> previous_{};
};

static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");

}  // namespace shearbench
