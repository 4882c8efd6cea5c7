// Mean stresses of shearbench-lammps against this suite on the same exported
// scene: sample for sample while the trajectories still agree (this checks that
// the deck's computes measure what the suite measures), then the means over a
// long run within their statistical error (block averages).

#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <shearbench/suite/lammps_export.hpp>
#include <shearbench/suite/shear_run.hpp>

#include "lammps/lammps_support.hpp"

namespace shearbench {
namespace {

// Strain 20 at gamma T_n = 0.1; moderately dense so that the box keeps flowing.
ShearScene long_scene(ContactModel model, double ratio) {
  ShearScene scene;
  scene.particles = 500;
  scene.volume_fraction = 0.5;
  scene.model = model;
  scene.law = {1.0, 1.0 / ratio, 2.0};
  scene.shear_rate = 0.1;
  scene.dt = 0.02;
  scene.steps = 10000;
  scene.warmup_steps = 2000;
  scene.sample_every = 10;
  scene.seed = 3;
  scene.packing_sweeps = 200;
  return scene;
}

struct Mean {
  double value = 0.0;
  double error = 0.0;  // standard error from block means
};

// Block averages of a series: 20 blocks, each a strain of 0.4 here.
Mean block_mean(const std::vector<double>& series) {
  constexpr std::size_t blocks = 20;
  const std::size_t per_block = series.size() / blocks;
  std::vector<double> means(blocks, 0.0);
  for (std::size_t b = 0; b < blocks; ++b) {
    for (std::size_t k = 0; k < per_block; ++k) means[b] += series[b * per_block + k];
    means[b] /= static_cast<double>(per_block);
  }
  Mean mean;
  for (const double m : means) mean.value += m / blocks;
  double variance = 0.0;
  for (const double m : means) variance += (m - mean.value) * (m - mean.value) / (blocks - 1);
  mean.error = std::sqrt(variance / blocks);
  return mean;
}

struct Component {
  const char* name;
  int row, column;
};
constexpr Component kComponents[] = {{"xx", 0, 0}, {"yy", 1, 1}, {"zz", 2, 2}, {"xz", 0, 2}};

void compare_stresses(const ShearScene& scene, const std::string& pair, const std::string& name) {
  const ShearResult suite = run_shear(scene);
  const auto folder = lammps_test::work_folder(name);
  export_lammps(scene, folder);
  ASSERT_EQ(lammps_test::run_driver(folder, fmt::format("-in scene.in -log log.txt -var pair {}", pair)), 0)
      << lammps_test::tail(folder / "screen.txt");
  const auto rows = lammps_test::read_stress(folder / "stress.txt");
  // fix ave/time also writes step 0.
  ASSERT_EQ(rows.size(), suite.samples.size() + 1);

  double scale = 0.0, early_difference = 0.0;
  std::vector<double> suite_series[4], lammps_series[4];
  for (std::size_t k = 0; k < suite.samples.size(); ++k) {
    const StressSample& s = suite.samples[k];
    const auto& row = rows[k + 1];
    ASSERT_EQ(row.step, s.step);
    // LAMMPS's computes are momentum fluxes (compression positive); the suite's sigma is tension positive.
    const Mat3 lammps_collisional = -row.collisional, lammps_streaming = -row.streaming;
    if (s.step <= 300 && pair != "hooke") {
      scale = std::max(scale, s.collisional.cwiseAbs().maxCoeff());
      early_difference = std::max({early_difference, (lammps_collisional - s.collisional).cwiseAbs().maxCoeff(),
                                   (lammps_streaming - s.streaming).cwiseAbs().maxCoeff()});
    }
    if (s.step <= scene.warmup_steps) continue;
    for (int c = 0; c < 4; ++c) {
      const auto [label, i, j] = kComponents[c];
      suite_series[c].push_back(s.collisional(i, j) + s.streaming(i, j));
      lammps_series[c].push_back(lammps_collisional(i, j) + lammps_streaming(i, j));
    }
  }
  if (pair != "hooke") {
    EXPECT_LT(early_difference, 1e-9 * scale) << "the samples of the first 300 steps should agree to round-off";
  }
  for (int c = 0; c < 4; ++c) {
    const Mean a = block_mean(suite_series[c]), b = block_mean(lammps_series[c]);
    const double z = (b.value - a.value) / std::hypot(a.error, b.error);
    EXPECT_LT(std::fabs(z), 4.0) << fmt::format("sigma_{}: suite {:.5g} +- {:.2g}, LAMMPS {:.5g} +- {:.2g}",
                                                kComponents[c].name, a.value, a.error, b.value, b.error);
    std::printf("%s sigma_%s: suite %.5g +- %.2g, LAMMPS (%s) %.5g +- %.2g, z = %.2f\n", name.c_str(),
                kComponents[c].name, a.value, a.error, pair.c_str(), b.value, b.error, z);
  }
  EXPECT_GT(block_mean(suite_series[3]).value, 0.0) << "sigma_xz should be positive";
}

TEST(LammpsStress, SeriesStyleMeanStressesEqualTheSuitesWithinStatisticalError) {
  compare_stresses(long_scene(ContactModel::series, 0.3), "series", "stress_series");
}

TEST(LammpsStress, HookeMeanStressesEqualTheSuitesParallelModelWithinStatisticalError) {
  compare_stresses(long_scene(ContactModel::parallel, 2.0), "hooke", "stress_hooke");
}

}  // namespace
}  // namespace shearbench
