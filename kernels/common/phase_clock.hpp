#pragma once
// One thread's stopwatch over the phases of a step (KernelPhaseTimes,
// kernel.hpp). lap(phase) charges the time since the previous lap (or since
// construction) to `phase`: one steady_clock read per phase boundary, and
// with timing off one predictable branch and nothing else. It reads and
// writes only its own members, never the physics data, so a timed step is
// bitwise the untimed one.

#include <chrono>

#include <shearbench/kernels/kernel.hpp>

namespace shearbench::common {

class PhaseClock {
 public:
  explicit PhaseClock(bool enabled) : enabled_(enabled) {
    if (enabled_) last_ = Clock::now();
  }

  [[nodiscard]] bool enabled() const noexcept { return enabled_; }

  // Charges the time since the last lap to `phase` of this thread's times.
  void lap(double KernelPhaseTimes::*phase) {
    if (!enabled_) return;
    const Clock::time_point now = Clock::now();
    times_.*phase += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

  [[nodiscard]] const KernelPhaseTimes& times() const noexcept { return times_; }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  Clock::time_point last_{};
  KernelPhaseTimes times_;
};

// The mean over threads of per-thread times (the kernels' convention).
[[nodiscard]] inline KernelPhaseTimes mean_over_threads(const KernelPhaseTimes* per_thread, int threads) {
  KernelPhaseTimes sum;
  for (int t = 0; t < threads; ++t) sum += per_thread[t];
  const double scale = 1.0 / threads;
  for (const KernelPhase& phase : kKernelPhases) sum.*phase.seconds *= scale;
  return sum;
}

}  // namespace shearbench::common
