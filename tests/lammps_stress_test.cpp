// Mean stresses of shearbench-lammps against this suite on the same exported
// scene: sample for sample while the trajectories still agree (this checks that
// the deck's computes measure what the suite measures), then the means over
// long independent runs, resolved to a few percent.
//
// Design (the scene below: N = 500, phi = 0.5, gamma T_n = 0.1, dt = 0.02 T_n,
// 10000 steps of which 2000 warm-up, i.e. strain 16 averaged):
// - Independent runs: `seeds` packing seeds per side, distinct between the
//   suite (100, 101, ...), LAMMPS (200, ...) and the control (300, ...), so that
//   no two compared runs share a start. The round-off check of the first 300
//   steps uses a separate short suite run from the first LAMMPS run's seed,
//   which enters no mean.
// - Per run, estimate_mean; per side, combine_runs; the variance of one run is
//   pooled over the two sides' scatter, so no model of the autocorrelation
//   enters. One run's relative standard deviation, measured over 12 seeds a
//   side: series scene sigma_xz 3.1 % (suite) and 1.8 % (LAMMPS), p 1.6 % and
//   1.2 %; hooke scene sigma_xz 1.3 % and 1.4 %, p 1.2 % and 1.3 %. Hence 16
//   seeds for the series scene (SE(difference) = s sqrt(2/16), 30 degrees of
//   freedom) and 10 for the hooke scene (s sqrt(2/10), 18 degrees of freedom).
// - Threshold |t| < 4: with t tails a false alarm has probability 4e-4 per
//   comparison (series) and 8e-4 (hooke), 2.4e-3 for the 4 comparisons.
//   Resolution (4 SE, a bias detected half the time; 1.3x that with 90 %
//   power): series 3.5 % (sigma_xz) and 2 % (p), hooke 2.4 % and 2.2 %
//   (measured 3.7 %, 2.3 %, 2.5 %, 2.3 %). Every comparison asserts
//   4 SE < 5 % of the mean.
// - Negative control: the suite's other contact model with the same K, R and
//   r0 (parallel against LAMMPS's series style, series against its hooke
//   style) must be told apart, by the rule that fails the comparison itself
//   (some component beyond the threshold). At T_n/T_r = 0.3 the series and
//   parallel laws differ at first order in T_n/T_r: sigma_xz by 8-9 % and p by
//   6-7 % (measured -9.4 % and -6.8 %, t = -7.3 and -5.5; expected t about 7
//   for sigma_xz, missed with probability 1e-3).
// - Not resolved: gran/hooke and the suite's parallel model differ by
//   R dt |u_t|^2 / 2r in the tangential force (within 0.5 %); their mean
//   stresses differed by +0.6 % and +0.8 % (t = 1.1 and 1.7, 12 seeds). Telling
//   that apart at 4 SE with high power needs SE of about 0.13 %, some 20 times
//   the runs (about 200 LAMMPS runs, 5 minutes of CPU): out of this budget.
// CPU time: a LAMMPS run is about 1.4 s, a suite run (soa) about 0.25 s; both
// tests together 50 s of user time (measured with /usr/bin/time).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <shearbench/harness/shear_run.hpp>
#include <shearbench/analysis/statistics.hpp>
#include <shearbench/formats/lammps_export.hpp>

#include "lammps/lammps_support.hpp"

namespace shearbench {
namespace {

// |t| above this is a detected difference (false alarm 6e-4 per comparison at 22 degrees of freedom).
constexpr double kThreshold = 4.0;
// The resolution every comparison must reach: kThreshold standard errors of the difference, relative to the mean.
constexpr double kRequiredResolution = 0.05;
// The suite's side runs on a fast kernel, itself checked against the oracle over long runs (kernel_statistics_test).
constexpr const char* kSuiteKernel = "soa";

// Strain 20 at gamma T_n = 0.1; moderately dense so that the box keeps flowing.
ShearScene long_scene(ContactModel model, double ratio, std::uint64_t seed) {
  ShearScene scene;
  scene.particles = 500;
  scene.volume_fraction = 0.5;
  scene.model = model;
  scene.law = ContactLaw::from_ratio(1.0, ratio, scene.mass, 2.0);
  scene.shear_rate = 0.1;
  scene.dt = 0.02;
  scene.steps = 10000;
  scene.warmup_steps = 2000;
  scene.sample_every = 10;
  scene.seed = seed;
  scene.packing_sweeps = 200;
  scene.kernel = kSuiteKernel;
  return scene;
}

enum Component { kShearStress = 0, kPressure = 1 };
constexpr const char* kComponentNames[] = {"sigma_xz", "p"};

// Independent runs of one side: per component, one estimate per seed.
struct Runs {
  std::vector<SeriesEstimate> of[2];
  void add(const std::vector<Mat3>& sigma) {
    std::vector<double> series[2];
    for (const Mat3& s : sigma) {
      series[kShearStress].push_back(s(0, 2));
      series[kPressure].push_back(-s.trace() / 3.0);
    }
    for (int c = 0; c < 2; ++c) of[c].push_back(estimate_mean(series[c]));
  }
};

Runs suite_runs(ContactModel model, double ratio, std::uint64_t first_seed, int seeds) {
  Runs runs;
  for (int i = 0; i < seeds; ++i) {
    const ShearScene scene = long_scene(model, ratio, first_seed + static_cast<std::uint64_t>(i));
    const ShearResult result = run_shear(validate(scene));
    std::vector<Mat3> sigma;
    for (const StressSample& s : result.samples) {
      if (s.step > scene.warmup_steps) sigma.push_back(s.collisional + s.streaming);
    }
    runs.add(sigma);
  }
  return runs;
}

// LAMMPS's stress rows of one exported scene (step 0 first: fix ave/time writes it).
std::vector<lammps_test::StressRow> lammps_run(const ShearScene& scene, const std::string& pair,
                                               const std::string& name) {
  const auto folder = lammps_test::work_folder(name);
  export_lammps(validate(scene), folder);
  const int status = lammps_test::run_driver(folder, fmt::format("-in scene.in -log log.txt -var pair {}", pair));
  EXPECT_EQ(status, 0) << lammps_test::tail(folder / "screen.txt");
  if (status != 0) return {};
  return lammps_test::read_stress(folder / "stress.txt");
}

// The suite's sigma from a LAMMPS row: LAMMPS's computes are momentum fluxes
// (compression positive); the suite's sigma is tension positive.
Mat3 suite_sigma(const lammps_test::StressRow& row) { return -(row.collisional + row.streaming); }

// Two independent sides compared with a two-sample t statistic, the variance of
// one run pooled over both sides' scatter (combine_runs).
struct Comparison {
  double difference = 0.0;  // mean(tested) - mean(reference)
  double reference_mean = 0.0;
  double standard_error = 0.0;  // of the difference
  double t = 0.0;
  [[nodiscard]] double resolution() const { return kThreshold * standard_error / std::fabs(reference_mean); }
};

Comparison compare(const std::vector<SeriesEstimate>& tested, const std::vector<SeriesEstimate>& reference) {
  const CombinedRuns a = combine_runs(tested), b = combine_runs(reference);
  const auto run_variance = [](const CombinedRuns& c) {
    return c.standard_error * c.standard_error * static_cast<double>(c.runs);
  };
  const double pooled =
      (run_variance(a) * static_cast<double>(a.runs - 1) + run_variance(b) * static_cast<double>(b.runs - 1)) /
      static_cast<double>(a.runs + b.runs - 2);
  Comparison c;
  c.reference_mean = b.mean;
  c.difference = a.mean - b.mean;
  c.standard_error = std::sqrt(pooled * (1.0 / static_cast<double>(a.runs) + 1.0 / static_cast<double>(b.runs)));
  c.t = c.difference / c.standard_error;
  return c;
}

void compare_stresses(ContactModel model, ContactModel other_model, double ratio, int seeds, const std::string& pair,
                      const std::string& name) {
  // LAMMPS: seeds 200, 201, ...
  Runs lammps;
  for (int i = 0; i < seeds; ++i) {
    const ShearScene scene = long_scene(model, ratio, 200 + static_cast<std::uint64_t>(i));
    const auto rows = lammps_run(scene, pair, fmt::format("{}_{}", name, i));
    ASSERT_EQ(rows.size(), scene.steps / scene.sample_every + 1);
    std::vector<Mat3> sigma;
    for (const auto& row : rows) {
      if (row.step > scene.warmup_steps) sigma.push_back(suite_sigma(row));
    }
    lammps.add(sigma);
    if (i != 0 || pair == "hooke") continue;
    // The first 300 steps from the same start agree to round-off (a short suite
    // run, not part of any mean).
    ShearScene early = scene;
    early.steps = 300;
    early.warmup_steps = 0;
    const ShearResult suite = run_shear(validate(early));
    double scale = 0.0, early_difference = 0.0;
    for (std::size_t k = 0; k < suite.samples.size(); ++k) {
      const StressSample& s = suite.samples[k];
      const auto& row = rows[k + 1];
      ASSERT_EQ(row.step, s.step);
      scale = std::max(scale, s.collisional.cwiseAbs().maxCoeff());
      early_difference = std::max({early_difference, (-row.collisional - s.collisional).cwiseAbs().maxCoeff(),
                                   (-row.streaming - s.streaming).cwiseAbs().maxCoeff()});
    }
    EXPECT_LT(early_difference, 1e-9 * scale) << "the samples of the first 300 steps should agree to round-off";
  }
  // The suite: seeds 100, 101, ...; the control (the other model): seeds 300, 301, ...
  const Runs suite = suite_runs(model, ratio, 100, seeds);
  const Runs control = suite_runs(other_model, ratio, 300, seeds);

  // The other model is told apart when some component differs beyond the
  // threshold, the rule by which the comparison itself fails.
  double control_t = 0.0;
  for (int c = 0; c < 2; ++c) {
    SCOPED_TRACE(kComponentNames[c]);
    const Comparison same = compare(lammps.of[c], suite.of[c]);
    const Comparison other = compare(control.of[c], lammps.of[c]);
    control_t = std::max(control_t, std::fabs(other.t));
    const CombinedRuns l = combine_runs(lammps.of[c]), s = combine_runs(suite.of[c]);
    std::printf(
        "%s %s: suite %.6g +- %.2g (scatter/own SE %.2f), LAMMPS (%s) %.6g +- %.2g (%.2f): %+.2f %%, "
        "t = %+.2f, resolution (%.0f SE) %.2f %%; other model %+.2f %%, t = %+.2f\n",
        name.c_str(), kComponentNames[c], s.mean, s.standard_error, s.scatter_ratio, pair.c_str(), l.mean,
        l.standard_error, l.scatter_ratio, 100.0 * same.difference / same.reference_mean, same.t, kThreshold,
        100.0 * same.resolution(), 100.0 * other.difference / other.reference_mean, other.t);
    EXPECT_GT(s.mean, 0.0) << "should be positive in steady shear";
    EXPECT_LT(same.resolution(), kRequiredResolution) << "the comparison cannot resolve a few percent";
    EXPECT_LT(std::fabs(same.t), kThreshold) << fmt::format("suite {:.6g} +- {:.2g}, LAMMPS {:.6g} +- {:.2g}", s.mean,
                                                            s.standard_error, l.mean, l.standard_error);
  }
  // Negative control: the other law is told apart.
  EXPECT_GT(control_t, kThreshold) << "the suite's other contact model would pass against LAMMPS";
}

TEST(LammpsStress, SeriesStyleMeanStressesEqualTheSuitesToAFewPercent) {
  compare_stresses(ContactModel::series, ContactModel::parallel, 0.3, 16, "series", "stress_series");
}

TEST(LammpsStress, HookeMeanStressesEqualTheSuitesParallelModelToAFewPercent) {
  compare_stresses(ContactModel::parallel, ContactModel::series, 2.0, 10, "hooke", "stress_hooke");
}

}  // namespace
}  // namespace shearbench
