#include <shearbench/analysis/statistics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace shearbench {
namespace {

void require_finite_samples(std::span<const double> series, std::size_t minimum, const char* what) {
  if (series.size() < minimum) {
    throw std::invalid_argument(
        fmt::format("{} needs at least {} samples; the series has {}", what, minimum, series.size()));
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    if (!std::isfinite(series[k])) {
      throw std::invalid_argument(fmt::format("{}: sample {} of the series is {}", what, k, series[k]));
    }
  }
}

double mean_of(std::span<const double> values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double unbiased_variance(std::span<const double> values, double mean) {
  double sum = 0.0;
  for (const double v : values) sum += (v - mean) * (v - mean);
  return sum / static_cast<double>(values.size() - 1);
}

}  // namespace

double integrated_autocorrelation_time(std::span<const double> series, double window_factor) {
  require_finite_samples(series, 2, "the autocorrelation time");
  const std::size_t n = series.size();
  const double mean = mean_of(series);
  double c0 = 0.0;
  for (const double v : series) c0 += (v - mean) * (v - mean);
  c0 /= static_cast<double>(n);
  if (c0 == 0.0) return 0.5;
  double tau = 0.5;
  for (std::size_t lag = 1; lag < n; ++lag) {
    double c = 0.0;
    for (std::size_t k = 0; k + lag < n; ++k) c += (series[k] - mean) * (series[k + lag] - mean);
    tau += c / static_cast<double>(n) / c0;
    if (static_cast<double>(lag) >= window_factor * tau) break;
  }
  return tau;
}

SeriesEstimate estimate_mean(std::span<const double> series) {
  require_finite_samples(series, 8, "a mean with a standard error");
  SeriesEstimate e;
  e.samples = series.size();
  e.mean = mean_of(series);
  e.variance = unbiased_variance(series, e.mean);

  std::vector<double> blocks(series.begin(), series.end());
  for (std::size_t length = 1; blocks.size() >= 4; length *= 2) {
    const double m = mean_of(blocks);
    BlockingLevel level;
    level.block_length = length;
    level.blocks = blocks.size();
    level.standard_error = std::sqrt(unbiased_variance(blocks, m) / static_cast<double>(blocks.size()));
    level.standard_error_uncertainty = level.standard_error / std::sqrt(2.0 * static_cast<double>(blocks.size() - 1));
    e.levels.push_back(level);
    // The next level: pairs averaged (an odd last sample is dropped).
    std::vector<double> next(blocks.size() / 2);
    for (std::size_t k = 0; k < next.size(); ++k) next[k] = 0.5 * (blocks[2 * k] + blocks[2 * k + 1]);
    blocks = std::move(next);
  }
  const double first = e.levels.front().standard_error;
  double largest = 0.0;
  for (const BlockingLevel& level : e.levels) {
    largest = std::max(largest, level.standard_error);
    if (e.converged || first == 0.0) continue;
    const double ratio = level.standard_error / first;
    const double b = static_cast<double>(level.block_length);
    if (b * b * b > 2.0 * static_cast<double>(e.samples) * ratio * ratio * ratio * ratio) {
      e.converged = true;
      e.block_length = level.block_length;
      e.standard_error = level.standard_error;
    }
  }
  if (first == 0.0) {
    e.converged = true;  // a constant series: its mean is exact
    e.block_length = 1;
  } else if (!e.converged) {
    e.standard_error = largest;
  }
  e.autocorrelation_time = integrated_autocorrelation_time(series);
  return e;
}

std::size_t steady_state_start(std::span<const double> series, std::size_t batch) {
  if (batch == 0) throw std::invalid_argument("the MSER batch length is 0; it must be at least 1");
  require_finite_samples(series, 4 * batch, "the steady-state cut (MSER)");
  const std::size_t batches = series.size() / batch;
  std::vector<double> means(batches);
  for (std::size_t b = 0; b < batches; ++b) {
    means[b] = mean_of(series.subspan(b * batch, batch));
  }
  // Suffix sums give every truncation's mean and squared deviation in O(n).
  std::vector<double> sum(batches + 1, 0.0), sum_squares(batches + 1, 0.0);
  for (std::size_t b = batches; b-- > 0;) {
    sum[b] = sum[b + 1] + means[b];
    sum_squares[b] = sum_squares[b + 1] + means[b] * means[b];
  }
  std::size_t best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= batches / 2; ++d) {
    const double kept = static_cast<double>(batches - d);
    const double deviation = std::max(0.0, sum_squares[d] - sum[d] * sum[d] / kept);
    const double value = deviation / (kept * kept);
    if (value < best_value) {
      best_value = value;
      best = d;
    }
  }
  return best * batch;
}

CombinedRuns combine_runs(std::span<const SeriesEstimate> runs) {
  if (runs.empty()) throw std::invalid_argument("no runs to combine: at least one is needed");
  CombinedRuns c;
  c.runs = runs.size();
  double own = 0.0;
  for (const SeriesEstimate& r : runs) {
    c.mean += r.mean;
    own += r.standard_error * r.standard_error;
  }
  const double count = static_cast<double>(runs.size());
  c.mean /= count;
  c.own_standard_error = std::sqrt(own) / count;
  if (runs.size() < 2) {
    c.standard_error = c.own_standard_error;
    return c;
  }
  double scatter = 0.0;
  for (const SeriesEstimate& r : runs) scatter += (r.mean - c.mean) * (r.mean - c.mean);
  c.standard_error = std::sqrt(scatter / (count - 1.0) / count);
  c.scatter_ratio = c.own_standard_error > 0.0 ? c.standard_error / c.own_standard_error : 0.0;
  return c;
}

}  // namespace shearbench
