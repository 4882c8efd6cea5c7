#include <shearbench/harness/shear_scene.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/memory_estimate.hpp>
#include <shearbench/harness/stability.hpp>

namespace shearbench {

double ShearScene::spring_time() const { return std::sqrt(mass / law.stiffness); }

double ShearScene::effective_viscosity_factor() const {
  if (!std::isfinite(law.dashpot) || shear_rate == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return 2.0 * radius / (law.dashpot * shear_rate);
}

double ShearScene::box_side() const {
  const double particle_volume = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  return std::cbrt(static_cast<double>(particles) * particle_volume / volume_fraction);
}

KernelSetup ShearScene::kernel_setup() const {
  KernelSetup setup;
  setup.model = model;
  setup.law = law;
  setup.scheme = scheme;
  setup.allow_unstable_scheme = !stability_check;
  setup.mass = mass;
  setup.dt = dt;
  setup.box = {box_side(), shear_rate};
  setup.skin = skin;
  setup.threads = threads;
  setup.profile_bins = profile_bins;
  return setup;
}

CheckedShearScene validate(const ShearScene& scene) {
  if (scene.particles < 2 || scene.particles > kMaxParticles) {
    throw std::invalid_argument(fmt::format(
        "particles N = {} is out of range: it must be in [2, {}] (the kernels index particles with 32-bit integers)",
        scene.particles, kMaxParticles));
  }
  require_range("volume fraction phi", scene.volume_fraction, 0.0, kLargestVolumeFraction, /*lower_open=*/true);
  require_positive("radius a", scene.radius);
  require_positive("mass m", scene.mass);
  require_positive("stiffness K", scene.law.stiffness);
  if (scene.model == ContactModel::series) {
    // An infinite dashpot is the elastic limit T_n/T_r = 0 of the series model.
    if (!(scene.law.dashpot > 0.0)) {
      throw std::invalid_argument(fmt::format(
          "dashpot R = {} is out of range: it must be > 0 (use +inf for the elastic limit)", scene.law.dashpot));
    }
  } else {
    require_positive("dashpot R", scene.law.dashpot);
  }
  require_range("contact distance r0", scene.law.contact_distance, 2.0 * scene.radius, 4.0 * scene.radius);
  const double spring_time = scene.spring_time();
  if (!std::isfinite(scene.shear_rate) || std::fabs(scene.shear_rate) * spring_time > kLargestShearRate) {
    throw std::invalid_argument(fmt::format(
        "shear rate gamma = {} (gamma T_n = {:.4g}) is out of range: |gamma T_n| must be at most {}; above it the "
        "mean flow alone closes neighbours at gamma r0, faster than the 2 r0/T_n at which a head-on contact "
        "overlaps by the whole contact distance, so no contact is resolved",
        scene.shear_rate, scene.shear_rate * spring_time, kLargestShearRate));
  }
  require_positive("time step dt", scene.dt);
  if (scene.steps == 0) throw std::invalid_argument("steps = 0 is out of range: it must be at least 1");
  if (scene.warmup_steps >= scene.steps) {
    throw std::invalid_argument(fmt::format("warm-up steps = {} is out of range: it must be below steps = {}",
                                            scene.warmup_steps, scene.steps));
  }
  // Averaged samples are those at multiples of sample_every in (warmup, steps].
  if (scene.sample_every != 0 && scene.steps / scene.sample_every == scene.warmup_steps / scene.sample_every) {
    throw std::invalid_argument(fmt::format(
        "sample interval = {} steps is out of range: no sample falls after the warm-up (steps {} to {}); it must be "
        "in [1, {}] (steps - warm-up)",
        scene.sample_every, scene.warmup_steps + 1, scene.steps, scene.steps - scene.warmup_steps));
  }
  require_range("profile bins", static_cast<double>(scene.profile_bins), 0.0, 10000.0);
  require_at_least("packing sweeps", scene.packing_sweeps, 0);
  require_range("skin", scene.skin, 0.0, scene.radius * 4.0);
  // A pair must see at most one image of its partner.
  const double side = scene.box_side();
  const double reach = scene.law.contact_distance + scene.skin;
  if (!(side > 2.0 * reach)) {
    const double particle_volume = 4.0 / 3.0 * std::numbers::pi * std::pow(scene.radius, 3);
    const double needed = std::pow(2.0 * reach, 3) * scene.volume_fraction / particle_volume;
    throw std::invalid_argument(fmt::format(
        "particles N = {} is too small for the box: at phi = {} the side L = {:.4g} must exceed "
        "2 (r0 + skin) = {:.4g}; use N >= {}",
        scene.particles, scene.volume_fraction, side, 2.0 * reach, static_cast<long long>(std::floor(needed)) + 1));
  }
  const KernelInfo& kernel = find_kernel(scene.kernel);
  require_thread_count(kernel, scene.threads);
  require_implemented(kernel, scene.scheme);
  // Explicit Euler's own limit dt <= 2 T_r is the Euler case of the bound below.
  check_contact_scheme(scene.model, scene.law, scene.dt, scene.scheme, /*allow_unstable=*/!scene.stability_check);
  if (scene.stability_check) require_stable_time_step(scene);
  require_memory_fits(scene);
  return CheckedShearScene(scene);
}

}  // namespace shearbench
