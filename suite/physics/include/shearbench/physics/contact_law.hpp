#pragma once
// Normal contact laws of PHYSICS.md section 1, and their update over one step.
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
#include <string_view>

namespace shearbench {

enum class ContactModel {
  series,    // spring and dashpot in series (Maxwell): df/dt = K v_n - f/T_r
  parallel,  // spring and dashpot in parallel (Kelvin-Voigt): f = K delta + R v_n
};

[[nodiscard]] constexpr std::string_view to_string(ContactModel model) noexcept {
  return model == ContactModel::series ? "series" : "parallel";
}

struct ContactLaw {
  double stiffness = 1.0;         // K, spring constant [m / T_n^2]
  double dashpot = 1.0;           // R, dashpot resistance [m / T_n]; +inf allowed for series
  double contact_distance = 2.0;  // r0: centre distance at which contact starts [a]

  // T_r = R / K [T_n]; infinite for an infinitely stiff series dashpot.
  [[nodiscard]] double relaxation_time() const noexcept { return dashpot / stiffness; }
};

// Coefficients of one step of the contact law for a fixed dt, computed once per
// run so that the inner loop does one multiply-add per contact.
template <ContactModel Model>
struct ContactUpdate;

// Series model: exact solution of df/dt = K s/dt - f/T_r over the step with the
// approach rate s/dt held constant:
//   f(t+dt) = f(t) e^{-h} + K s (1 - e^{-h}) / h,   h = dt / T_r.
// Second order in dt, stable for any dt / T_r.
template <>
struct ContactUpdate<ContactModel::series> {
  double decay;  // e^{-h}
  double gain;   // K (1 - e^{-h}) / h, -> K as h -> 0

  ContactUpdate(const ContactLaw& law, double dt) {
    const double h = dt / law.relaxation_time();  // 0 when T_r is infinite
    decay = std::exp(-h);
    gain = h > 0.0 ? -law.stiffness * std::expm1(-h) / h : law.stiffness;
  }

  // force: history at the start of the step (0 for a new contact); approach:
  // closing distance during the step; overlap: r0 - r at the end. A new contact
  // only counts the approach made after first touch (at most the overlap): the
  // spring part of its force is then exact, and the dashpot's relaxation during
  // the part of the step spent in contact is approximated by a whole step's.
  [[nodiscard]] double operator()(double force, double approach, double overlap,
                                  bool new_contact) const noexcept {
    // A plain comparison, not std::fmin: that is a library call without
    // -ffinite-math-only and would keep the contact law from vectorising.
    if (new_contact && overlap < approach) approach = overlap;
    return force * decay + gain * approach;
  }
};

// Parallel model: f = K delta + R v_n with v_n the mean approach rate over the
// step (the half-step velocity of the leapfrog scheme, as in velocity-Verlet DEM
// codes); no history is needed.
template <>
struct ContactUpdate<ContactModel::parallel> {
  double stiffness;
  double damping_per_step;  // R / dt

  ContactUpdate(const ContactLaw& law, double dt)
      : stiffness(law.stiffness), damping_per_step(law.dashpot / dt) {}

  [[nodiscard]] double operator()(double /*force*/, double approach, double overlap,
                                  bool /*new_contact*/) const noexcept {
    return stiffness * overlap + damping_per_step * approach;
  }
};

}  // namespace shearbench
