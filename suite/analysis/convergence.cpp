#include <shearbench/analysis/convergence.hpp>

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace shearbench {

double observed_order(std::span<const double> dt, std::span<const double> error) {
  if (dt.size() != error.size() || dt.size() < 2) {
    throw std::invalid_argument(
        fmt::format("observed order needs at least two (dt, error) pairs, got {} and {}", dt.size(), error.size()));
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < dt.size(); ++k) {
    if (!(dt[k] > 0.0) || !(std::fabs(error[k]) > 0.0)) {
      throw std::invalid_argument(
          fmt::format("observed order needs dt > 0 and error != 0, got dt = {}, error = {}", dt[k], error[k]));
    }
    const double x = std::log(dt[k]), y = std::log(std::fabs(error[k]));
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const auto n = static_cast<double>(dt.size());
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace shearbench
