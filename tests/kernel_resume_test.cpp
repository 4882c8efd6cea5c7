// Resuming is exact: every registered kernel, stepped S1 steps, saved, loaded
// into a fresh kernel and stepped S2 more, ends bitwise where one kernel
// stepped S1 + S2 without interruption ends (positions, velocities, contact
// forces and the sampled virial), on every thread count it allows, and on
// another thread count where it claims thread invariance. The interruption
// falls between list rebuilds, so the resumed kernel must continue the
// uninterrupted one's storage order, list and rebuild schedule. Both force
// events (touch, and corrected start and release, whose net force the contact
// forces alone do not give) where the kernel implements them. Through the
// harness too: a ShearRun checkpointed mid-run and resumed from the file.
// Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <algorithm>
#include <filesystem>
#include <ostream>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>

#include "support/kernel_cases.hpp"

namespace shearbench {
namespace {

using test::case_name;
using test::kernel_cases;
using test::KernelCase;

ShearScene resume_scene(const KernelCase& c, ContactScheme scheme) {
  ShearScene scene;
  scene.particles = 2048;  // an fcc lattice of 8^3 cells: packable at r0 = 2.06
  scene.volume_fraction = 0.62;
  scene.law = {1.0, 1.0 / 0.3, 2.06};
  scene.scheme = scheme;
  scene.shear_rate = 0.02;
  scene.dt = 0.02;
  scene.steps = 150;
  scene.sample_every = 5;
  scene.profile_bins = 4;
  scene.packing_sweeps = 30;
  scene.seed = 7;
  scene.kernel = c.name;
  scene.threads = c.threads;
  return scene;
}

// The packing with velocity fluctuations, so that the list is rebuilt every
// few tens of steps, at a time far from zero (the offset a fraction of L).
SystemState start_state(const ShearScene& scene) {
  SystemState state = initial_shear_state(validate(scene));
  std::mt19937_64 rng(11);
  std::normal_distribution<double> fluctuation(0.0, 0.05);
  for (Vec3& v : state.velocity) v += Vec3(fluctuation(rng), fluctuation(rng), fluctuation(rng));
  state.step = 123457;
  return state;
}

struct Trajectory {
  SystemState final;
  Mat3 virial = Mat3::Zero();
  std::vector<double> profile;
  std::uint64_t rebuilds = 0;
};

// `steps` steps from `state` on `threads` threads, sampling every 5th.
Trajectory run_from(const ShearScene& scene, int threads, const SystemState& state, int steps, Trajectory run = {}) {
  KernelSetup setup = scene.kernel_setup();
  setup.threads = threads;
  auto kernel = make_kernel(scene.kernel, setup);
  kernel->load(state);
  run.profile.resize(scene.profile_bins, 0.0);
  for (int s = 1; s <= steps; ++s) {
    const bool sample = (state.step + static_cast<std::uint64_t>(s)) % 5 == 0;
    const StepSample sampled = kernel->step(sample);
    if (!sample) continue;
    run.virial += sampled.contact_virial + sampled.kinetic;
    for (std::size_t b = 0; b < scene.profile_bins; ++b) run.profile[b] += sampled.profile_velocity_sum[b];
  }
  kernel->save(run.final);
  run.rebuilds += kernel->counters().rebuilds;
  return run;
}

// Elements that differ (a size difference counts as all of them).
template <class T>
std::size_t differing(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  std::size_t count = 0;
  for (std::size_t k = 0; k < a.size(); ++k) count += a[k] == b[k] ? 0 : 1;
  return count;
}

void expect_bitwise_equal(const SystemState& a, const SystemState& b) {
  ASSERT_EQ(a.step, b.step);
  EXPECT_EQ(differing(a.position, b.position), 0u) << "positions differ";
  EXPECT_EQ(differing(a.velocity, b.velocity), 0u) << "velocities differ";
  EXPECT_EQ(differing(a.contacts, b.contacts), 0u) << "contacts differ";
}

void expect_bitwise_equal(const Trajectory& resumed, const Trajectory& whole) {
  expect_bitwise_equal(resumed.final, whole.final);
  EXPECT_EQ(resumed.virial, whole.virial);
  EXPECT_EQ(resumed.profile, whole.profile);
}

class KernelResume : public ::testing::TestWithParam<KernelCase> {};

TEST_P(KernelResume, SaveAndLoadMidRunContinueBitForBit) {
  const KernelCase& c = GetParam();
  for (const NamedScheme& named : kContactSchemes) {
    if (named.scheme.update != ForceUpdate::exponential) continue;  // the events are what differs
    if (!implements(find_kernel(c.name), named.scheme)) continue;
    SCOPED_TRACE(std::string(named.name));
    const ShearScene scene = resume_scene(c, named.scheme);
    const SystemState start = start_state(scene);
    constexpr int kFirst = 67, kSecond = 83;
    const Trajectory whole = run_from(scene, c.threads, start, kFirst + kSecond);
    const Trajectory first = run_from(scene, c.threads, start, kFirst);
    // Rebuilds (besides the one at load) before the interruption, and after it
    // in the uninterrupted run.
    ASSERT_GE(first.rebuilds, 2u);
    ASSERT_GT(whole.rebuilds, first.rebuilds);

    // Thread counts to resume on: this one, and for a kernel that claims
    // thread invariance 1 to 3 (more than the 2 cores: oversubscribed).
    std::vector<int> resume_threads{c.threads};
    if (find_kernel(c.name).thread_invariant) {
      for (int t = 1; t <= std::min(find_kernel(c.name).max_threads, 3); ++t) {
        if (t != c.threads) resume_threads.push_back(t);
      }
    }
    for (const int t : resume_threads) {
      SCOPED_TRACE("resumed on " + std::to_string(t) + " threads");
      Trajectory resumed = run_from(scene, t, first.final, kSecond, first);
      expect_bitwise_equal(resumed, whole);
    }
  }
}

TEST_P(KernelResume, AHarnessCheckpointMidRunResumesBitForBit) {
  ShearScene scene = resume_scene(GetParam(), kPlainScheme);
  const SystemState start = start_state(scene);
  scene.steps = start.step + 150;  // the step count of the scene is the last step
  ShearRun whole(validate(scene), start);
  whole.advance(scene.steps);

  const std::filesystem::path checkpoint =
      std::filesystem::temp_directory_path() /
      ("kernel_resume_test_" + std::to_string(::getpid()) + "_" + case_name({GetParam(), 0}) + ".ckpt");
  {
    ShearRun first(validate(scene), start);
    first.advance(start.step + 67);
    first.write_checkpoint(checkpoint);
  }  // the first run ends here, as if killed after its checkpoint
  ShearRun resumed = ShearRun::resume(validate(scene), checkpoint);
  std::filesystem::remove(checkpoint);
  EXPECT_EQ(resumed.step(), start.step + 67);
  resumed.advance(scene.steps);

  expect_bitwise_equal(resumed.state(), whole.state());
  const ShearResult ra = resumed.result(), rb = whole.result();
  ASSERT_EQ(ra.samples.size(), rb.samples.size());
  for (std::size_t k = 0; k < ra.samples.size(); ++k) {
    EXPECT_EQ(ra.samples[k].collisional, rb.samples[k].collisional) << "sample " << k;
    EXPECT_EQ(ra.samples[k].streaming, rb.samples[k].streaming) << "sample " << k;
  }
  EXPECT_EQ(ra.mean_collisional, rb.mean_collisional);
  EXPECT_EQ(ra.velocity_profile, rb.velocity_profile);
}

INSTANTIATE_TEST_SUITE_P(RegisteredKernels, KernelResume, ::testing::ValuesIn(kernel_cases()), case_name);

}  // namespace
}  // namespace shearbench
