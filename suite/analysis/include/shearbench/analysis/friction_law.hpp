#pragma once
// The mu(I) rheology of a sheared point (reference/PHYSICS.md section 7): the
// inertial number I = |gamma| d / sqrt(p / rho_p) and the friction coefficient
// mu = sigma_xz sign(gamma) / p, from the mean total stress. Stresses are
// tension positive, so sigma_xz > 0 for gamma > 0 and p = -(sigma_xx + sigma_yy
// + sigma_zz) / 3 > 0 in compression (mu = -P_xz / p in the compression-positive
// convention). Units: the scene's (a, m, T_n); I and mu are dimensionless.

#include <optional>

#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

// A mean with its standard error.
struct MeanWithError {
  double mean = 0.0;
  double standard_error = 0.0;
};

struct FrictionLaw {
  double inertial_number = 0.0, inertial_number_standard_error = 0.0;
  double friction = 0.0, friction_standard_error = 0.0;  // mu
};

// Standard errors by first-order propagation: the pressure's as (se_xx + se_yy
// + se_zz) / 3, the bound for any correlation of the three, then sigma_xz and p
// taken as independent. None where p <= 0 (no compressed steady state).
[[nodiscard]] std::optional<FrictionLaw> friction_law(const ShearScene& scene, const MeanWithError& sigma_xx,
                                                      const MeanWithError& sigma_yy, const MeanWithError& sigma_zz,
                                                      const MeanWithError& sigma_xz);

}  // namespace shearbench
