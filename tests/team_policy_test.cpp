// The adaptive team's choice (kernels/common/team_policy.hpp) on synthetic
// step times: it settles on the faster mode, probes the other ever less often
// while the choice stands, comes back when the load changes, and the fixed
// modes never move. No clock is read: the times are given.

#include <cstdint>

#include <gtest/gtest.h>

#include "common/team_policy.hpp"

namespace shearbench {
namespace {

using common::TeamPolicy;

// Runs `steps` steps whose wall time is parallel_seconds or serial_seconds by
// the mode the policy gives; returns the steps run serially.
std::uint64_t run(TeamPolicy& policy, std::uint64_t steps, double parallel_seconds, double serial_seconds) {
  std::uint64_t serial_steps = 0;
  for (std::uint64_t k = 0; k < steps; ++k) {
    const bool serial = policy.serial();
    serial_steps += serial ? 1 : 0;
    policy.record(serial ? serial_seconds : parallel_seconds);
  }
  return serial_steps;
}

TEST(TeamPolicy, SettlesOnTheFasterModeAndProbesTheOtherEverLessOften) {
  TeamPolicy policy;
  EXPECT_FALSE(policy.serial()) << "a kernel starts on its threads";
  // Alone on the machine: the threads are 1.5 times faster. Only the probes
  // run serially, after 16, 64, 256 and 1024 steps, then every 4096; each
  // ends when it has lost, its 10th step of 1.5 passing 0.9 of 16 steps of 1.
  static_assert(TeamPolicy::kProbe == 16 && TeamPolicy::kSwitchBelow == 0.9);
  static_assert(TeamPolicy::kFirstInterval == 16 && TeamPolicy::kLongestInterval == 4096);
  constexpr std::uint64_t probe = 10;
  const std::uint64_t steps = 16 + 64 + 256 + 1024 + 4 * 4096 + 8 * probe;
  EXPECT_EQ(run(policy, steps, 1.0, 1.5), 8u * probe);
  EXPECT_FALSE(policy.serial());
  EXPECT_EQ(policy.switches(), 0u);
  // Steady state: the probes cost `probe` of every kLongestInterval + probe steps.
  const std::uint64_t probed = run(policy, 10 * (TeamPolicy::kLongestInterval + probe), 1.0, 1.5);
  EXPECT_EQ(probed, 10u * probe);
}

TEST(TeamPolicy, AProbeEndsAsSoonAsItHasLost) {
  // A mode 10 times slower per step (over kClearlySlower): each probe of it
  // ends after its first step.
  static_assert(TeamPolicy::kClearlySlower == 2.0);
  TeamPolicy policy;
  EXPECT_EQ(run(policy, 16 + 1 + 64 + 1 + 256 + 1, 1.0, 10.0), 3u);
  EXPECT_FALSE(policy.serial());
  // 1.9 times slower: under kClearlySlower, so the probe runs until its
  // steps pass 0.9 of the chosen window, 8 steps of 1.9 (15.2 > 14.4).
  TeamPolicy close;
  EXPECT_EQ(run(close, 16 + 8 + 64 + 8, 1.0, 1.9), 16u);
  EXPECT_FALSE(close.serial());
  // A probe that wins runs all its kProbe steps: after the first 16 steps,
  // kProbe serial steps, then the switch.
  TeamPolicy collapsed;
  EXPECT_EQ(run(collapsed, 16 + TeamPolicy::kProbe, 10.0, 1.0), static_cast<std::uint64_t>(TeamPolicy::kProbe));
  EXPECT_TRUE(collapsed.serial());
  EXPECT_EQ(collapsed.switches(), 1u);
}

TEST(TeamPolicy, GoesSerialWhenTheThreadsCollapseAndBackWhenTheLoadGoes) {
  TeamPolicy policy;
  // Another process takes a core: the threads' steps take 3 times one thread's.
  run(policy, TeamPolicy::kFirstInterval + TeamPolicy::kProbe, 3.0, 1.0);
  EXPECT_TRUE(policy.serial()) << "the first probe, 32 steps in, finds one thread faster";
  EXPECT_EQ(policy.switches(), 1u);
  // While it lasts, the threads run only in the probes: after 16, 64, 256,
  // 1024 and then every 4096 steps, 8 of them in 20000 steps, of one step each
  // (3 times the chosen mode's step is over kClearlySlower).
  const std::uint64_t steps = 20000;
  const std::uint64_t serial = run(policy, steps, 3.0, 1.0);
  EXPECT_EQ(serial, steps - 8);
  EXPECT_TRUE(policy.serial());
  // The load goes: a probe whose window before it holds only the new times
  // goes back, at most two intervals on.
  run(policy, 2 * (TeamPolicy::kLongestInterval + TeamPolicy::kProbe), 1.0, 1.5);
  EXPECT_FALSE(policy.serial());
  EXPECT_EQ(policy.switches(), 2u);
}

TEST(TeamPolicy, AModeWithinTheMarginDoesNotSwitch) {
  TeamPolicy policy;
  // Serial 5 % faster: inside kSwitchBelow, so the noise of a shared machine
  // does not flip the mode.
  run(policy, 20000, 1.0, 0.95);
  EXPECT_EQ(policy.switches(), 0u);
  EXPECT_FALSE(policy.serial());
}

TEST(TeamPolicy, TheFixedModesNeverMove) {
  TeamPolicy parallel(TeamMode::parallel);
  EXPECT_EQ(run(parallel, 20000, 3.0, 1.0), 0u);
  TeamPolicy serial(TeamMode::serial);
  EXPECT_EQ(run(serial, 20000, 1.0, 3.0), 20000u);
  EXPECT_EQ(parallel.switches() + serial.switches(), 0u);
}

}  // namespace
}  // namespace shearbench
