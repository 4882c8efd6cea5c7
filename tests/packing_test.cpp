// Initial packings: no overlaps, deterministic, and refused with a reason when
// the volume fraction cannot be packed.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include <shearbench/harness/packing.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/analysis/order_parameter.hpp>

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

PackingRequest random_request(std::size_t n, double phi, std::uint64_t seed) {
  PackingRequest request{n, side_for(n, phi), 2.0, seed, 0};
  request.initial = InitialState::random;
  return request;
}

// The random start at the dense points of the paper's grid: one below the
// jamming fraction of the quench (about 0.64), one above it.
class RandomPackingAtFraction : public ::testing::TestWithParam<double> {};

TEST_P(RandomPackingAtFraction, IsDisorderedWhereTheFccStartIsTheCrystal) {
  const double phi = GetParam();
  const std::size_t n = 108;
  const double side = side_for(n, phi);
  const Packing random = initial_packing(random_request(n, phi, 1));
  const Packing fcc = random_packing({n, side, 2.0, 1, 1000});
  const int cells = fcc_cells_for(n);
  const double disordered = fcc_translational_order(random.position, side, cells);
  const double crystal = fcc_translational_order(fcc.position, side, cells);
  // |(1/N) sum exp(i k.x)|^2 of a disordered box averages S(k)/N, S(k) about 3
  // at the first peak of a dense fluid's structure factor, where the fcc (111)
  // vector falls: about 0.17 for N = 108; 4 N^(-1/2) = 0.38 is 5 times that mean
  // in |.|^2. The fcc start keeps the crystal's 0.9.
  EXPECT_LT(disordered, 4.0 / std::sqrt(static_cast<double>(n))) << "phi = " << phi;
  EXPECT_GT(crystal, 0.85) << "phi = " << phi;
  RecordProperty("translational_order_random", std::to_string(disordered));
  RecordProperty("translational_order_fcc", std::to_string(crystal));
}

TEST_P(RandomPackingAtFraction, KeepsOverlapsWithinTheToleranceAndTheBox) {
  const double phi = GetParam();
  for (const std::size_t n : {std::size_t{108}, std::size_t{1000}}) {
    const double side = side_for(n, phi);
    const Packing packing = initial_packing(random_request(n, phi, 3));
    ASSERT_EQ(packing.position.size(), n);
    const double smallest = smallest_pair_distance(packing.position, side);
    EXPECT_NEAR(packing.largest_overlap, std::max(0.0, 2.0 - smallest), 1e-12) << "N = " << n;
    EXPECT_LE(packing.largest_overlap, kRandomPackingOverlapTolerance * 2.0) << "N = " << n;
    if (phi < 0.6) {
      // Below jamming: the fcc packing's guarantee, every pair at least r0 apart.
      EXPECT_GE(smallest, 2.0) << "N = " << n;
    } else {
      // Above jamming no disordered packing is free of contacts: the overlaps
      // are there, and small.
      EXPECT_GT(packing.largest_overlap, 0.0) << "N = " << n;
    }
    for (const Vec3& x : packing.position) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(x[k], 0.0);
        EXPECT_LT(x[k], side);
      }
    }
    std::printf("random packing N = %zu phi = %g: largest overlap %.4g r0, %llu relaxation steps\n", n, phi,
                packing.largest_overlap / 2.0, static_cast<unsigned long long>(packing.relaxation_steps));
  }
}

INSTANTIATE_TEST_SUITE_P(DensePaperPoints, RandomPackingAtFraction, ::testing::Values(0.58, 0.695));

TEST(RandomPacking, IsDeterministicForASeedAndDiffersBetweenSeeds) {
  const Packing a = initial_packing(random_request(256, 0.695, 11));
  const Packing b = initial_packing(random_request(256, 0.695, 11));
  const Packing c = initial_packing(random_request(256, 0.695, 12));
  EXPECT_EQ(a.position, b.position);
  EXPECT_NE(a.position, c.position);
}

TEST(RandomPacking, InitialShearStateHasTheExactVolumeFraction) {
  ShearScene scene;
  scene.particles = 108;
  scene.volume_fraction = 0.695;
  scene.initial = InitialState::random;
  double overlap = -1.0;
  const SystemState state = initial_shear_state(validate(scene), nullptr, false, &overlap);
  const double side = scene.box_side();
  const double phi = static_cast<double>(state.size()) * 4.0 / 3.0 * std::numbers::pi / (side * side * side);
  EXPECT_NEAR(phi, 0.695, 1e-12);
  EXPECT_EQ(state.size(), 108u);
  EXPECT_TRUE(state.contacts.empty());
  EXPECT_NEAR(overlap, std::max(0.0, 2.0 - smallest_pair_distance(state.position, side)), 1e-12);
  EXPECT_GT(overlap, 0.0);
  // Not the fcc start with its seed.
  scene.initial = InitialState::fcc;
  EXPECT_NE(initial_shear_state(validate(scene)).position, state.position);
}

TEST(RandomPacking, RefusesAboveClosePacking) {
  try {
    (void)initial_packing(random_request(108, 0.75, 1));
    FAIL() << "phi = 0.75 was packed";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("cannot be packed"), std::string::npos) << error.what();
  }
}

TEST(RandomPacking, NamesAreReadBack) {
  EXPECT_EQ(initial_state_from_name("fcc"), InitialState::fcc);
  EXPECT_EQ(initial_state_from_name("random"), InitialState::random);
  EXPECT_FALSE(initial_state_from_name("Random").has_value());
  EXPECT_EQ(to_string(InitialState::random), "random");
  EXPECT_EQ(to_string(InitialState::fcc), "fcc");
}

}  // namespace
}  // namespace shearbench
