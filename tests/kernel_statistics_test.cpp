// Long runs: every kernel's mean shear stress sigma_xz and pressure p equal
// those of the other kernels within statistical error, resolved to a few
// percent. Trajectories part chaotically after a few thousand steps (round-off
// grows exponentially), so the comparison is of averages over independent runs.
//
// Design (numbers measured on the scene below, N = 500, phi = 0.45,
// T_n/T_r = 0.3, gamma T_n = 0.05, dt = 0.02 T_n, 24000 steps of which 4000
// warm-up, i.e. strain 20 averaged):
// - Independent runs: every run has its own packing seed, distinct across
//   kernels, so no two runs share a start (two runs from one start agree to
//   1e-6 for thousands of steps and are not independent samples).
// - Each run's mean comes from estimate_mean; a kernel's runs are combined with
//   combine_runs, whose standard error is the scatter of the run means: it needs
//   no model of the autocorrelation. The seed-to-seed relative standard
//   deviation of one run's mean is s = 2.8 % of the mean, for sigma_xz and for
//   p alike (pooled over 48 runs, 8 per kernel; 20 soa seeds gave 2.3 % and
//   2.7 %, their own blocking errors agreeing with the scatter to a ratio of
//   0.9 and 1.3); the two correlate weakly (0.1), so they are tested apart.
// - Each kernel (oracle included) has kSeedsPerKernel = 10 runs and is
//   compared with the pool of the other kernels' 50 runs (leave one out): a
//   biased kernel cannot hide in a reference that it is part of. The variance
//   of one run is pooled over all kernels (they simulate the same physics, so
//   under the null hypothesis it is common): 60 - 6 = 54 degrees of freedom.
//   SE(difference) = s sqrt(1/10 + 1/50) = 0.35 s = 0.97 % of the mean.
// - Threshold |t| < 4: with t(54) tails a false alarm has probability
//   2e-4 per comparison, and at most 2.4e-3 for the 12 comparisons (6 kernels,
//   2 components; Bonferroni). Resolution: a bias of 4 SE = 3.9 % of the mean
//   is detected half the time, 5.1 % with 90 % power, 7.5 % with 99.99 %. The
//   test asserts 4 SE < 5 % of the mean for every comparison (the estimate of
//   s from 54 degrees of freedom scatters by 10 %, so it passes but for a
//   chance of about 3e-3), so a run too short or too noisy to resolve a few
//   percent fails instead of passing.
// - Negative controls on the same runs: each kernel with its stresses 7.5 %
//   too large must be caught (expected t = 7.7; missed with probability 1e-4
//   per comparison), and a 5 % bias between two disjoint halves of the pool
//   (30 runs each, SE 0.72 %, expected t = 6.9) must be caught.
//   Measured: resolution 3.7-3.8 % for every comparison, |t| <= 1.24 between
//   kernels, the halves' control t = 8.4 (sigma_xz) and 8.1 (p).
// CPU time: 10 x (2.6 s oracle + 0.6 aos + 0.9 cells-coloured + 0.4 soa +
// 0.4 simd + 0.4 simd-float per run, packing included) = 50 s of user time
// (measured with /usr/bin/time; wall time is longer on a loaded machine).

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/analysis/statistics.hpp>

namespace shearbench {
namespace {

constexpr int kSeedsPerKernel = 10;
// |t| above this is a detected difference (false alarm 2.5e-4 per comparison at 42 degrees of freedom).
constexpr double kThreshold = 4.0;
// The resolution every comparison must reach: kThreshold standard errors of the difference, relative to the mean.
constexpr double kRequiredResolution = 0.05;

ShearScene long_scene(const std::string& kernel, std::uint64_t seed) {
  ShearScene scene;
  scene.particles = 500;
  scene.volume_fraction = 0.45;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.shear_rate = 0.05;
  scene.dt = 0.02;
  scene.steps = 24000;
  scene.warmup_steps = 4000;
  scene.sample_every = 20;
  scene.packing_sweeps = 100;
  scene.seed = seed;
  scene.kernel = kernel;
  return scene;
}

enum Component { kShearStress = 0, kPressure = 1 };
constexpr const char* kComponentNames[] = {"sigma_xz", "p"};

// One kernel's independent runs: per component, one estimate per seed.
struct KernelRuns {
  std::string name;
  std::vector<SeriesEstimate> runs[2];
};

KernelRuns run_kernel(const std::string& kernel, std::size_t kernel_index) {
  KernelRuns result;
  result.name = kernel;
  for (int i = 0; i < kSeedsPerKernel; ++i) {
    // Seeds distinct across kernels: no run shares a start with another.
    const ShearScene scene = long_scene(kernel, 1000 + 100 * kernel_index + static_cast<std::uint64_t>(i));
    const ShearResult run = run_shear(validate(scene));
    std::vector<double> series[2];
    for (const StressSample& s : run.samples) {
      if (s.step <= scene.warmup_steps) continue;
      const Mat3 sigma = s.collisional + s.streaming;
      series[kShearStress].push_back(sigma(0, 2));
      series[kPressure].push_back(-sigma.trace() / 3.0);
    }
    for (int c = 0; c < 2; ++c) result.runs[c].push_back(estimate_mean(series[c]));
  }
  return result;
}

std::vector<SeriesEstimate> scaled(std::vector<SeriesEstimate> runs, double factor) {
  for (SeriesEstimate& r : runs) {
    r.mean *= factor;
    r.standard_error *= factor;
  }
  return runs;
}

// Two independent groups of runs compared with a two-sample t statistic whose
// variance of one run is pooled over `variance_groups` (all the runs of the
// test, each group's scatter from combine_runs).
struct Comparison {
  double difference = 0.0;  // mean(tested) - mean(reference)
  double reference_mean = 0.0;
  double standard_error = 0.0;  // of the difference
  double t = 0.0;
  [[nodiscard]] double resolution() const { return kThreshold * standard_error / std::fabs(reference_mean); }
};

double pooled_run_variance(const std::vector<std::vector<SeriesEstimate>>& variance_groups) {
  double sum = 0.0;
  std::size_t degrees_of_freedom = 0;
  for (const auto& group : variance_groups) {
    const CombinedRuns c = combine_runs(group);
    const double run_variance = c.standard_error * c.standard_error * static_cast<double>(c.runs);
    sum += run_variance * static_cast<double>(c.runs - 1);
    degrees_of_freedom += c.runs - 1;
  }
  return sum / static_cast<double>(degrees_of_freedom);
}

double mean_of(const std::vector<SeriesEstimate>& runs) { return combine_runs(runs).mean; }

Comparison compare(const std::vector<SeriesEstimate>& tested, const std::vector<SeriesEstimate>& reference,
                   double run_variance) {
  Comparison c;
  c.reference_mean = mean_of(reference);
  c.difference = mean_of(tested) - c.reference_mean;
  c.standard_error = std::sqrt(
      run_variance * (1.0 / static_cast<double>(tested.size()) + 1.0 / static_cast<double>(reference.size())));
  c.t = c.difference / c.standard_error;
  return c;
}

TEST(KernelStatistics, LongRunMeanStressesOfEveryKernelEqualTheOtherKernelsToAFewPercent) {
  std::vector<KernelRuns> kernels;
  for (const KernelInfo& info : registered_kernels()) {
    kernels.push_back(run_kernel(std::string(info.name), kernels.size()));
  }
  ASSERT_GE(kernels.size(), 2u);

  for (int c = 0; c < 2; ++c) {
    std::vector<std::vector<SeriesEstimate>> groups;
    for (const KernelRuns& k : kernels) groups.push_back(k.runs[c]);
    const double run_variance = pooled_run_variance(groups);
    const double grand_mean = [&] {
      std::vector<SeriesEstimate> all;
      for (const auto& g : groups) all.insert(all.end(), g.begin(), g.end());
      return mean_of(all);
    }();
    std::printf("%s: pooled mean %.6g, seed-to-seed relative sd of one run %.2f %%\n", kComponentNames[c], grand_mean,
                100.0 * std::sqrt(run_variance) / std::fabs(grand_mean));
    // The quantity is resolved, not noise around zero: 1 % of it is many standard errors of one run.
    EXPECT_LT(std::sqrt(run_variance), 0.1 * std::fabs(grand_mean)) << kComponentNames[c];
    EXPECT_GT(grand_mean, 0.0) << kComponentNames[c] << " should be positive in steady shear";

    for (std::size_t k = 0; k < kernels.size(); ++k) {
      SCOPED_TRACE(kernels[k].name + " " + kComponentNames[c]);
      std::vector<SeriesEstimate> rest;
      for (std::size_t j = 0; j < kernels.size(); ++j) {
        if (j != k) rest.insert(rest.end(), groups[j].begin(), groups[j].end());
      }
      const Comparison same = compare(groups[k], rest, run_variance);
      const CombinedRuns own = combine_runs(groups[k]);
      std::printf(
          "  %-14s %.6g +- %.2g (scatter/own SE %.2f) vs the others' %.6g: %+.2f %%, t = %+.2f, "
          "resolution (%.0f SE) %.2f %%\n",
          kernels[k].name.c_str(), own.mean, own.standard_error, own.scatter_ratio, same.reference_mean,
          100.0 * same.difference / same.reference_mean, same.t, kThreshold, 100.0 * same.resolution());
      EXPECT_LT(same.resolution(), kRequiredResolution) << "the comparison cannot resolve a few percent";
      EXPECT_LT(std::fabs(same.t), kThreshold) << kernels[k].name << " differs from the other kernels by "
                                               << same.difference << " (" << same.t << " standard errors)";
      // Negative control: the same kernel with its stresses 7.5 % too large is caught.
      const Comparison biased = compare(scaled(groups[k], 1.075), rest, run_variance);
      EXPECT_GT(std::fabs(biased.t), kThreshold) << "a 7.5 % bias would pass: t = " << biased.t;
    }

    // Negative control at 5 %: two disjoint halves of the pool (each half takes
    // half of every kernel's seeds), one scaled by 1.05, are told apart.
    std::vector<SeriesEstimate> first, second;
    for (const auto& g : groups) {
      for (std::size_t i = 0; i < g.size(); ++i) (i % 2 == 0 ? first : second).push_back(g[i]);
    }
    const Comparison halves = compare(first, second, run_variance);
    const Comparison biased_halves = compare(scaled(first, 1.05), second, run_variance);
    std::printf("  halves of the pool: t = %+.2f; with one half 5 %% high: t = %+.2f\n", halves.t, biased_halves.t);
    EXPECT_LT(std::fabs(halves.t), kThreshold);
    EXPECT_GT(std::fabs(biased_halves.t), kThreshold) << "a 5 % bias between the pool's halves would pass";
  }
}

}  // namespace
}  // namespace shearbench
