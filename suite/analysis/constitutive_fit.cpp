#include <shearbench/analysis/constitutive_fit.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/format.h>

namespace shearbench {

LinearFit fit_linear(const std::vector<CoefficientPoint>& points) {
  std::set<double> distinct;
  for (const CoefficientPoint& p : points) {
    if (!(p.standard_error > 0.0) || !std::isfinite(p.value) || !std::isfinite(p.x)) {
      throw std::invalid_argument(
          fmt::format("a fit point at x = {} has value {} and standard error {}: the value "
                      "must be finite and the standard error positive",
                      p.x, p.value, p.standard_error));
    }
    distinct.insert(p.x);
  }
  if (points.size() < 2 || distinct.size() < 2) {
    throw std::invalid_argument(fmt::format("a line needs at least 2 points at 2 distinct x; got {} points at {} x",
                                            points.size(), distinct.size()));
  }
  // Normal equations A^T W A c = A^T W y of the rows (1, x), accumulated as
  // fixed-size sums (no dynamic matrices for two unknowns).
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d right = Eigen::Vector2d::Zero();
  for (const CoefficientPoint& p : points) {
    const double weight = 1.0 / (p.standard_error * p.standard_error);
    const Eigen::Vector2d row(1.0, p.x);
    normal += weight * row * row.transpose();
    right += weight * p.value * row;
  }
  const Eigen::Vector2d solution = normal.ldlt().solve(right);
  const Eigen::Matrix2d covariance = normal.inverse();
  double chi_squared = 0.0;
  for (const CoefficientPoint& p : points) {
    const double residual = (solution(0) + solution(1) * p.x - p.value) / p.standard_error;
    chi_squared += residual * residual;
  }
  LinearFit fit;
  fit.points = points.size();
  fit.intercept = solution(0);
  fit.slope = solution(1);
  fit.intercept_standard_error = std::sqrt(covariance(0, 0));
  fit.slope_standard_error = std::sqrt(covariance(1, 1));
  fit.chi_squared_per_degree = points.size() > 2 ? chi_squared / static_cast<double>(points.size() - 2)
                                                 : std::numeric_limits<double>::quiet_NaN();
  return fit;
}

}  // namespace shearbench
