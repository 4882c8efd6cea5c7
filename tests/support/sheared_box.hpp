#pragma once
// The dense sheared box that the kernel tests start from: a random packing at
// phi = 0.6, T_n/T_r = 0.3, gamma T_n = 0.05, dt = T_n/50, with Gaussian
// velocity fluctuations (0.05 a/T_n) so that contacts form and lists are rebuilt
// within a few tens of steps. Units: a = 1, m = 1, K = 1 (T_n = 1).

#include <cstddef>
#include <random>

#include <shearbench/kernels/kernel.hpp>
#include <shearbench/harness/shear_run.hpp>

namespace shearbench::test {

struct ShearedBox {
  KernelSetup setup;
  SystemState state;
};

// `contact_distance` above 2 a coats the spheres, so that more pairs touch.
inline ShearedBox sheared_box(std::size_t particles, double skin, double contact_distance) {
  ShearScene scene;
  scene.particles = particles;
  scene.volume_fraction = 0.6;
  scene.law = {1.0, 1.0 / 0.3, 2.0};
  scene.shear_rate = 0.05;
  scene.dt = 0.02;
  scene.packing_sweeps = 20;
  scene.seed = 7;
  scene.skin = skin;
  scene.profile_bins = 4;
  ShearedBox box{scene.kernel_setup(), initial_shear_state(validate(scene))};
  box.setup.law.contact_distance = contact_distance;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> fluctuation(0.0, 0.05);
  for (Vec3& v : box.state.velocity) v += Vec3(fluctuation(rng), fluctuation(rng), fluctuation(rng));
  return box;
}

}  // namespace shearbench::test
