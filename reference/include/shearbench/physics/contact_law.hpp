#pragma once
// Normal contact laws of reference/PHYSICS.md section 2, and their update over one step.
//
// Sign convention: the scalar contact force f > 0 is repulsive; the force on
// particle j from i is +f n with n = (x_j - x_i)/r. f may become negative
// (tension) while the pair is within the contact distance r0.
//
// Both updates are written in terms of the approach increment s over the step,
// s = r(t) - r(t + dt) (the distance by which the pair closed). Measuring the
// approach geometrically rather than as v_n dt makes the elastic limit exact:
// with T_r -> infinity the series force is exactly K (r0 - r), so a pure spring
// conserves the leapfrog shadow energy.

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

#include <shearbench/physics/contact_model.hpp>
#include <shearbench/physics/contact_scheme.hpp>
#include <shearbench/physics/pair_update.hpp>

namespace shearbench {

struct ContactLaw {
  double stiffness = 1.0;         // K, spring constant [m / T_n^2]
  double dashpot = 1.0;           // R, dashpot resistance [m / T_n]; +inf allowed for series
  double contact_distance = 2.0;  // r0: centre distance at which contact starts [a]

  // T_r = R / K [T_n]; infinite for an infinitely stiff series dashpot.
  [[nodiscard]] double relaxation_time() const noexcept { return dashpot / stiffness; }

  // The one conversion between the dashpot R and the contact's dimensionless
  // group T_n/T_r = sqrt(m/K) / (R/K) = sqrt(m K) / R (reference/PHYSICS.md
  // section 2), for particles of mass m. ratio 0 is the elastic limit of the
  // series model, an infinite dashpot; a negative ratio gives a negative R,
  // which the scene validator refuses. The command line's a = m = K = 1 makes
  // R = 1/ratio.
  [[nodiscard]] static ContactLaw from_ratio(double stiffness, double ratio, double mass,
                                             double contact_distance) noexcept {
    return {stiffness, ratio == 0.0 ? INFINITY : std::sqrt(mass * stiffness) / ratio, contact_distance};
  }
  // T_n/T_r = sqrt(m K) / R for particles of mass m; 0 for an infinite dashpot.
  [[nodiscard]] double ratio(double mass) const noexcept { return std::sqrt(mass * stiffness) / dashpot; }
};

// Coefficients of one step of the contact law for a fixed dt, computed once per
// run so that the inner loop does one multiply-add per contact.
template <ContactModel Model>
struct ContactUpdate;

// Series model, by default the exact solution of df/dt = K s/dt - f/T_r over
// the step with the approach rate s/dt held constant:
//   f(t+dt) = f(t) e^{-h} + K s (1 - e^{-h}) / h,   h = dt / T_r,
// second order in dt and stable for any dt / T_r; or explicit Euler,
//   f(t+dt) = f(t) (1 - h) + K s,
// first order and unstable for h > 2 (contact_scheme.hpp). Both are one
// multiply-add per contact with coefficients fixed for the run.
template <>
struct ContactUpdate<ContactModel::series> {
  double decay;      // e^{-h}, or 1 - h for Euler
  double gain;       // K (1 - e^{-h}) / h -> K as h -> 0, or K for Euler
  double stiffness;  // K, the initial slope K v_n of f at first touch

  ContactUpdate(const ContactLaw& law, double dt, ForceUpdate update = ForceUpdate::exponential)
      : stiffness(law.stiffness) {
    const double h = dt / law.relaxation_time();  // 0 when T_r is infinite
    if (update == ForceUpdate::euler) {
      decay = 1.0 - h;
      gain = law.stiffness;
    } else {
      decay = std::exp(-h);
      gain = h > 0.0 ? -law.stiffness * std::expm1(-h) / h : law.stiffness;
    }
  }

  // force: history at the start of the step (0 for a new contact); approach:
  // closing distance during the step; overlap: r0 - r at the end. Unless the
  // events are `step`, a new contact only counts the approach made after first
  // touch (at most the overlap): the spring part of its force is then exact,
  // and the dashpot's relaxation during the part of the step spent in contact
  // is approximated by a whole step's (an O(dt^2) error of f).
  template <ContactEvents Events = ContactEvents::touch>
  [[nodiscard]] double advance(double force, double approach, double overlap, bool new_contact) const noexcept {
    return pair::series_force<Events>(force, approach, overlap, new_contact, decay, gain);
  }

  [[nodiscard]] double operator()(double force, double approach, double overlap, bool new_contact) const noexcept {
    return advance<ContactEvents::touch>(force, approach, overlap, new_contact);
  }
};

// Parallel model: f = K delta + R v_n with v_n the mean approach rate over the
// step (the half-step velocity of the leapfrog scheme, as in velocity-Verlet DEM
// codes); no history is needed.
template <>
struct ContactUpdate<ContactModel::parallel> {
  double stiffness;
  double damping_per_step;  // R / dt

  ContactUpdate(const ContactLaw& law, double dt) : stiffness(law.stiffness), damping_per_step(law.dashpot / dt) {}

  [[nodiscard]] double operator()(double /*force*/, double approach, double overlap,
                                  bool /*new_contact*/) const noexcept {
    return pair::parallel_force(approach, overlap, stiffness, damping_per_step);
  }
};

// The coefficients of pair::contact_step for a run of step dt, both laws'.
[[nodiscard]] inline pair::StepLaw<double> step_law(const ContactLaw& law, double dt, ForceUpdate update) noexcept {
  const ContactUpdate<ContactModel::series> series(law, dt, update);
  const ContactUpdate<ContactModel::parallel> parallel(law, dt);
  return {law.contact_distance, series.decay, series.gain, law.stiffness, parallel.damping_per_step};
}

// Refuses a scheme the model or the step cannot use: the event and update
// choices apply to the series law only (the parallel law has no force history
// to integrate), and explicit Euler's decay factor 1 - dt/T_r has modulus above
// 1 when dt > 2 T_r, so the force would grow without bound. Pass
// allow_unstable to run it anyway (the stability tests do, on purpose).
inline void check_contact_scheme(ContactModel model, const ContactLaw& law, double dt, const ContactScheme& scheme,
                                 bool allow_unstable = false) {
  if (model == ContactModel::parallel && !(scheme == kPlainScheme)) {
    throw std::invalid_argument("scheme = '" + std::string(to_string(scheme)) +
                                "' applies to the series model only: the parallel model takes '" +
                                std::string(to_string(kPlainScheme)) + "'");
  }
  const double relaxation_time = law.relaxation_time();
  if (scheme.update == ForceUpdate::euler && dt > 2.0 * relaxation_time && !allow_unstable) {
    char message[320];
    std::snprintf(message, sizeof message,
                  "scheme = '%s' is unstable at dt = %.6g T_n with T_r = %.6g T_n (dt/T_r = %.6g): explicit Euler "
                  "on df/dt needs dt <= 2 T_r = %.6g T_n; use an exp-* scheme, which is stable for any dt/T_r",
                  std::string(to_string(scheme)).c_str(), dt, relaxation_time, dt / relaxation_time,
                  2.0 * relaxation_time);
    throw std::invalid_argument(message);
  }
}

}  // namespace shearbench
