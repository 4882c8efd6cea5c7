#include <shearbench/analysis/friction_law.hpp>

#include <cmath>
#include <numbers>

namespace shearbench {

std::optional<FrictionLaw> friction_law(const ShearScene& scene, const MeanWithError& sigma_xx,
                                        const MeanWithError& sigma_yy, const MeanWithError& sigma_zz,
                                        const MeanWithError& sigma_xz) {
  const double pressure = -(sigma_xx.mean + sigma_yy.mean + sigma_zz.mean) / 3.0;
  if (!(pressure > 0.0)) return std::nullopt;
  const double pressure_se = (sigma_xx.standard_error + sigma_yy.standard_error + sigma_zz.standard_error) / 3.0;
  const double density = scene.mass / (4.0 / 3.0 * std::numbers::pi * std::pow(scene.radius, 3));
  const double rate = std::fabs(scene.shear_rate);
  FrictionLaw law;
  law.inertial_number = rate * 2.0 * scene.radius / std::sqrt(pressure / density);
  law.inertial_number_standard_error = 0.5 * law.inertial_number * pressure_se / pressure;
  const double sign = scene.shear_rate > 0 ? 1.0 : -1.0;
  law.friction = sign * sigma_xz.mean / pressure;
  law.friction_standard_error = std::hypot(sigma_xz.standard_error / pressure, law.friction * pressure_se / pressure);
  return law;
}

}  // namespace shearbench
