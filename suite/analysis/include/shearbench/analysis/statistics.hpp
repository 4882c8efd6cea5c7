#pragma once
// Statistics of correlated time series (stress samples of a sheared box): the
// start of the steady state, the mean with a standard error that accounts for
// the correlation, the integrated autocorrelation time, and independent runs
// (seeds) combined. Definitions and the rules chosen: reference/PHYSICS.md
// ("Statistics of a run"). Units: those of the series; times in samples.

#include <cstddef>
#include <span>
#include <vector>

namespace shearbench {

// One level of the blocking transformation: the series averaged in blocks of
// block_length samples, and the standard error of the mean that those blocks
// would give if they were independent, with its own uncertainty.
struct BlockingLevel {
  std::size_t block_length = 0;
  std::size_t blocks = 0;
  double standard_error = 0.0;
  double standard_error_uncertainty = 0.0;  // standard_error / sqrt(2 (blocks - 1))
};

struct SeriesEstimate {
  std::size_t samples = 0;
  double mean = 0.0;
  double variance = 0.0;  // of single samples, unbiased
  // Of the mean: the blocking estimate at the optimal block length.
  double standard_error = 0.0;
  std::size_t block_length = 0;  // chosen; 0 when no level qualified
  // False when no block length met the rule (too short a series for its
  // correlation): standard_error is then the largest of the scan, a lower bound.
  bool converged = false;
  // Integrated autocorrelation time in samples, tau = 1/2 + sum_t rho(t), so
  // that var(mean) = 2 tau variance / samples (tau = 1/2 for white noise).
  double autocorrelation_time = 0.0;
  std::vector<BlockingLevel> levels;  // block lengths 1, 2, 4, ... while at least 4 blocks remain
};

// Mean, blocking scan (Flyvbjerg and Petersen 1989) with the optimal level of
// Lee, Kent and Towler (2011): the smallest block length B with
// B^3 > 2 n (SE(B) / SE(1))^4; and the windowed autocorrelation time. Throws
// std::invalid_argument for fewer than 8 samples or a non-finite one, naming it.
[[nodiscard]] SeriesEstimate estimate_mean(std::span<const double> series);

// Sokal's self-consistent window: tau(M) = 1/2 + sum_{t=1}^{M} rho(t) at the
// smallest M with M >= window_factor tau(M) (window_factor 5 is his choice).
// Returns 1/2 for a constant series. Throws for fewer than 2 samples.
[[nodiscard]] double integrated_autocorrelation_time(std::span<const double> series, double window_factor = 5.0);

// The steady state's first sample by the MSER-5 rule (White 1997): the
// truncation d (a multiple of `batch` samples, within the first half) that
// minimises the squared standard error of the remaining batch means, i.e.
// sum (y - mean)^2 / (n - d)^2 over batch means y. Throws for fewer than
// 4 batches.
[[nodiscard]] std::size_t steady_state_start(std::span<const double> series, std::size_t batch = 5);

// Independent runs (seeds) of one point combined: the mean of their means, with
// the standard error from their scatter (runs >= 2) and, for comparison, from
// their own standard errors. scatter_ratio = scatter-based / own-based SE: near
// 1 when each run's error bar is honest.
struct CombinedRuns {
  std::size_t runs = 0;
  double mean = 0.0;
  double standard_error = 0.0;      // from the scatter of the run means (runs >= 2), else the run's own
  double own_standard_error = 0.0;  // sqrt(sum SE_i^2) / runs
  double scatter_ratio = 0.0;       // standard_error / own_standard_error (0 for one run)
};
[[nodiscard]] CombinedRuns combine_runs(std::span<const SeriesEstimate> runs);

}  // namespace shearbench
