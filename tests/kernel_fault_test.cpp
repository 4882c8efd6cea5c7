// Every registered kernel, on 1 and 2 threads, at the edges of its input.
//
// States no healthy run reaches: a particle far outside the box, or with a
// non-finite position or velocity (what an unstable run produces). A kernel
// must not crash or index out of its arrays; it steps on (the state is
// garbage) and the harness's state check reports the run as unstable, naming
// the step and the particle.
//
// A box so dilute that a grid of cells as wide as the contact reach would
// hold a billion cells: the kernel's grid stays at a few cells per particle.
// Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/shear_run.hpp>

#include "support/kernel_cases.hpp"

namespace shearbench {
namespace {

using test::case_name;
using test::kernel_cases;
using test::KernelCase;

// The particle the faults are put on.
constexpr std::size_t kFaulty = 17;

ShearScene fault_scene(const KernelCase& c) {
  ShearScene scene;
  scene.particles = 600;
  scene.volume_fraction = 0.5;
  scene.shear_rate = 0.02;
  scene.steps = 5;
  scene.sample_every = 1;
  scene.packing_sweeps = 20;
  scene.seed = 3;
  scene.kernel = c.name;
  scene.threads = c.threads;
  return scene;
}

struct Fault {
  const char* what;
  Vec3 value;  // the position of particle kFaulty, or its velocity when `velocity`
  bool velocity;
  // The state stays faulty, so the harness must report it. A finite position
  // outside the box is not a fault by itself: the kernels wrap it into the box
  // (where floor(x / L) L has lost the fraction: anywhere in the box) or leave
  // it outside, and then the harness reports it.
  bool reported;
};

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

const Fault kFaults[] = {
    {"far outside the box", Vec3(1e30, -3e25, 4e20), false, false},
    {"outside the box", Vec3(-1e6, 1e7, -1e8), false, false},
    {"huge position", Vec3(1e300, 1e300, -1e300), false, false},
    {"NaN position", Vec3(kNaN, 5.0, 5.0), false, true},
    {"infinite position", Vec3(5.0, kInf, -kInf), false, true},
    {"huge velocity", Vec3(1e200, -1e200, 1e200), true, true},
    {"NaN velocity", Vec3(kNaN, kNaN, kNaN), true, true},
};

class KernelFault : public ::testing::TestWithParam<KernelCase> {};

TEST_P(KernelFault, AnyPositionIsSteppedWithoutCrashingAndTheHarnessReportsAFaultyState) {
  const ShearScene scene = fault_scene(GetParam());
  const SystemState healthy = initial_shear_state(validate(scene));
  for (const Fault& fault : kFaults) {
    SCOPED_TRACE(fault.what);
    SystemState state = healthy;
    (fault.velocity ? state.velocity : state.position)[kFaulty] = fault.value;

    // The kernel alone: load, steps and save, without a crash.
    bool faulty = false;
    {
      auto kernel = make_kernel(scene.kernel, scene.kernel_setup());
      kernel->load(state);
      for (int s = 0; s < 3; ++s) kernel->step(s % 2 == 0);
      SystemState saved;
      kernel->save(saved);
      EXPECT_EQ(saved.size(), state.size());
      faulty = !find_state_fault(saved, scene.particles, scene.box_side()).empty();
      if (fault.reported) {
        EXPECT_TRUE(faulty);
      }
    }

    // Through the harness: a faulty state stops the run as unstable, naming
    // the step and a particle (the faulty one, or one its NaN reached through
    // a contact); a state the kernel brought back into the box runs on.
    ShearRun run(validate(scene), state);
    try {
      run.advance(scene.steps);
      EXPECT_FALSE(faulty) << "the run did not report the fault";
      EXPECT_TRUE(run.finished());
    } catch (const UnstableRunError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("went unstable at step"), std::string::npos) << message;
      EXPECT_NE(message.find("particle"), std::string::npos) << message;
      EXPECT_LE(e.step(), scene.steps);
    }
  }
}

TEST_P(KernelFault, AVeryDiluteBoxRunsWithAGridOfAFewCellsPerParticle) {
  ShearScene scene = fault_scene(GetParam());
  scene.particles = 256;
  scene.volume_fraction = 1e-6;  // L = 1023 a: (L / (r0 + skin))^3 = 8.8e7 cells of the contact reach
  scene.profile_bins = 4;
  // A sparse lattice, not the harness's packing: this tests the kernels' memory
  // alone. Random velocities, so that the particles move through cells.
  const double side = scene.box_side();
  SystemState initial;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (std::size_t k = 0; k < scene.particles; ++k) {
    const Vec3 site(static_cast<double>(k % 7), static_cast<double>(k / 7 % 7), static_cast<double>(k / 49));
    initial.position.push_back((site + Vec3::Constant(0.5)) * (side / 7.0));
    initial.velocity.emplace_back(jitter(rng), jitter(rng), jitter(rng));
  }
  auto kernel = make_kernel(scene.kernel, scene.kernel_setup());
  kernel->load(initial);
  for (int s = 0; s < 5; ++s) kernel->step(true);
  if (GetParam().name != "oracle") {  // the only kernel without a grid
    EXPECT_GT(kernel->grid_cells(), 0u);
  }
  EXPECT_LE(kernel->grid_cells(), 4096u);  // 16^3: the floor of the cap for small N
  SystemState saved;
  kernel->save(saved);
  EXPECT_EQ(find_state_fault(saved, scene.particles, scene.box_side()), "");
}

INSTANTIATE_TEST_SUITE_P(RegisteredKernels, KernelFault, ::testing::ValuesIn(kernel_cases()), case_name);

}  // namespace
}  // namespace shearbench
