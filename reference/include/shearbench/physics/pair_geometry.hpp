#pragma once
// Geometry of one pair over one leapfrog step, for the loops that hold a pair's
// separation and relative velocity as vectors. Lengths in a, velocities in
// a / T_n (units.hpp).

#include <shearbench/physics/pair_update.hpp>
#include <shearbench/physics/units.hpp>

namespace shearbench {

// Closing distance r(t) - r(t + dt) of a pair whose separation is now d_new
// (length r_new) after both particles drifted with constant velocities, relative
// velocity dv, for dt: pair::approach_increment, component by component.
[[nodiscard]] inline double approach_increment(const Vec3& d_new, double r_new, const Vec3& dv, double dt) noexcept {
  return pair::approach_increment(d_new.x(), d_new.y(), d_new.z(), dv.x(), dv.y(), dv.z(), dt, r_new);
}

}  // namespace shearbench
