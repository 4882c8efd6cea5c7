#pragma once
// Cubic periodic cell with Lees-Edwards boundaries (reference/PHYSICS.md section 6.1).
//
// Mean flow w = shear_rate * z e_x. The image of the cell at z + L is displaced
// along x by +offset(t) = shear_rate L t (mod L) and moves with +shear_rate L e_x.
// Velocities are lab-frame, so every velocity that crosses the z boundary jumps
// by the image velocity: forgetting that kinks the mean profile.

#include <cmath>
#include <cstdint>

#include <shearbench/physics/pair_update.hpp>
#include <shearbench/physics/units.hpp>

namespace shearbench {

struct LeesEdwardsBox {
  double side = 1.0;        // L [a]
  double shear_rate = 0.0;  // gamma [1/T_n]

  // x-displacement of the image cell above, in [0, L), at time step * dt. Computed
  // from the step count rather than accumulated so that every kernel (and a
  // resumed run) sees bitwise the same offset.
  [[nodiscard]] double offset(std::uint64_t step, double dt) const noexcept {
    const double shift = shear_rate * side * (static_cast<double>(step) * dt);
    const double wrapped = std::fmod(shift, side);
    return wrapped < 0.0 ? wrapped + side : wrapped;
  }

  [[nodiscard]] double image_velocity() const noexcept { return shear_rate * side; }
  [[nodiscard]] double volume() const noexcept { return side * side * side; }
};

// Minimum-image separation of j from i. image_z is the number of cells by which
// j's nearest image lies above i's cell minus the raw index difference, so that the
// image's velocity is v_j - image_z * shear_rate * L e_x.
struct Separation {
  Vec3 vector;      // x_j(image) - x_i
  int image_z = 0;  // z image index subtracted from j
};

[[nodiscard]] inline Separation minimum_image(const LeesEdwardsBox& box, double offset, Vec3 d) noexcept {
  const double kz = pair::minimum_image<true>(d.x(), d.y(), d.z(), box.side, 1.0 / box.side, offset);
  return {d, static_cast<int>(kz)};
}

// Relative velocity of j's image (from minimum_image) with respect to i.
[[nodiscard]] inline Vec3 image_relative_velocity(const LeesEdwardsBox& box, const Vec3& vi, const Vec3& vj,
                                                  int image_z) noexcept {
  Vec3 dv = vj - vi;
  dv.x() -= image_z * box.image_velocity();
  return dv;
}

// Brings a particle back into [0, L)^3. A crossing in z shifts x by the offset
// and the velocity by the image velocity; returns the number of upward crossings
// (negative for downward) so that callers can keep affine reference data in step.
inline int wrap_into_box(const LeesEdwardsBox& box, double offset, Vec3& x, Vec3& v) noexcept {
  // Nearly every particle is inside after a step: skip the divisions.
  if (x.x() >= 0.0 && x.x() < box.side && x.y() >= 0.0 && x.y() < box.side && x.z() >= 0.0 && x.z() < box.side) {
    return 0;
  }
  const double kz = std::floor(x.z() / box.side);
  if (kz != 0.0) {
    x.z() -= kz * box.side;
    x.x() -= kz * offset;
    v.x() -= kz * box.image_velocity();
  }
  x.x() -= std::floor(x.x() / box.side) * box.side;
  x.y() -= std::floor(x.y() / box.side) * box.side;
  // floor can leave x == L after rounding of a tiny negative value; keep [0, L).
  for (int d = 0; d < 3; ++d) {
    if (x[d] >= box.side) x[d] -= box.side;
  }
  return static_cast<int>(kz);
}

}  // namespace shearbench
