#pragma once
// Least-squares fits of the coefficients C1..C4 of the constitutive model
// (reference/PHYSICS.md, section 7.1) across the shear rates of a study: at each
// volume fraction and T_n/T_r, C_i = intercept + slope x with x = T_r |e| and
// |e| = sqrt(2 e:e) (= gamma in simple shear), weighted by 1/SE^2 of each point's
// C_i. The paper's reading is that C2 grows linearly with the shear rate below
// the transition (slope > 0) and does not depend on it above (slope = 0).

#include <string>
#include <vector>

namespace shearbench {

struct CoefficientPoint {
  double x = 0.0;  // T_r |e|
  double value = 0.0;
  double standard_error = 0.0;  // > 0
};

struct LinearFit {
  std::size_t points = 0;
  double intercept = 0.0, intercept_standard_error = 0.0;
  double slope = 0.0, slope_standard_error = 0.0;
  // Sum of squared weighted residuals over points - 2 (the goodness of fit: near
  // 1 when the line describes the points within their error bars); NaN with
  // 2 points.
  double chi_squared_per_degree = 0.0;
};

// Weighted least squares with Eigen. Throws std::invalid_argument for fewer than
// 2 points, fewer than 2 distinct x, or a standard error that is not positive.
[[nodiscard]] LinearFit fit_linear(const std::vector<CoefficientPoint>& points);

}  // namespace shearbench
