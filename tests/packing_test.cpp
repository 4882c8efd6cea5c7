// Initial packings: no overlaps, deterministic, and refused with a reason when
// the volume fraction cannot be packed.

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include <shearbench/suite/packing.hpp>
#include <shearbench/suite/shear_run.hpp>

namespace shearbench {
namespace {

double side_for(std::size_t n, double phi) {
  return std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * std::numbers::pi / phi);
}

class PackingAtFraction : public ::testing::TestWithParam<double> {};

TEST_P(PackingAtFraction, HasNoOverlapsAndStaysInTheBox) {
  const double phi = GetParam();
  for (const std::size_t n : {std::size_t{108}, std::size_t{500}}) {
    const double side = side_for(n, phi);
    const Packing packing = random_packing({n, side, 2.0, 7, 200});
    ASSERT_EQ(packing.position.size(), n);
    EXPECT_GE(smallest_pair_distance(packing.position, side), 2.0) << "N = " << n;
    for (const Vec3& x : packing.position) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(x[k], 0.0);
        EXPECT_LT(x[k], side);
      }
    }
    // The moves really happened: some were accepted.
    EXPECT_GT(packing.acceptance, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(VolumeFractions, PackingAtFraction, ::testing::Values(0.232, 0.3, 0.5, 0.64, 0.695));

TEST(Packing, RandomMovesLeaveTheLattice) {
  const double side = side_for(108, 0.3);
  const Packing lattice = random_packing({108, side, 2.0, 3, 0});
  const Packing moved = random_packing({108, side, 2.0, 3, 100});
  double largest = 0.0;
  for (std::size_t i = 0; i < 108; ++i) largest = std::max(largest, (moved.position[i] - lattice.position[i]).norm());
  EXPECT_GT(largest, 0.5);
}

TEST(Packing, IsDeterministicForASeedAndDiffersBetweenSeeds) {
  const double side = side_for(256, 0.5);
  const Packing a = random_packing({256, side, 2.0, 11, 50});
  const Packing b = random_packing({256, side, 2.0, 11, 50});
  const Packing c = random_packing({256, side, 2.0, 12, 50});
  EXPECT_EQ(a.position, b.position);
  EXPECT_NE(a.position, c.position);
}

TEST(Packing, CoatedSpheresAreKeptAtTheContactDistance) {
  const double side = side_for(108, 0.4);
  const Packing packing = random_packing({108, side, 2.2, 5, 100});
  EXPECT_GE(smallest_pair_distance(packing.position, side), 2.2);
}

TEST(Packing, RefusesAboveClosePackingWithTheReason) {
  const double side = side_for(108, 0.75);
  try {
    (void)random_packing({108, side, 2.0, 1, 10});
    FAIL() << "phi = 0.75 was packed";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("cannot be packed"), std::string::npos) << message;
    EXPECT_NE(message.find("0.740"), std::string::npos) << message;
  }
}

TEST(Packing, RefusesAFractionTheVacantLatticeCannotHoldAndNamesTheLargest) {
  // N = 10000 needs 14^3 cells (10976 sites): at most 0.7405 * 10000/10976.
  const double side = side_for(10000, 0.70);
  try {
    (void)random_packing({10000, side, 2.0, 1, 0});
    FAIL() << "phi = 0.70 with N = 10000 was packed";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("0.6746"), std::string::npos) << message;
    EXPECT_NE(message.find("10976"), std::string::npos) << message;
  }
}

TEST(Packing, InitialShearStateHasAffineVelocitiesAndNoContacts) {
  ShearScene scene;
  scene.particles = 108;
  scene.volume_fraction = 0.5;
  scene.shear_rate = 0.05;
  scene.packing_sweeps = 50;
  const SystemState state = initial_shear_state(validate(scene));
  EXPECT_TRUE(state.contacts.empty());
  EXPECT_EQ(state.step, 0u);
  for (std::size_t i = 0; i < state.size(); ++i) {
    EXPECT_DOUBLE_EQ(state.velocity[i].x(), 0.05 * state.position[i].z());
    EXPECT_EQ(state.velocity[i].y(), 0.0);
    EXPECT_EQ(state.velocity[i].z(), 0.0);
  }
}

}  // namespace
}  // namespace shearbench
