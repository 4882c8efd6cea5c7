#include <shearbench/analysis/convergence.hpp>

#include <cmath>
#include <limits>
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

double fitted_order(const std::vector<std::pair<double, double>>& dt_error, std::string_view precision) {
  const double round_off_floor = precision == "float" ? 1e-6 : 1e-12;
  std::vector<double> steps, errors;
  for (const auto& [dt, error] : dt_error) {
    if (dt <= kOrderFitLargestStep && error > round_off_floor) {
      steps.push_back(dt);
      errors.push_back(error);
    }
  }
  return steps.size() >= 3 ? observed_order(steps, errors) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace shearbench
