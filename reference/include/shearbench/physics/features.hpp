#pragma once
// The pair geometry with and without shear, so that a kernel compiled for an
// unsheared box (StepFeatures::sheared, shearbench/kernels/step_features.hpp)
// does no Lees-Edwards image work in its pair loop. Lengths in units of a,
// velocities in a / T_n (physics/units.hpp).

#include <shearbench/physics/lees_edwards.hpp>

namespace shearbench {

// Minimum image without the Lees-Edwards shift when the box is not sheared.
template <bool Sheared>
[[nodiscard]] inline Separation nearest_image(const LeesEdwardsBox& box, double offset, const Vec3& d) noexcept {
  if constexpr (Sheared) {
    return minimum_image(box, offset, d);
  } else {
    Vec3 e = d;
    (void)pair::minimum_image<false>(e.x(), e.y(), e.z(), box.side, 1.0 / box.side, 0.0);
    return {e, 0};
  }
}

template <bool Sheared>
[[nodiscard]] inline Vec3 relative_velocity(const LeesEdwardsBox& box, const Vec3& vi, const Vec3& vj,
                                            int image_z) noexcept {
  if constexpr (Sheared) {
    return image_relative_velocity(box, vi, vj, image_z);
  } else {
    return vj - vi;
  }
}

}  // namespace shearbench
