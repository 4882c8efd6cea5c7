// Every registered kernel's phase times (Kernel::phase_times, KernelSetup::
// time_phases): with timing on they are nonnegative, sum to at most the wall
// time of the steps, and are positive for the phases that ran; with timing off
// they are all zero; and timing never changes the physics (bitwise the same
// state, samples and counters). No timing is asserted beyond these bounds.
// Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>

#include "support/kernel_cases.hpp"
#include "support/sheared_box.hpp"

namespace shearbench {
namespace {

constexpr int kSteps = 60;  // a few rebuilds with the skin below
constexpr int kSampleEvery = 5;

using Prepared = test::ShearedBox;

// The test box with coated spheres: contacts from the first step and list
// rebuilds within kSteps.
Prepared sheared_box() { return test::sheared_box(500, 0.3, 2.06); }

struct StepsRun {
  SystemState state;
  std::vector<StepSample> samples;
  KernelCounters counters;
  std::uint64_t step_rebuilds = 0;  // by the steps (not by load())
  KernelPhaseTimes phases;
  double wall_seconds = 0.0;  // of the steps
};

StepsRun run_steps(const test::KernelCase& c, bool time_phases) {
  static const Prepared p = sheared_box();
  KernelSetup setup = p.setup;
  setup.threads = c.threads;
  setup.time_phases = time_phases;
  auto kernel = make_kernel(c.name, setup);
  kernel->load(p.state);
  const std::uint64_t loaded_rebuilds = kernel->counters().rebuilds;
  StepsRun r;
  const auto start = std::chrono::steady_clock::now();
  for (int s = 1; s <= kSteps; ++s) {
    const StepSample sample = kernel->step(s % kSampleEvery == 0);
    if (s % kSampleEvery == 0) r.samples.push_back(sample);
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.phases = kernel->phase_times();
  r.counters = kernel->counters();
  r.step_rebuilds = r.counters.rebuilds - loaded_rebuilds;
  kernel->save(r.state);
  return r;
}

class KernelPhaseTimesTest : public ::testing::TestWithParam<test::KernelCase> {};

TEST_P(KernelPhaseTimesTest, TimedPhasesAreBoundedByTheWallTimeAndPositiveWhereTheyRan) {
  const StepsRun timed = run_steps(GetParam(), true);
  for (const KernelPhase& phase : kKernelPhases) EXPECT_GE(timed.phases.*phase.seconds, 0.0) << phase.name;
  EXPECT_LE(timed.phases.total(), timed.wall_seconds);
  EXPECT_GT(timed.phases.pair_loop, 0.0);
  EXPECT_GT(timed.phases.integration, 0.0);
  EXPECT_GT(timed.phases.sampling, 0.0) << "every " << kSampleEvery << "th step sampled";
  ASSERT_GT(timed.step_rebuilds, 0u) << "the run should cross rebuilds";
  EXPECT_GT(timed.phases.rebuild, 0.0);
  if (GetParam().threads > 1) {
    EXPECT_GT(timed.phases.barrier, 0.0);
  }
}

TEST_P(KernelPhaseTimesTest, UntimedPhasesAreZero) {
  const StepsRun untimed = run_steps(GetParam(), false);
  for (const KernelPhase& phase : kKernelPhases) EXPECT_EQ(untimed.phases.*phase.seconds, 0.0) << phase.name;
}

TEST_P(KernelPhaseTimesTest, TimingLeavesTheRunBitwiseUnchanged) {
  const StepsRun timed = run_steps(GetParam(), true);
  const StepsRun untimed = run_steps(GetParam(), false);
  EXPECT_EQ(timed.state.position, untimed.state.position);
  EXPECT_EQ(timed.state.velocity, untimed.state.velocity);
  EXPECT_EQ(timed.state.contacts, untimed.state.contacts);
  EXPECT_EQ(timed.counters.rebuilds, untimed.counters.rebuilds);
  EXPECT_EQ(timed.counters.contact_updates, untimed.counters.contact_updates);
  ASSERT_EQ(timed.samples.size(), untimed.samples.size());
  for (std::size_t k = 0; k < timed.samples.size(); ++k) {
    EXPECT_EQ(timed.samples[k].contact_virial, untimed.samples[k].contact_virial) << "sample " << k;
    EXPECT_EQ(timed.samples[k].kinetic, untimed.samples[k].kinetic) << "sample " << k;
    EXPECT_EQ(timed.samples[k].profile_velocity_sum, untimed.samples[k].profile_velocity_sum) << "sample " << k;
    EXPECT_EQ(timed.samples[k].contacts, untimed.samples[k].contacts) << "sample " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryKernel, KernelPhaseTimesTest, ::testing::ValuesIn(test::kernel_cases()), test::case_name);

}  // namespace
}  // namespace shearbench
