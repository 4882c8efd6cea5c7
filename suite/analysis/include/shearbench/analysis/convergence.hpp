#pragma once
// Observed order of convergence from errors at several step sizes.

#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace shearbench {

// Least-squares slope of log|error| against log(dt). Throws std::invalid_argument
// for fewer than two points, mismatched sizes or a non-positive dt or error.
[[nodiscard]] double observed_order(std::span<const double> dt, std::span<const double> error);

// The largest step of the asymptotic range the accuracy study fits its orders
// over [T_n].
inline constexpr double kOrderFitLargestStep = 0.05;

// The observed order of (dt, error) pairs over the asymptotic range: the
// points with dt <= kOrderFitLargestStep whose error is above the precision's
// round-off floor ("double": 1e-12, "float": 1e-6), where the error no longer
// falls with dt. NaN with fewer than three such points.
[[nodiscard]] double fitted_order(const std::vector<std::pair<double, double>>& dt_error, std::string_view precision);

}  // namespace shearbench
