// Every threaded kernel on 1 to 4 threads at small N, bitwise against its own
// 1-thread run: the thread-count test that CI also runs under ThreadSanitizer
// with LLVM's OpenMP runtime and its Archer tool (scripts/tsan.sh, label
// tsan_subset). ThreadSanitizer finds a race from the order of the accesses it
// sees, not from a wrong result, so a few hundred particles and a few rebuilds
// run every parallel region of a kernel; kernel_race_test.cpp and
// KernelDeterminism look for wrong results from races at thousands of
// particles, which ThreadSanitizer's slow-down (about 10x) makes too slow for CI.
// Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <algorithm>
#include <cstddef>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <omp.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>

#include "support/kernel_cases.hpp"
#include "support/sheared_box.hpp"

namespace shearbench {
namespace {

struct BoxCase {
  std::size_t particles;
  double skin;              // 0: rebuilt every step
  double contact_distance;  // above 2 (the packing's): pairs overlap from the first step
  int steps;                // enough for two rebuilds at least
};

using Prepared = test::ShearedBox;

// The test box at a time far from zero (a Lees-Edwards offset that is an
// arbitrary fraction of L).
Prepared sheared_box(const BoxCase& c) {
  Prepared p = test::sheared_box(c.particles, c.skin, c.contact_distance);
  p.state.step = 54321;
  return p;
}

struct KernelRun {
  SystemState state;
  Mat3 stress_sum = Mat3::Zero();
  std::vector<double> profile_velocity_sum;
  std::size_t contacts = 0;
  KernelCounters counters;
};

KernelRun run_kernel(const KernelInfo& info, const Prepared& p, int steps, int threads,
                     TeamMode team = TeamMode::adaptive) {
  KernelSetup setup = p.setup;
  setup.threads = threads;
  setup.team = team;
  auto kernel = make_kernel(info.name, setup);
  kernel->load(p.state);
  KernelRun run;
  run.profile_velocity_sum.assign(setup.profile_bins, 0.0);
  for (int s = 1; s <= steps; ++s) {
    const StepSample sample = kernel->step(s % 5 == 0);
    run.contacts += sample.contacts;
    if (s % 5 != 0) continue;
    run.stress_sum += sample.contact_virial + sample.kinetic;
    for (std::size_t b = 0; b < setup.profile_bins; ++b) run.profile_velocity_sum[b] += sample.profile_velocity_sum[b];
  }
  kernel->save(run.state);
  run.counters = kernel->counters();
  return run;
}

// Two runs of the same steps: the same state, samples and counts, bit for bit.
void expect_bitwise_equal(const KernelRun& run, const KernelRun& expected) {
  EXPECT_EQ(run.state.position, expected.state.position);
  EXPECT_EQ(run.state.velocity, expected.state.velocity);
  EXPECT_EQ(run.state.contacts, expected.state.contacts);
  EXPECT_EQ(run.stress_sum, expected.stress_sum);
  EXPECT_EQ(run.profile_velocity_sum, expected.profile_velocity_sum);
  EXPECT_EQ(run.contacts, expected.contacts);
  EXPECT_EQ(run.counters.rebuilds, expected.counters.rebuilds);
  EXPECT_EQ(run.counters.contact_updates, expected.counters.contact_updates);
}

TEST(KernelThreadCounts, EveryThreadedKernelOnTwoToFourThreadsIsBitwiseItsOneThreadRunAtSmallN) {
  // Rebuilt every step, and with a skin (the list kept between rebuilds).
  const BoxCase cases[] = {{256, 0.0, 2.0, 10}, {500, 0.3, 2.06, 60}};
  std::set<std::string> tested;
  for (const BoxCase& c : cases) {
    const Prepared p = sheared_box(c);
    for (const KernelInfo& info : registered_kernels()) {
      if (info.max_threads < 2) continue;
      const std::string name(info.name);
      SCOPED_TRACE(name + ", N = " + std::to_string(c.particles) + ", skin " + std::to_string(c.skin));
      ASSERT_TRUE(info.thread_invariant)
          << "a threaded kernel that does not claim bitwise thread invariance needs its own comparison here";
      tested.insert(name);
      const KernelRun one = run_kernel(info, p, c.steps, 1);
      EXPECT_GT(one.state.contacts.size(), 0u);
      EXPECT_GE(one.counters.rebuilds, 2u);
      for (int threads = 2; threads <= std::min(info.max_threads, 4); ++threads) {
        SCOPED_TRACE(std::to_string(threads) + " threads against 1");
        expect_bitwise_equal(run_kernel(info, p, c.steps, threads), one);
      }
    }
  }
  // Every threaded kernel that claims thread invariance was run here.
  std::set<std::string> claimed;
  for (const KernelInfo& info : registered_kernels()) {
    if (info.thread_invariant && info.max_threads >= 2) claimed.insert(std::string(info.name));
  }
  EXPECT_EQ(tested, claimed);
}

TEST(KernelThreadCounts, ParallelRebuildGivesTheSerialStorageOrderListAndBuildReferences) {
  // The kernels whose rebuild is ListChassis's parts (kernels/common/list_chassis.hpp):
  // on 1 thread each part runs for one slice, on T threads the threads run
  // them for T slices together. Rebuilt at every step (skin 0), the whole
  // continuation after each step (storage order by id, build positions and
  // heights, summed forces) must be the 1-thread run's, bitwise. N = 1372:
  // six blocks, so that four threads' ranges and slices are all non-empty.
  const Prepared p = sheared_box({1372, 0.0, 2.06, 0});
  constexpr int kSteps = 6;
  for (const std::string_view name : {"aos", "soa", "simd", "simd-float"}) {
    SCOPED_TRACE(std::string(name));
    std::vector<SystemState> one(kSteps + 1);
    KernelSetup setup = p.setup;
    setup.threads = 1;
    {
      auto kernel = make_kernel(name, setup);
      kernel->load(p.state);
      kernel->save(one[0]);
      for (int s = 1; s <= kSteps; ++s) {
        (void)kernel->step(s % 2 == 0);
        kernel->save(one[static_cast<std::size_t>(s)]);
      }
      EXPECT_EQ(kernel->counters().rebuilds, kSteps + 1u);
      EXPECT_GT(one[kSteps].contacts.size(), 0u);
      EXPECT_EQ(one[kSteps].continuation.kernel, name);
    }
    for (int threads = 2; threads <= 4; ++threads) {
      SCOPED_TRACE(std::to_string(threads) + " threads against 1");
      setup.threads = threads;
      auto kernel = make_kernel(name, setup);
      kernel->load(p.state);
      SystemState state;
      for (int s = 1; s <= kSteps; ++s) {
        (void)kernel->step(s % 2 == 0);
        kernel->save(state);
        SCOPED_TRACE("step " + std::to_string(s));
        const SystemState& expected = one[static_cast<std::size_t>(s)];
        EXPECT_EQ(state.continuation.id, expected.continuation.id);
        EXPECT_EQ(state.continuation.build_position, expected.continuation.build_position);
        EXPECT_EQ(state.continuation, expected.continuation);
        EXPECT_EQ(state.contacts, expected.contacts);
      }
    }
  }
}

// The threads' work in turn on one thread (TeamMode::serial, what the adaptive
// team runs when it measures that faster) is the threads' step bit for bit, on
// 2 and 3 threads, with and without a skin; and it is counted.
TEST(KernelThreadCounts, TheSerialTeamIsTheParallelTeamBitwise) {
  const BoxCase cases[] = {{1372, 0.0, 2.06, 8}, {500, 0.3, 2.06, 60}};
  for (const BoxCase& c : cases) {
    const Prepared p = sheared_box(c);
    for (const std::string_view name : {"aos", "soa", "simd", "simd-float", "cells-coloured"}) {
      const KernelInfo& info = find_kernel(name);
      for (int threads = 2; threads <= 3; ++threads) {
        SCOPED_TRACE(std::string(name) + ", N = " + std::to_string(c.particles) + ", " + std::to_string(threads) +
                     " threads");
        const KernelRun parallel = run_kernel(info, p, c.steps, threads, TeamMode::parallel);
        const KernelRun serial = run_kernel(info, p, c.steps, threads, TeamMode::serial);
        EXPECT_EQ(parallel.counters.serial_steps, 0u);
        EXPECT_EQ(serial.counters.serial_steps, static_cast<std::uint64_t>(c.steps));
        EXPECT_GE(serial.counters.rebuilds, 2u);
        expect_bitwise_equal(serial, parallel);
        EXPECT_EQ(serial.state.continuation, parallel.state.continuation);
      }
    }
  }
}

// A kernel's step needs exactly the threads it was made for (each owns a
// range of the work; kernels/common/exact_team.hpp). Dynamic adjustment
// (OMP_DYNAMIC=true), which lets libgomp give a busy machine's region fewer
// threads, is off during a step and the caller's setting comes back after it;
// a step nested in an active region, which OpenMP runs on one thread when
// max-active-levels is 1, is refused with std::runtime_error before it changes
// anything.
TEST(KernelThreadCounts, AStepRunsOnAllItsThreadsOrRefusesBeforeChangingAnything) {
  const Prepared p = sheared_box({500, 0.3, 2.06, 0});
  constexpr int kSteps = 12;
  const int caller_dynamic = omp_get_dynamic();
  const int caller_levels = omp_get_max_active_levels();
  for (const KernelInfo& info : registered_kernels()) {
    if (info.max_threads < 2) continue;
    const std::string name(info.name);
    SCOPED_TRACE(name);
    const KernelRun one = run_kernel(info, p, kSteps, 1);
    omp_set_dynamic(1);
    const KernelRun dynamic = run_kernel(info, p, kSteps, 2);
    EXPECT_EQ(omp_get_dynamic(), 1) << "the caller's dynamic adjustment is given back";
    omp_set_dynamic(caller_dynamic);
    EXPECT_EQ(dynamic.state.position, one.state.position);
    EXPECT_EQ(dynamic.state.velocity, one.state.velocity);
    EXPECT_EQ(dynamic.state.contacts, one.state.contacts);

    KernelSetup setup = p.setup;
    setup.threads = 2;
    auto kernel = make_kernel(info.name, setup);
    kernel->load(p.state);
    (void)kernel->step(true);
    SystemState before;
    kernel->save(before);
    omp_set_max_active_levels(1);
    bool refused = false;
    std::string message;
#pragma omp parallel num_threads(2)
    {
#pragma omp single
      {
        try {
          (void)kernel->step(true);
        } catch (const std::runtime_error& e) {
          refused = true;
          message = e.what();
        }
      }
    }
    omp_set_max_active_levels(caller_levels);
    EXPECT_TRUE(refused) << "a 2-thread step inside an active region must not run on one thread";
    EXPECT_NE(message.find("threads = 2"), std::string::npos) << message;
    SystemState after;
    kernel->save(after);
    EXPECT_EQ(after.step, before.step);
    EXPECT_EQ(after.position, before.position);
    EXPECT_EQ(after.velocity, before.velocity);
    EXPECT_EQ(after.contacts, before.contacts);
    // Outside the region the same kernel steps on, as a 2-thread kernel.
    (void)kernel->step(false);
    kernel->save(after);
    EXPECT_EQ(after.step, before.step + 1);
  }
}

}  // namespace
}  // namespace shearbench
