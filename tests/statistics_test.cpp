// The statistics of a run (shearbench/analysis/statistics.hpp) and the shear-band detector
// (shearbench/analysis/shear_band.hpp) on synthetic data whose answers are known exactly.
//
// AR(1): x_t = rho x_{t-1} + sqrt(1 - rho^2) eps_t with unit-variance Gaussian
// eps has unit variance, autocorrelation rho^t, integrated autocorrelation time
// tau = (1/2)(1 + rho)/(1 - rho) and, for n >> tau, var(mean) = 2 tau / n.

#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/analysis/constitutive_fit.hpp>
#include <shearbench/analysis/convergence.hpp>
#include <shearbench/analysis/friction_law.hpp>
#include <shearbench/analysis/shear_band.hpp>
#include <shearbench/analysis/statistics.hpp>

namespace shearbench {
namespace {

std::vector<double> ar1(std::size_t n, double rho, std::uint64_t seed, double mean = 0.0) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(n);
  double value = noise(generator);  // stationary start
  const double drive = std::sqrt(1.0 - rho * rho);
  for (double& v : x) {
    v = mean + value;
    value = rho * value + drive * noise(generator);
  }
  return x;
}

TEST(Statistics, BlockingGivesTheKnownStandardErrorOfACorrelatedSeries) {
  constexpr std::size_t n = 1 << 14;
  for (const double rho : {0.0, 0.5, 0.9, 0.97}) {
    const double tau = 0.5 * (1.0 + rho) / (1.0 - rho);
    const double exact = std::sqrt(2.0 * tau / static_cast<double>(n));
    // Over 100 independent series the estimated error must match the exact one
    // on average (to 6 %), and the series means must scatter as it says (to
    // 20 %, three standard deviations of the sample SD of 100 values).
    double estimated = 0.0, scatter = 0.0;
    constexpr int series = 100;
    for (int s = 0; s < series; ++s) {
      const SeriesEstimate e = estimate_mean(ar1(n, rho, 1000 + static_cast<std::uint64_t>(s)));
      ASSERT_TRUE(e.converged) << "rho " << rho;
      estimated += e.standard_error / series;
      scatter += e.mean * e.mean / series;
    }
    EXPECT_NEAR(estimated / exact, 1.0, 0.06) << "rho " << rho;
    EXPECT_NEAR(std::sqrt(scatter) / exact, 1.0, 0.2) << "rho " << rho;
    // The naive error (as if independent) is too small by sqrt(2 tau): the
    // scan must not stop at block length 1 for a correlated series.
    if (rho >= 0.5) {
      EXPECT_GT(estimated, 1.5 / std::sqrt(static_cast<double>(n)));
    }
  }
}

TEST(Statistics, IntegratedAutocorrelationTimeOfAr1) {
  for (const double rho : {0.0, 0.5, 0.9, 0.97}) {
    const double tau = 0.5 * (1.0 + rho) / (1.0 - rho);
    double mean_estimate = 0.0;
    for (int s = 0; s < 10; ++s) {
      mean_estimate += integrated_autocorrelation_time(ar1(1 << 15, rho, 77 + static_cast<std::uint64_t>(s))) / 10;
    }
    EXPECT_NEAR(mean_estimate / tau, 1.0, 0.08) << "rho " << rho;
  }
  const std::vector<double> constant(100, 3.0);
  EXPECT_EQ(integrated_autocorrelation_time(constant), 0.5);
  const SeriesEstimate e = estimate_mean(constant);
  EXPECT_EQ(e.mean, 3.0);
  EXPECT_EQ(e.standard_error, 0.0);
}

TEST(Statistics, TooShortASeriesIsNotConvergedAndItsErrorIsALowerBound) {
  // 64 samples with tau ~ 50: no block length can qualify.
  const SeriesEstimate e = estimate_mean(ar1(64, 0.99, 5));
  EXPECT_FALSE(e.converged);
  EXPECT_GT(e.standard_error, 0.0);
}

TEST(Statistics, MserCutsTheTransientAndKeepsAStationarySeries) {
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    // A relaxation from +20 standard deviations with a decay time of 300 samples:
    // the transient is below the noise by about 900 samples (20 e^{-3} = 1).
    std::vector<double> x = ar1(20000, 0.5, seed);
    for (std::size_t t = 0; t < x.size(); ++t) x[t] += 20.0 * std::exp(-static_cast<double>(t) / 300.0);
    const std::size_t cut = steady_state_start(x);
    EXPECT_GT(cut, 600u) << "seed " << seed;
    EXPECT_LT(cut, 4000u) << "seed " << seed;
    EXPECT_LT(steady_state_start(ar1(20000, 0.5, seed + 100)), 2000u) << "seed " << seed;
  }
}

TEST(Statistics, RunsCombineWithTheirScatter) {
  std::vector<SeriesEstimate> runs;
  for (std::uint64_t seed = 0; seed < 30; ++seed) runs.push_back(estimate_mean(ar1(4096, 0.8, 500 + seed, 2.0)));
  const CombinedRuns c = combine_runs(runs);
  EXPECT_EQ(c.runs, 30u);
  const double exact = std::sqrt(2.0 * 4.5 / 4096.0 / 30.0);
  EXPECT_NEAR(c.mean, 2.0, 4.0 * exact);
  EXPECT_NEAR(c.standard_error / exact, 1.0, 0.3);
  EXPECT_NEAR(c.scatter_ratio, 1.0, 0.3);
  EXPECT_THROW((void)combine_runs(std::span<const SeriesEstimate>{}), std::invalid_argument);
}

TEST(Statistics, BadSeriesAreRefusedNamingTheSample) {
  std::vector<double> x(20, 1.0);
  x[7] = NAN;
  try {
    (void)estimate_mean(x);
    FAIL() << "a NaN sample was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("sample 7"), std::string::npos) << error.what();
  }
  EXPECT_THROW((void)estimate_mean(std::vector<double>(5, 1.0)), std::invalid_argument);
}

// Profiles of a box of side L = 20 with gamma = 0.1 (gamma L = 2) in 20 bins.
constexpr double kSide = 20.0;
constexpr double kShearRate = 0.1;
constexpr std::size_t kBins = 20;

double bin_centre(std::size_t k) { return (static_cast<double>(k) + 0.5) * kSide / kBins; }

std::vector<ProfileBin> profile(double (*velocity)(double), double standard_error, std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> noise(0.0, standard_error);
  std::vector<ProfileBin> bins(kBins);
  for (std::size_t k = 0; k < kBins; ++k) bins[k] = {velocity(bin_centre(k)) + noise(generator), standard_error, 500};
  return bins;
}

TEST(ShearBand, HomogeneousShearIsNotBandedEvenWithNoise) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const BandAnalysis a = analyse_velocity_profile(
        profile([](double z) { return kShearRate * (z - 10.0); }, 0.05, seed), kSide, kShearRate);
    EXPECT_FALSE(a.banded) << "seed " << seed;
    EXPECT_NEAR(a.half_shear_width, 0.5, 0.2) << "seed " << seed;
    EXPECT_LT(a.nonlinearity, 4.0 * a.noise) << "seed " << seed;
  }
}

TEST(ShearBand, TwoPlugsSlidingOnAThinLayerAreBandedAndTheLayerIsFound) {
  // Rigid plug below z = 13.5 moving at -1, above it at +1 (the jump gamma L = 2
  // sits in the layer around z = 13.5); the image across z = L matches: v(z + L)
  // = v(z) + 2 holds for the step profile.
  const auto plug = [](double z) { return z < 13.5 ? -1.0 : 1.0; };
  const BandAnalysis a = analyse_velocity_profile(profile(plug, 0.02, 3), kSide, kShearRate);
  EXPECT_TRUE(a.banded);
  EXPECT_LE(a.half_shear_width, 1.5 / kBins);
  EXPECT_NEAR(a.band_centre, 13.5, 1.0);
  EXPECT_NEAR(a.nonlinearity, 1.0 / std::sqrt(12.0), 0.05);
  // The same plugs under noise as large as the jump are not resolved.
  EXPECT_FALSE(analyse_velocity_profile(profile(plug, 2.0, 3), kSide, kShearRate).banded);
}

TEST(ShearBand, ABandAcrossTheShearedBoundaryIsFound) {
  // One rigid body: every bin moves at the same velocity, so the whole jump sits
  // across the Lees-Edwards boundary (z = 0 = L).
  const BandAnalysis a = analyse_velocity_profile(profile([](double) { return 0.3; }, 0.02, 9), kSide, kShearRate);
  EXPECT_TRUE(a.banded);
  EXPECT_TRUE(a.band_centre < 1.5 || a.band_centre > kSide - 1.5) << a.band_centre;
}

TEST(ShearBand, EmptyBinsAreSkippedAndOnsetNeedsPersistence) {
  std::vector<ProfileBin> bins = profile([](double z) { return kShearRate * z; }, 0.01, 1);
  for (std::size_t k = 0; k < kBins; k += 3) bins[k] = {NAN, NAN, 0};
  EXPECT_FALSE(analyse_velocity_profile(bins, kSide, kShearRate).banded);
  std::vector<ProfileBin> too_few(kBins, ProfileBin{NAN, NAN, 0});
  EXPECT_THROW((void)analyse_velocity_profile(too_few, kSide, kShearRate), std::invalid_argument);
  EXPECT_THROW((void)analyse_velocity_profile(bins, kSide, 0.0), std::invalid_argument);

  BandAnalysis yes, no;
  yes.banded = true;
  const std::vector<BandAnalysis> series{no, yes, no, yes, yes, yes, yes, no};
  ASSERT_TRUE(band_onset(series, 3).has_value());
  EXPECT_EQ(*band_onset(series, 3), 3u);
  EXPECT_FALSE(band_onset(series, 5).has_value());
}

// Weighted least squares on points drawn from a known line with known errors:
// the fit's parameters lie within their standard errors' reach of the truth
// over many draws, and chi^2 per degree of freedom averages 1.
// mu(I) from a stress whose answer is worked out by hand: p = 3, rho_p = 3 /
// (4 pi) for a = m = 1 (sphere volume 4 pi / 3), so I = gamma 2 a / sqrt(p /
// rho_p) = 0.02 / sqrt(4 pi) and mu = sigma_xz / p = 0.5; a negative shear rate
// flips the sign of sigma_xz in mu, not of I; no compression, no mu(I).
TEST(FrictionLaw, GivesTheInertialNumberAndFrictionOfAKnownStress) {
  ShearScene scene;
  scene.shear_rate = 0.01;
  const MeanWithError xx{-2.0, 0.03}, yy{-3.0, 0.03}, zz{-4.0, 0.03}, xz{1.5, 0.06};
  const std::optional<FrictionLaw> law = friction_law(scene, xx, yy, zz, xz);
  ASSERT_TRUE(law.has_value());
  EXPECT_NEAR(law->inertial_number, 0.02 / std::sqrt(4.0 * std::numbers::pi), 1e-15);
  EXPECT_NEAR(law->friction, 0.5, 1e-15);
  // se(p) = 0.03; se(I) = I se(p) / (2 p); se(mu) = hypot(0.06 / 3, 0.5 * 0.03 / 3).
  EXPECT_NEAR(law->inertial_number_standard_error, law->inertial_number * 0.03 / 6.0, 1e-15);
  EXPECT_NEAR(law->friction_standard_error, std::hypot(0.02, 0.005), 1e-15);
  scene.shear_rate = -0.01;
  const MeanWithError negative_xz{-1.5, 0.06};
  EXPECT_NEAR(friction_law(scene, xx, yy, zz, negative_xz)->friction, 0.5, 1e-15);
  EXPECT_FALSE(friction_law(scene, MeanWithError{1.0, 0.0}, yy, MeanWithError{2.0, 0.0}, xz).has_value());
}

// The accuracy study's orders: only the asymptotic range counts (dt <=
// kOrderFitLargestStep, errors above the round-off floor), and fewer than three
// such points give no order.
TEST(Convergence, FittedOrderKeepsOnlyTheAsymptoticRange) {
  std::vector<std::pair<double, double>> second_order;
  for (const double dt : {0.2, 0.1, 0.05, 0.025, 0.0125, 0.00625}) second_order.push_back({dt, 3.0 * dt * dt});
  second_order.push_back({0.003, 1e-13});  // at the floor of double
  second_order[0].second = 1.0;            // outside the range: would spoil a fit over every point
  EXPECT_NEAR(fitted_order(second_order, "double"), 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(fitted_order({{0.05, 1e-3}, {0.025, 2.5e-4}}, "double")));
  EXPECT_TRUE(std::isnan(fitted_order({{0.05, 1e-7}, {0.025, 5e-7}, {0.0125, 2e-7}}, "float")));
}

TEST(ConstitutiveFit, WeightedLineRecoversAKnownLineWithHonestErrors) {
  std::mt19937_64 generator(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  double pull_intercept = 0.0, pull_slope = 0.0, chi = 0.0;
  constexpr int draws = 400;
  for (int d = 0; d < draws; ++d) {
    std::vector<CoefficientPoint> points;
    for (int k = 0; k < 6; ++k) {
      const double x = 0.01 * (k + 1), error = 0.05 * (1 + k % 3);
      points.push_back({x, 0.3 + 12.0 * x + error * noise(generator), error});
    }
    const LinearFit fit = fit_linear(points);
    pull_intercept += std::pow((fit.intercept - 0.3) / fit.intercept_standard_error, 2) / draws;
    pull_slope += std::pow((fit.slope - 12.0) / fit.slope_standard_error, 2) / draws;
    chi += fit.chi_squared_per_degree / draws;
  }
  // Mean squared pulls are 1 for honest errors (400 draws: +-0.07 each).
  EXPECT_NEAR(pull_intercept, 1.0, 0.25);
  EXPECT_NEAR(pull_slope, 1.0, 0.25);
  EXPECT_NEAR(chi, 1.0, 0.15);
  EXPECT_THROW((void)fit_linear({{0.1, 1.0, 0.1}, {0.1, 2.0, 0.1}}), std::invalid_argument);
  EXPECT_THROW((void)fit_linear({{0.1, 1.0, 0.1}, {0.2, 2.0, 0.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace shearbench
