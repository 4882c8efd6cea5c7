#include <shearbench/harness/stability.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/io/validate.hpp>

namespace shearbench {
namespace {

// Largest dt with omega^2 dt^2 g(h) < 2 (1 + e^{-h}), h = dt / T_r, g = (1 - e^{-h})/h
// (series model, see the header). The left side minus the right grows with dt
// and is <= 0 at dt = 2/omega, so the root is bracketed and found by bisection.
double series_dt_max(double omega, double relaxation_time) {
  const double elastic = 2.0 / omega;
  if (std::isinf(relaxation_time)) return elastic;
  auto excess = [&](double dt) {
    const double h = dt / relaxation_time;
    const double gain = -std::expm1(-h) / h;
    return omega * omega * dt * dt * gain - 2.0 * (1.0 + std::exp(-h));
  };
  double lo = elastic, hi = 2.0 * elastic;
  while (excess(hi) < 0.0) {
    lo = hi;
    hi *= 2.0;
  }
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) < 0.0 ? lo : hi) = mid;
  }
  return lo;
}

// Explicit Euler on df/dt (contact_scheme.hpp): q = 1 - h, g = 1, so the
// mode's z^2 - (2 - h - Omega^2) z + (1 - h) = 0 has its roots inside the unit
// circle iff 0 < h < 2 and Omega^2 < 2 (2 - h): omega^2 dt^2 + 2 dt/T_r < 4,
// dt < 4 / (sqrt(1/T_r^2 + 4 omega^2) + 1/T_r), and dt < 2 T_r.
double euler_dt_max(double omega, double relaxation_time) {
  const double rate = 1.0 / relaxation_time;  // 0 for an infinite T_r
  return std::min(4.0 / (std::sqrt(rate * rate + 4.0 * omega * omega) + rate), 2.0 * relaxation_time);
}

// sqrt(T_r^2 + 4/omega^2) - T_r, written without the cancellation.
double parallel_dt_max(double omega, double relaxation_time) {
  const double a = 4.0 / (omega * omega);
  return a / (std::sqrt(relaxation_time * relaxation_time + a) + relaxation_time);
}

}  // namespace

double expected_coordination(double volume_fraction) noexcept { return volume_fraction >= 0.5 ? 12.0 : 6.0; }

double fabric_eigenvalue(double coordination) noexcept {
  return coordination <= 2.0 ? coordination : std::max(2.0, coordination / 3.0);
}

StabilityLimit stability_limit(ContactModel model, const ContactLaw& law, double mass, double coordination,
                               ForceUpdate update) {
  require_positive("mass m", mass);
  require_positive("stiffness K", law.stiffness);
  require_positive("coordination z", coordination);
  StabilityLimit limit;
  limit.coordination = coordination;
  limit.fabric = fabric_eigenvalue(coordination);
  const double reduced_mass = 0.5 * mass;
  limit.omega_max = std::sqrt(limit.fabric * law.stiffness / reduced_mass);
  const double relaxation_time = law.relaxation_time();
  if (model == ContactModel::parallel) {
    limit.dt_max = parallel_dt_max(limit.omega_max, relaxation_time);
  } else {
    limit.dt_max = update == ForceUpdate::euler ? euler_dt_max(limit.omega_max, relaxation_time)
                                                : series_dt_max(limit.omega_max, relaxation_time);
  }
  return limit;
}

StabilityLimit stability_limit(const ShearScene& scene) {
  return stability_limit(scene.model, scene.law, scene.mass, expected_coordination(scene.volume_fraction),
                         scene.scheme.update);
}

void require_stable_time_step(const ShearScene& scene) {
  const StabilityLimit limit = stability_limit(scene);
  if (scene.dt < limit.dt_max) return;
  const double spring_time = scene.spring_time();
  throw std::invalid_argument(fmt::format(
      "time step dt = {} T_n is out of range: it must be below the stability limit {:.6g} T_n of leapfrog with the "
      "{} contact law ({} update) and {} contacts per particle (expected at phi = {}; omega_max = {:.6g} / T_n); "
      "`shear --no-stability-check` runs it anyway",
      format_value(scene.dt / spring_time), limit.dt_max / spring_time, to_string(scene.model),
      scene.scheme.update == ForceUpdate::euler ? "explicit Euler" : "exponential", limit.coordination,
      scene.volume_fraction, limit.omega_max * spring_time));
}

}  // namespace shearbench
