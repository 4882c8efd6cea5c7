#pragma once
// Whether the next step of a kernel set up for T > 1 threads runs on its T
// threads or as their work in turn on the calling thread. The two give the
// same step bit for bit (range_step.hpp runs the same per-thread parts in the
// same order of dependence), so the choice is only about speed, and it is
// made by measuring both: on a machine where another process holds a core,
// a T-thread step waits at every barrier for a thread the scheduler has taken
// off its core and runs 2 to 10 times slower than one thread, while alone it
// runs 1.4 to 2.4 times faster (results/README.md, "Two threads under
// load"); at N ~ 100 the barriers cost more than the second thread gives.
//
// TeamMode::adaptive (shearbench/kernels/kernel.hpp) runs the chosen mode and,
// every `interval` steps, kProbe steps of the other; it switches when the
// other's kProbe steps took less than kSwitchBelow of the chosen mode's last
// kProbe. A probe ends as soon as it has lost: once its steps have taken
// kSwitchBelow of the chosen window, more steps can only add time, so the
// whole probe would decide the same. It ends too once its steps so far
// average more than kClearlySlower times the chosen window's: a team that
// waits for a descheduled thread takes 3 to 10 times one thread's step, so a
// probe of it costs one step instead of 16. A rebuild step, several times an
// ordinary one, that falls first in a probe of the faster mode ends it too;
// that costs only the switch's delay to the next probe. The first probe comes
// after kFirstInterval = kProbe steps, so that a run of a few hundred steps on
// a loaded machine is on the faster mode almost from the start; after a
// switch the interval starts there again (a wrong switch is undone at once),
// and while the choice stands it grows fourfold, up to kLongestInterval. The
// probes then cost at most kProbe / kLongestInterval of the steps, and a
// change of load is found within kLongestInterval steps. A window holds whole
// steps of every kind (rebuild and sampled steps fall in both alike).
// TeamMode::parallel always runs the T threads, TeamMode::serial always their
// work in turn on one thread.
// Times in seconds of wall clock.

#include <algorithm>
#include <chrono>
#include <cstdint>

#include <shearbench/kernels/kernel.hpp>

namespace shearbench::common {

class TeamPolicy {
 public:
  static constexpr int kProbe = 16;                        // steps per window
  static constexpr std::uint64_t kFirstInterval = kProbe;  // steps between probes, at first
  static constexpr std::uint64_t kLongestInterval = 4096;  // and at most
  static constexpr double kSwitchBelow = 0.9;              // the other mode must be this much faster
  static constexpr double kClearlySlower = 2.0;            // a probe this much slower per step ends

  explicit TeamPolicy(TeamMode mode = TeamMode::adaptive) noexcept : mode_(mode), serial_(mode == TeamMode::serial) {}

  // The mode of the next step.
  [[nodiscard]] bool serial() const noexcept { return probing_ ? !serial_ : serial_; }

  // The wall time of the step just run in the mode serial() gave.
  void record(double seconds) noexcept {
    if (mode_ != TeamMode::adaptive) return;
    if (probing_) {
      other_seconds_ += seconds;
      ++window_steps_;
      const bool lost = other_seconds_ >= kSwitchBelow * chosen_seconds_ ||
                        other_seconds_ * kProbe > kClearlySlower * chosen_seconds_ * window_steps_;
      if (window_steps_ < kProbe && !lost) return;
      if (!lost) {
        serial_ = !serial_;
        interval_ = kFirstInterval;
        ++switches_;
      } else {
        interval_ = std::min(4 * interval_, kLongestInterval);
      }
      probing_ = false;
      since_probe_ = 0;
      chosen_seconds_ = other_seconds_ = 0.0;
      window_steps_ = 0;
      return;
    }
    ++since_probe_;
    // The chosen mode's window: the last kProbe steps before the probe.
    if (since_probe_ + kProbe > interval_) chosen_seconds_ += seconds;
    if (since_probe_ == interval_) probing_ = true;
  }

  [[nodiscard]] TeamMode mode() const noexcept { return mode_; }
  [[nodiscard]] std::uint64_t switches() const noexcept { return switches_; }

 private:
  TeamMode mode_;
  bool serial_;
  bool probing_ = false;
  int window_steps_ = 0;  // of the probe
  std::uint64_t interval_ = kFirstInterval;
  std::uint64_t since_probe_ = 0;
  double chosen_seconds_ = 0.0;
  double other_seconds_ = 0.0;
  std::uint64_t switches_ = 0;
};

// One step of a kernel under its policy, the bookkeeping both kinds of
// threaded kernel share: made before the step, it adopts `mode` (the policy
// measures the machine, not the state, so it outlives loads and is replaced
// only when the setup's mode changes) and gives the step's mode; done() after
// the step records its wall time and counts a serial step. Only a team has
// two modes to time: on one thread it reads no clock and serial() is false.
class TeamStep {
 public:
  TeamStep(TeamPolicy& policy, TeamMode mode, int threads) : policy_(policy), team_(threads > 1) {
    if (policy_.mode() != mode) policy_ = TeamPolicy(mode);
    serial_ = team_ && policy_.serial();
    if (team_) start_ = std::chrono::steady_clock::now();
  }

  [[nodiscard]] bool serial() const noexcept { return serial_; }

  void done(KernelCounters& counters) {
    if (!team_) return;
    policy_.record(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
    if (serial_) ++counters.serial_steps;
  }

 private:
  TeamPolicy& policy_;
  bool team_;
  bool serial_ = false;
  std::chrono::steady_clock::time_point start_{};
};

}  // namespace shearbench::common
