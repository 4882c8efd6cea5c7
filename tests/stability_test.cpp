// Stability at the extremes (harness side): the largest stable time
// step (shearbench/harness/stability.hpp) is where a dense box really blows up; the harness
// refuses a step above it unless told not to; a blow-up stops the run with a
// message naming the particle and leaves the last good checkpoint alone; and
// the highest shear rates and volume fractions the suite accepts stay finite,
// complete and inside the box. Units: a = m = K = 1, so times are in T_n.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <shearbench/harness/packing.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/harness/stability.hpp>

namespace shearbench {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------
// The bound itself.

TEST(StabilityLimit, ClosedFormsOfTheElasticNetworkAndTheDampedLaws) {
  const ContactLaw elastic{1.0, kInf, 2.0};
  // A lone pair: omega^2 = K/mu = 2K/m, dt < sqrt(2) T_n.
  EXPECT_DOUBLE_EQ(stability_limit(ContactModel::series, elastic, 1.0, 1.0).dt_max, std::numbers::sqrt2);
  // Simple cubic (6 contacts): two opposite springs per axis, omega^2 = 4K/m, dt < T_n.
  EXPECT_DOUBLE_EQ(stability_limit(ContactModel::series, elastic, 1.0, 6.0).dt_max, 1.0);
  // fcc (12 contacts): omega_max^2 = 8K/m at the X point, dt < T_n/sqrt(2).
  const StabilityLimit fcc = stability_limit(ContactModel::series, elastic, 1.0, 12.0);
  EXPECT_DOUBLE_EQ(fcc.omega_max, 2.0 * std::numbers::sqrt2);
  EXPECT_DOUBLE_EQ(fcc.dt_max, 1.0 / std::numbers::sqrt2);
  // Units: m = 4, K = 9 gives T_n = 2/3; the bound scales with T_n.
  EXPECT_NEAR(stability_limit(ContactModel::series, {9.0, kInf, 2.0}, 4.0, 12.0).dt_max,
              (2.0 / 3.0) / std::numbers::sqrt2, 1e-15);

  // Series with T_r = 0.5 T_n: the root of omega^2 dt^2 = 2 h coth(h/2).
  const StabilityLimit series = stability_limit(ContactModel::series, {1.0, 0.5, 2.0}, 1.0, 12.0);
  const double h = series.dt_max / 0.5;
  EXPECT_NEAR(8.0 * series.dt_max * series.dt_max, 2.0 * h / std::tanh(h / 2.0), 1e-12);
  EXPECT_GT(series.dt_max, fcc.dt_max * 1.09);  // 0.7717: the dashpot is worth 9 %
  // Parallel with T_r = 0.1 T_n: sqrt(T_r^2 + 4/omega^2) - T_r.
  const StabilityLimit parallel = stability_limit(ContactModel::parallel, {1.0, 0.1, 2.0}, 1.0, 12.0);
  EXPECT_NEAR(parallel.dt_max, std::sqrt(0.01 + 0.5) - 0.1, 1e-15);
}

ShearScene dense_scene() {
  ShearScene scene;
  scene.volume_fraction = 0.6;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  return scene;
}

TEST(StabilityLimit, TheHarnessRefusesAStepAboveItNamingValueAndBoundUnlessTheCheckIsOff) {
  ShearScene scene = dense_scene();
  const double bound = stability_limit(scene).dt_max;  // 0.70844 at T_n/T_r = 0.3
  EXPECT_NEAR(bound, 0.708435, 1e-6);
  scene.dt = 0.99 * bound;
  EXPECT_NO_THROW(validate(scene));
  scene.dt = 0.75;
  try {
    validate(scene);
    ADD_FAILURE() << "dt = 0.75 T_n accepted";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("dt = 0.75 T_n"), std::string::npos) << message;
    EXPECT_NE(message.find("stability limit 0.708435 T_n"), std::string::npos) << message;
    EXPECT_NE(message.find("12 contacts per particle"), std::string::npos) << message;
    EXPECT_NE(message.find("--no-stability-check"), std::string::npos) << message;
  }
  EXPECT_THROW(ShearRun(validate(scene), initial_shear_state(validate(dense_scene()))), std::invalid_argument);
  scene.stability_check = false;
  EXPECT_NO_THROW(validate(scene));
}

// ---------------------------------------------------------------------------
// The bound is sharp: an fcc lattice compressed inside the contact distance
// (nearest neighbours at 2.1 a, r0 = 2.2 a: 12 contacts each, second neighbours
// at 2.97 a out of reach) with its contacts loaded at f = 0 is exactly the
// linear spring network of the derivation, its fastest mode (X point) sits at
// omega_max. Tiny random velocities excite every mode; the kinetic energy of the
// half-step velocities then stays within 1/(1 - (omega dt/2)^2) (10x at 0.95 of
// the bound) of its start while stable, and grows by the top mode's factor per
// step (1.88^2 in the elastic limit at 1.05) when not.

constexpr double kNeighbour = 2.1;
constexpr double kContact = 2.2;
constexpr int kCells = 3;  // 108 particles

ShearScene lattice_scene(double dashpot, double dt, const std::string& kernel) {
  ShearScene scene;
  scene.particles = 4 * kCells * kCells * kCells;
  const double spacing = kNeighbour * std::numbers::sqrt2;  // cubic cell
  const double side = kCells * spacing;
  scene.volume_fraction = static_cast<double>(scene.particles) * 4.0 / 3.0 * std::numbers::pi / (side * side * side);
  scene.law = {1.0, dashpot, kContact};
  scene.shear_rate = 0.0;
  scene.dt = dt;
  scene.steps = 100000;
  scene.sample_every = 0;
  scene.profile_bins = 0;
  scene.kernel = kernel;
  scene.stability_check = false;
  return scene;
}

SystemState perturbed_lattice(const ShearScene& scene) {
  const double side = scene.box_side();
  const double spacing = side / kCells;
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  SystemState state;
  for (int iz = 0; iz < kCells; ++iz)
    for (int iy = 0; iy < kCells; ++iy)
      for (int ix = 0; ix < kCells; ++ix)
        for (const auto& b : basis)
          state.position.emplace_back((ix + b[0] + 0.25) * spacing, (iy + b[1] + 0.25) * spacing,
                                      (iz + b[2] + 0.25) * spacing);
  std::mt19937_64 rng(11);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  for (std::size_t p = 0; p < state.position.size(); ++p) {
    const double vx = uniform(), vy = uniform(), vz = uniform();  // in this order on every compiler
    state.velocity.emplace_back(1e-6 * vx, 1e-6 * vy, 1e-6 * vz);
  }
  for (std::uint32_t i = 0; i < state.position.size(); ++i) {
    for (std::uint32_t j = i + 1; j < state.position.size(); ++j) {
      Vec3 d = state.position[j] - state.position[i];
      for (int k = 0; k < 3; ++k) d[k] -= std::nearbyint(d[k] / side) * side;
      if (d.norm() < kContact) state.contacts.push_back({i, j, 0.0});
    }
  }
  return state;
}

double kinetic_energy(const SystemState& state) {
  double sum = 0.0;
  for (const Vec3& v : state.velocity) sum += 0.5 * v.squaredNorm();
  return sum;
}

struct Growth {
  double largest = 0.0;   // max over the steps of KE / KE(0)
  int steps_to_1e6 = -1;  // first step with KE / KE(0) > 1e6, -1 if none
};

Growth kinetic_growth(const ShearScene& scene, int steps) {
  const SystemState initial = perturbed_lattice(scene);
  EXPECT_EQ(initial.contacts.size(), 6u * initial.size());  // 12 per particle
  ShearRun run(validate(scene), initial);
  const double start = kinetic_energy(initial);
  Growth growth;
  for (int step = 1; step <= steps; ++step) {
    run.advance(static_cast<std::uint64_t>(step));
    const double ratio = kinetic_energy(run.state()) / start;
    growth.largest = std::max(growth.largest, ratio);
    if (ratio > 1e6) {
      growth.steps_to_1e6 = step;
      break;  // blown up: stop before it overflows
    }
  }
  return growth;
}

class SharpBound : public ::testing::TestWithParam<std::string> {};

TEST_P(SharpBound, ElasticLatticeBlowsUpJustAboveAndStaysBoundedJustBelow) {
  const ShearScene reference = lattice_scene(kInf, 0.01, GetParam());
  EXPECT_EQ(expected_coordination(reference.volume_fraction), 12.0);  // phi = 0.6397
  const double bound = stability_limit(reference).dt_max;
  ASSERT_DOUBLE_EQ(bound, 1.0 / std::numbers::sqrt2);
  const Growth below = kinetic_growth(lattice_scene(kInf, 0.95 * bound, GetParam()), 1000);
  const Growth above = kinetic_growth(lattice_scene(kInf, 1.05 * bound, GetParam()), 200);
  EXPECT_LT(below.largest, 12.0) << "0.95 x bound: KE grew by " << below.largest;
  EXPECT_EQ(below.steps_to_1e6, -1);
  EXPECT_GT(above.steps_to_1e6, 0) << "1.05 x bound: KE grew only by " << above.largest << " in 200 steps";
  EXPECT_LT(above.steps_to_1e6, 60);
  std::printf(
      "[ measured ] %s elastic fcc: bound %.6g T_n; 0.95x: max KE/KE0 = %.3g over 1000 steps; 1.05x: "
      "KE/KE0 > 1e6 after %d steps\n",
      GetParam().c_str(), bound, below.largest, above.steps_to_1e6);
}

TEST_P(SharpBound, SeriesDashpotRaisesTheBoundAsDerived) {
  // T_r = 0.5 T_n: the bound is 0.7717 T_n, 9 % above the elastic 2/omega_max.
  const double dashpot = 0.5;
  const ShearScene reference = lattice_scene(dashpot, 0.01, GetParam());
  const double bound = stability_limit(reference).dt_max;
  const double elastic = 1.0 / std::numbers::sqrt2;
  ASSERT_GT(bound, 1.09 * elastic);
  const Growth below = kinetic_growth(lattice_scene(dashpot, 0.95 * bound, GetParam()), 1000);
  const Growth above = kinetic_growth(lattice_scene(dashpot, 1.05 * bound, GetParam()), 400);
  // Above the elastic bound, below the damped one: stable, so the correction is real.
  const Growth between = kinetic_growth(lattice_scene(dashpot, 1.03 * elastic, GetParam()), 1000);
  EXPECT_LT(below.largest, 12.0);
  EXPECT_LT(between.largest, 12.0);
  EXPECT_GT(above.steps_to_1e6, 0) << "1.05 x bound: KE grew only by " << above.largest;
  std::printf(
      "[ measured ] %s series T_r = 0.5: bound %.6g T_n; max KE/KE0 at 0.95x %.3g, at 1.03 x elastic %.3g; "
      "1.05x: KE/KE0 > 1e6 after %d steps\n",
      GetParam().c_str(), bound, below.largest, between.largest, above.steps_to_1e6);
}

INSTANTIATE_TEST_SUITE_P(Kernels, SharpBound, ::testing::Values("oracle", "simd"));

// ---------------------------------------------------------------------------
// The guard: a blow-up stops the run, names the particle, and the last good
// checkpoint stays.

TEST(StateFault, NamesTheParticleAndTheValue) {
  SystemState state;
  state.position = {{1.0, 1.0, 1.0}, {2.0, 2.0, 2.0}};
  state.velocity = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  state.contacts = {{0, 1, 0.5}};
  EXPECT_EQ(find_state_fault(state, 2, 10.0), "");
  EXPECT_NE(find_state_fault(state, 3, 10.0).find("particles lost"), std::string::npos);
  SystemState outside = state;
  outside.position[1].y() = 10.0 + 1e-6;
  EXPECT_NE(find_state_fault(outside, 2, 10.0).find("particle 1 is outside the box [0, L = 10)"), std::string::npos)
      << find_state_fault(outside, 2, 10.0);
  outside.position[1].y() = 10.0 * (1.0 + 0.5 * kWrapTolerance);  // rounding at the wrap: inside
  EXPECT_EQ(find_state_fault(outside, 2, 10.0), "");
  SystemState nan_velocity = state;
  nan_velocity.velocity[0].z() = std::nan("");
  EXPECT_EQ(find_state_fault(nan_velocity, 2, 10.0), "particle 0 has a non-finite velocity (0, 0, nan)");
  SystemState inf_position = state;
  inf_position.position[1].x() = kInf;
  EXPECT_EQ(find_state_fault(inf_position, 2, 10.0), "particle 1 has a non-finite position (inf, 2, 2)");
  SystemState bad_force = state;
  bad_force.contacts[0].force = std::nan("");
  EXPECT_EQ(find_state_fault(bad_force, 2, 10.0), "the contact of particles 0 and 1 has force nan");
}

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(file), {}};
}

TEST(Guard, SpeedBoundIsTheHeadOnClosingSpeedAndNamesTheParticle) {
  ShearScene scene;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.shear_rate = 0.1;
  // 2 r0/T_n + gamma r0 (series); the parallel dashpot adds 2 R r0/m.
  EXPECT_DOUBLE_EQ(fluctuation_speed_limit(scene), 2.0 * 2.0 + 0.1 * 2.0);
  scene.model = ContactModel::parallel;
  EXPECT_DOUBLE_EQ(fluctuation_speed_limit(scene), 2.0 * 2.0 + 0.1 * 2.0 + 2.0 * (1.0 / 0.3) * 2.0);
  SystemState state;
  state.position = {Vec3(1.0, 1.0, 1.0), Vec3(3.0, 3.0, 10.0)};
  // Particle 1 moves with the mean flow (gamma z = 1) plus 3.9 in y: below 4.2.
  state.velocity = {Vec3(0.1, 0.0, 0.0), Vec3(1.0, 3.9, 0.0)};
  EXPECT_EQ(find_runaway_particle(state, 0.1, 4.2), "");
  state.velocity[1].y() = 4.3;
  const std::string fault = find_runaway_particle(state, 0.1, 4.2);
  EXPECT_NE(fault.find("particle 1 moves at 4.3 relative to the mean flow"), std::string::npos) << fault;
  EXPECT_NE(fault.find("speed limit 4.2"), std::string::npos) << fault;
}

TEST(Guard, BlowUpStopsTheRunNamingStepAndParticleAndKeepsTheLastGoodCheckpoint) {
  // A random dense packing under shear at 4x the bound, checked every sample,
  // checkpointed every 2 steps (`shearbench shear --checkpoint-every 2`): the
  // speed bound (fluctuation_speed_limit) stops it within a few steps.
  ShearScene scene = dense_scene();
  scene.particles = 108;
  scene.shear_rate = 0.05;
  scene.packing_sweeps = 50;
  scene.stability_check = false;
  scene.dt = 4.0 * stability_limit(scene).dt_max;
  scene.steps = 20000;
  scene.sample_every = 1;
  const std::filesystem::path checkpoint =
      std::filesystem::temp_directory_path() / ("shearbench_guard_" + std::to_string(::getpid()) + ".ckpt");
  std::filesystem::remove(checkpoint);
  ShearRun run(validate(scene), initial_shear_state(validate(scene)));
  std::uint64_t last_good = 0;
  bool stopped = false;
  try {
    while (!run.finished()) {
      run.advance(run.step() + 2);
      run.write_checkpoint(checkpoint);
      last_good = run.step();
    }
  } catch (const UnstableRunError& error) {
    stopped = true;
    const std::string message = error.what();
    std::printf("[ measured ] %s (last checkpoint at step %llu)\n", message.c_str(),
                static_cast<unsigned long long>(last_good));
    EXPECT_NE(message.find(fmt::format("went unstable at step {} (t = ", error.step())), std::string::npos) << message;
    EXPECT_NE(message.find("T_n"), std::string::npos) << message;
    EXPECT_NE(message.find("particle"), std::string::npos) << message;
    // A particle above the speed bound, a non-finite value or a particle the
    // wrap could no longer bring back (|x| so large that floor(x/L) L loses
    // the fraction).
    EXPECT_TRUE(message.find("relative to the mean flow") != std::string::npos ||
                message.find("non-finite") != std::string::npos || message.find("outside the box") != std::string::npos)
        << message;
    EXPECT_GT(error.step(), last_good);
    EXPECT_LE(error.step(), last_good + 2);
  }
  ASSERT_TRUE(stopped) << "no blow-up detected in " << scene.steps << " steps at dt = " << scene.dt;
  ASSERT_GT(last_good, 0u) << "blew up before the first checkpoint: the test proves nothing about keeping it";
  // The bad state is never written, and the run cannot be continued.
  const std::string before = file_bytes(checkpoint);
  EXPECT_THROW(run.write_checkpoint(checkpoint), UnstableRunError);
  EXPECT_EQ(file_bytes(checkpoint), before);
  EXPECT_THROW(run.advance(scene.steps), std::logic_error);
  // The file is the last good checkpoint: it loads, at the step before the
  // failure, with a finite state inside the box.
  const ShearRun resumed = ShearRun::resume(validate(scene), checkpoint);
  EXPECT_EQ(resumed.step(), last_good);
  EXPECT_EQ(find_state_fault(resumed.state(), scene.particles, scene.box_side()), "");
  std::filesystem::remove(checkpoint);

  // Without checkpoints and with sampling off, the periodic full check alone
  // stops the same run, within its 100 steps of the failure above.
  scene.sample_every = 0;
  ShearRun unchecked(validate(scene), initial_shear_state(validate(scene)));
  try {
    unchecked.advance(scene.steps);
    ADD_FAILURE() << "the blow-up went undetected";
  } catch (const UnstableRunError& error) {
    std::printf("[ measured ] without checkpoints: %s\n", error.what());
    EXPECT_EQ(error.step() % 100, 0u);
    EXPECT_LE(error.step(), last_good + 100);
  }
}

// ---------------------------------------------------------------------------
// The extremes the suite accepts: gamma T_r up to 0.9 and the packing's
// largest volume fraction (the fcc close packing pi/(3 sqrt 2) = 0.74048 for
// N = 4 n^3, where the packing is the bare lattice with every neighbour at r0),
// on the oracle and the fastest measured kernel (simd, results/benchmarks.md),
// here on one thread: two threads on a 108 to 864-particle box on this shared
// 2-core machine spend seconds in barriers (the 1-vs-2-thread identity is
// kernel_race_test's job).

struct Extreme {
  std::string kernel;
  std::size_t particles;  // 4 n^3, so that the largest phi is the fcc lattice
  double phi;
  double relaxed_shear;  // gamma T_r

  friend void PrintTo(const Extreme& e, std::ostream* out) {
    *out << e.kernel << ", N = " << e.particles << ", phi = " << e.phi << ", gamma T_r = " << e.relaxed_shear;
  }
};

class Extremes : public ::testing::TestWithParam<Extreme> {};

TEST_P(Extremes, NoNanNoLostParticleNoneOutsideTheBox) {
  const Extreme& e = GetParam();
  ShearScene scene;
  scene.particles = e.particles;
  scene.volume_fraction = e.phi;
  scene.law = {1.0, 1.0 / 0.3, 2.0};  // T_n/T_r = 0.3
  scene.shear_rate = e.relaxed_shear / scene.relaxation_time();
  scene.dt = 0.02;
  scene.steps = 3000;  // strain 8 at gamma T_r = 0.9
  scene.sample_every = 10;
  scene.packing_sweeps = 200;
  scene.kernel = e.kernel;
  const SystemState initial = initial_shear_state(validate(scene));
  ShearRun run(validate(scene), initial);
  std::size_t checks = 0;
  std::string first_fault;
  double largest_force = 0.0;
  double largest_speed = 0.0;  // relative to the mean flow
  run.advance(scene.steps, [&](std::uint64_t step) {
    if (step % 50 != 0 || !first_fault.empty()) return;
    const SystemState state = run.state();
    first_fault = find_state_fault(state, scene.particles, scene.box_side());
    for (const Vec3& x : state.position) {
      // Strictly inside [0, L): the kernels wrap every step.
      if ((x.array() < 0.0).any() || (x.array() >= scene.box_side()).any()) first_fault = "outside [0, L)";
    }
    for (const ContactRecord& c : state.contacts) largest_force = std::max(largest_force, std::fabs(c.force));
    for (std::size_t p = 0; p < state.position.size(); ++p) {
      Vec3 relative = state.velocity[p];
      relative.x() -= scene.shear_rate * state.position[p].z();
      largest_speed = std::max(largest_speed, relative.norm());
    }
    ++checks;
  });
  EXPECT_EQ(first_fault, "");
  EXPECT_EQ(checks, scene.steps / 50);
  const ShearResult result = run.result();
  EXPECT_TRUE(result.mean_total().allFinite());
  EXPECT_GT(result.mean_total()(0, 2), 0.0);  // sheared, so sigma_xz > 0
  // The blow-up guard's speed bound leaves healthy extremes a wide margin
  // (measured: at most 1.0 against 4.5 a/T_n); a factor 2 is asserted.
  EXPECT_LT(2.0 * largest_speed, fluctuation_speed_limit(scene));
  std::printf(
      "[ measured ] %s N %zu phi %.5g gamma T_r %.2g: sigma_xz %.4g, contacts/particle %.3g, largest |f| %.3g K a, "
      "fastest particle %.3g a/T_n of the guard's %.3g\n",
      e.kernel.c_str(), e.particles, e.phi, e.relaxed_shear, result.mean_total()(0, 2),
      result.mean_contacts_per_particle, largest_force, largest_speed, fluctuation_speed_limit(scene));
}

// The largest phi the harness accepts (validate: phi <= 0.74048), just below
// the fcc close packing pi/(3 sqrt 2) = 0.7404805 that the packing reaches for
// N = 4 n^3 and r0 = 2a.
constexpr double kLargestPhi = 0.74048;

INSTANTIATE_TEST_SUITE_P(Shear, Extremes,
                         ::testing::Values(Extreme{"oracle", 108, 0.64, 0.5}, Extreme{"oracle", 108, 0.64, 0.9},
                                           Extreme{"oracle", 108, kLargestPhi, 0.5},
                                           Extreme{"oracle", 108, kLargestPhi, 0.9}, Extreme{"simd", 864, 0.64, 0.9},
                                           Extreme{"simd", 864, kLargestPhi, 0.5},
                                           Extreme{"simd", 864, kLargestPhi, 0.9}),
                         [](const auto& test_info) {
                           const Extreme& e = test_info.param;
                           std::string name = e.kernel + "_n" + std::to_string(e.particles) + "_phi" +
                                              std::to_string(static_cast<int>(e.phi * 1e5)) + "_gTr" +
                                              std::to_string(static_cast<int>(e.relaxed_shear * 10));
                           return name;
                         });

TEST(ExtremePacking, TheLargestPackableFractionIsTheFccCloseLimit) {
  // Above it the packing refuses, naming the limit.
  const double fcc_limit = std::numbers::pi / (3.0 * std::numbers::sqrt2);
  const double side_just_above = std::cbrt(108.0 * 4.0 / 3.0 * std::numbers::pi / (fcc_limit * (1.0 + 1e-9)));
  try {
    (void)random_packing({108, side_just_above, 2.0, 1, 10});
    ADD_FAILURE() << "packed above the fcc close limit";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("fcc close-packing limit"), std::string::npos) << error.what();
  }
  const double side = std::cbrt(108.0 * 4.0 / 3.0 * std::numbers::pi / kLargestPhi);
  const Packing packing = random_packing({108, side, 2.0, 1, 10});
  EXPECT_EQ(packing.acceptance, 0.0);  // no room to move
  EXPECT_GE(smallest_pair_distance(packing.position, side), 2.0);
}

}  // namespace
}  // namespace shearbench
