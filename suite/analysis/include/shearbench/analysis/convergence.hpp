#pragma once
// Observed order of convergence from errors at several step sizes.

#include <span>

namespace shearbench {

// Least-squares slope of log|error| against log(dt). Throws std::invalid_argument
// for fewer than two points, mismatched sizes or a non-positive dt or error.
[[nodiscard]] double observed_order(std::span<const double> dt, std::span<const double> error);

}  // namespace shearbench
