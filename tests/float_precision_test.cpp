// The float kernel far from the origin: `simd-float` keeps positions, the
// Lees-Edwards minimum image and r^2 in double and hands float only the
// separation (|d| ~ r0) and quantities of its size, so its contact forces keep
// float's relative precision wherever the pair sits in the box, however large
// the box. Checked here for the side of a 10^6-particle box at phi = 0.6
// (L = 191.1 a) with a compressed cluster straddling the far corner (x, y, z
// near L and near 0, every pair through the periodic and sheared images),
// against the oracle (double), to a few times the measured 1e-7 of the
// largest force; and the same cluster in a small box for comparison. Units:
// a = m = K = 1, times in T_n.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/physics/lees_edwards.hpp>
#include <shearbench/kernels/registry.hpp>

namespace shearbench {
namespace {

// Side of N = 10^6 spheres of radius 1 at phi = 0.6.
const double kMillionSide = std::cbrt(1e6 * 4.0 / 3.0 * std::numbers::pi / 0.6);

KernelSetup setup_for(double side) {
  KernelSetup setup;
  setup.model = ContactModel::series;
  setup.law = {1.0, 1.0 / 0.3, 2.0};
  setup.dt = 0.02;
  setup.box = {side, 0.1};  // image velocity gamma L = 19 a/T_n in the large box
  setup.skin = 0.3;
  setup.threads = 1;
  return setup;
}

// A 4x4x4-cell fcc cluster, neighbours 1.98 a apart (overlaps 0.02 a) with
// +-0.01 a of jitter, centred on `centre` and wrapped into the box; affine
// velocities plus +-0.05 a/T_n. No contacts yet: the first step creates them.
SystemState cluster(double side, const Vec3& centre) {
  const double spacing = 1.98 * std::numbers::sqrt2;
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::mt19937_64 rng(5);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  const LeesEdwardsBox box{side, 0.1};
  SystemState state;
  for (int iz = 0; iz < 4; ++iz)
    for (int iy = 0; iy < 4; ++iy)
      for (int ix = 0; ix < 4; ++ix)
        for (const auto& b : basis) {
          const double jx = uniform(), jy = uniform(), jz = uniform();
          Vec3 x = centre + Vec3((ix + b[0] - 2.0) * spacing + 0.01 * jx, (iy + b[1] - 2.0) * spacing + 0.01 * jy,
                                 (iz + b[2] - 2.0) * spacing + 0.01 * jz);
          const double vx = uniform(), vy = uniform(), vz = uniform();
          Vec3 v = Vec3(0.1 * x.z() + 0.05 * vx, 0.05 * vy, 0.05 * vz);
          wrap_into_box(box, 0.0, x, v);  // the velocity follows the affine flow of its image
          state.position.push_back(x);
          state.velocity.push_back(v);
        }
  return state;
}

struct Difference {
  double force = 0.0;     // max |f - f_ref| / max |f_ref| over the contacts
  double position = 0.0;  // max |x - x_ref| (minimum image) / L
  std::size_t contacts = 0;
  double overlap_low = 0.0, overlap_high = 0.0;  // range of the contacts' overlap r0 - r [a]
};

Difference compare(double side, const Vec3& centre, const std::string& kernel, int steps) {
  const KernelSetup setup = setup_for(side);
  auto reference = make_kernel("oracle", setup);
  auto tested = make_kernel(kernel, setup);
  const SystemState initial = cluster(side, centre);
  reference->load(initial);
  tested->load(initial);
  for (int s = 0; s < steps; ++s) {
    reference->step(false);
    tested->step(false);
  }
  SystemState a, b;
  reference->save(a);
  tested->save(b);
  Difference d;
  EXPECT_EQ(a.contacts.size(), b.contacts.size());
  if (a.contacts.size() != b.contacts.size()) return d;
  double largest = 0.0;
  for (const ContactRecord& c : a.contacts) largest = std::max(largest, std::fabs(c.force));
  const double offset = setup.box.offset(a.step, setup.dt);
  d.overlap_low = setup.law.contact_distance;
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    EXPECT_EQ(a.contacts[k].i, b.contacts[k].i);
    EXPECT_EQ(a.contacts[k].j, b.contacts[k].j);
    d.force = std::max(d.force, std::fabs(a.contacts[k].force - b.contacts[k].force) / largest);
    const double r =
        minimum_image(setup.box, offset, a.position[a.contacts[k].j] - a.position[a.contacts[k].i]).vector.norm();
    d.overlap_low = std::min(d.overlap_low, setup.law.contact_distance - r);
    d.overlap_high = std::max(d.overlap_high, setup.law.contact_distance - r);
  }
  for (std::size_t p = 0; p < a.size(); ++p) {
    d.position =
        std::max(d.position, minimum_image(setup.box, offset, b.position[p] - a.position[p]).vector.norm() / side);
  }
  d.contacts = a.contacts.size();
  return d;
}

TEST(FloatFarFromOrigin, ContactForcesKeepFloatPrecisionAtTheFarCornerOfAMillionParticleBox) {
  ASSERT_NEAR(kMillionSide, 191.1, 0.05);
  const Vec3 corner = Vec3::Constant(kMillionSide);  // == the origin through the periodic images
  const Vec3 middle = Vec3::Constant(kMillionSide / 2.0);
  const double small_side = 30.0;
  for (const int steps : {1, 200}) {
    const Difference far = compare(kMillionSide, corner, "simd-float", steps);
    const Difference centred = compare(kMillionSide, middle, "simd-float", steps);
    const Difference small = compare(small_side, Vec3::Constant(small_side), "simd-float", steps);
    const Difference doubled = compare(kMillionSide, corner, "simd", steps);
    // The free cluster loosens as it is sheared: 1170 contacts after one step, 446 after 200.
    EXPECT_GT(far.contacts, steps == 1 ? 1000u : 300u);
    // Measured: max |df|/max|f| = 9.2e-8 after 1 step and 6.5e-7 after 200 (the
    // trajectories part by float round-off), the same at the corner, the centre
    // and in the small box. Held to about three times that, so that a loss of a
    // few bits anywhere in the pair arithmetic fails.
    const double bound = steps == 1 ? 3e-7 : 2e-6;
    EXPECT_LT(far.force, bound);
    EXPECT_LT(centred.force, bound);
    EXPECT_LT(small.force, bound);
    EXPECT_LT(doubled.force, 1e-12);  // the same arithmetic in double: round-off only
    // Where the pair sits does not matter (within float's scatter).
    EXPECT_LT(far.force, 10.0 * std::max(small.force, 1e-7));
    std::printf(
        "[ measured ] after %d step(s), %zu contacts, overlaps %.3g to %.3g a: simd-float vs oracle max "
        "|df|/max|f| = %.3g at the far corner of L = %.4g, %.3g at its centre, %.3g in L = %.3g; simd %.3g; "
        "positions %.3g L\n",
        steps, far.contacts, far.overlap_low, far.overlap_high, far.force, kMillionSide, centred.force, small.force,
        small_side, doubled.force, far.position);
  }
}

// Why positions stay double: float positions near L = 191 a carry an absolute
// rounding of ulp(191)/2 = 7.6e-6 a, which is 4e-4 of a 0.02 a overlap (and the
// approach over a step, v dt ~ 1e-3 a, is resolved only to 1e-2). Computed here
// directly, not through a kernel.
TEST(FloatFarFromOrigin, FloatPositionsWouldLoseTheOverlapFarFromTheOrigin) {
  const LeesEdwardsBox box{kMillionSide, 0.0};
  const SystemState state = cluster(kMillionSide, Vec3::Constant(kMillionSide));
  double worst = 0.0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    for (std::size_t j = i + 1; j < state.size(); ++j) {
      const Vec3 d = minimum_image(box, 0.0, state.position[j] - state.position[i]).vector;
      const double overlap = 2.0 - d.norm();
      if (overlap <= 0.0) continue;
      // The same separation from positions rounded to float.
      Vec3 rounded;
      for (int k = 0; k < 3; ++k) {
        const float xi = static_cast<float>(state.position[i][k]), xj = static_cast<float>(state.position[j][k]);
        float dk = xj - xi;
        dk -= std::nearbyint(dk / static_cast<float>(kMillionSide)) * static_cast<float>(kMillionSide);
        rounded[k] = dk;
      }
      worst = std::max(worst, std::fabs((2.0 - rounded.norm()) - overlap) / overlap);
    }
  }
  std::printf("[ measured ] float positions at L = %.4g: overlap relative error up to %.3g\n", kMillionSide, worst);
  EXPECT_GT(worst, 1e-4);  // 10x the kernel's tolerance: float positions would fail it
}

}  // namespace
}  // namespace shearbench
