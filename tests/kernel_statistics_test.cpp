// Long runs: every kernel's mean stresses equal the oracle's within statistical
// error. Trajectories part chaotically after a few thousand steps (round-off
// grows exponentially), so the comparison is of averages, with standard errors
// from block averages of each run's stress series.

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/suite/shear_run.hpp>

namespace shearbench {
namespace {

struct Estimate {
  double mean = 0.0;
  double standard_error = 0.0;
};

// Mean and standard error of one stress component from 16 block averages.
Estimate block_estimate(const ShearResult& result, std::uint64_t warmup, int row, int column) {
  std::vector<double> values;
  for (const StressSample& s : result.samples) {
    if (s.step > warmup) values.push_back((s.collisional + s.streaming)(row, column));
  }
  constexpr int blocks = 16;
  const std::size_t per_block = values.size() / blocks;
  std::vector<double> means;
  for (int b = 0; b < blocks; ++b) {
    double sum = 0.0;
    for (std::size_t k = 0; k < per_block; ++k) sum += values[b * per_block + k];
    means.push_back(sum / static_cast<double>(per_block));
  }
  Estimate e;
  for (const double m : means) e.mean += m / blocks;
  double variance = 0.0;
  for (const double m : means) variance += (m - e.mean) * (m - e.mean) / (blocks - 1);
  e.standard_error = std::sqrt(variance / blocks);
  return e;
}

ShearScene long_scene(const std::string& kernel) {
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
  scene.seed = 5;
  scene.kernel = kernel;
  return scene;
}

TEST(KernelStatistics, LongRunMeanStressesOfEveryKernelEqualTheOraclesWithinStatisticalError) {
  const ShearScene reference_scene = long_scene("oracle");
  const SystemState initial = initial_shear_state(reference_scene);
  const ShearResult reference = run_shear(reference_scene, initial);
  const int components[][2] = {{0, 2}, {0, 0}, {1, 1}, {2, 2}};
  for (const KernelInfo& info : registered_kernels()) {
    if (info.name == "oracle") continue;
    SCOPED_TRACE(std::string(info.name));
    const ShearScene scene = long_scene(std::string(info.name));
    const ShearResult result = run_shear(scene, initial);
    for (const auto& [row, column] : components) {
      const Estimate a = block_estimate(reference, scene.warmup_steps, row, column);
      const Estimate b = block_estimate(result, scene.warmup_steps, row, column);
      const double combined = std::hypot(a.standard_error, b.standard_error);
      ASSERT_GT(combined, 0.0);
      // 4 combined standard errors: a false alarm about once in 15000 comparisons.
      EXPECT_LT(std::fabs(a.mean - b.mean), 4.0 * combined)
          << "sigma_" << "xyz"[row] << "xyz"[column] << ": oracle " << a.mean << " +- " << a.standard_error << ", "
          << info.name << " " << b.mean << " +- " << b.standard_error;
    }
    // The shear stress is resolved: not noise around zero.
    EXPECT_GT(block_estimate(result, scene.warmup_steps, 0, 2).mean,
              4.0 * block_estimate(result, scene.warmup_steps, 0, 2).standard_error);
  }
}

}  // namespace
}  // namespace shearbench
