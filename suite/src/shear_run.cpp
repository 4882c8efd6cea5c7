#include <shearbench/suite/shear_run.hpp>

#include <chrono>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/suite/packing.hpp>

namespace shearbench {

SystemState initial_shear_state(const ShearScene& scene, double* packing_acceptance) {
  validate(scene);
  const double side = scene.box_side();
  const Packing packing = random_packing({scene.particles, side, scene.law.contact_distance, scene.seed,
                                          scene.packing_sweeps});
  if (packing_acceptance) *packing_acceptance = packing.acceptance;
  SystemState state;
  state.position = packing.position;
  state.velocity.reserve(scene.particles);
  // No contacts at t = 0, so no force: the half-step velocity is the initial one.
  for (const Vec3& x : state.position) state.velocity.emplace_back(scene.shear_rate * x.z(), 0.0, 0.0);
  return state;
}

ShearResult run_shear(const ShearScene& scene, const StepObserver& observer) {
  double acceptance = 0.0;
  const SystemState initial = initial_shear_state(scene, &acceptance);
  ShearResult result = run_shear(scene, initial, observer);
  result.packing_acceptance = acceptance;
  return result;
}

ShearResult run_shear(const ShearScene& scene, const SystemState& initial, const StepObserver& observer) {
  validate(scene);
  ShearResult result;
  const KernelSetup setup = scene.kernel_setup();
  auto kernel = make_kernel(scene.kernel, setup);
  kernel->load(initial);
  result.side = setup.box.side;

  const double volume = setup.box.volume();
  const auto particles = static_cast<double>(scene.particles);
  std::vector<double> profile_sum(scene.profile_bins, 0.0), profile_count(scene.profile_bins, 0.0);
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t step = 1; step <= scene.steps; ++step) {
    const bool sampled = step % scene.sample_every == 0;
    const StepSample sample = kernel->step(sampled);
    if (sampled) {
      if (!sample.contact_virial.allFinite() || !sample.kinetic.allFinite()) {
        throw std::runtime_error(fmt::format("the run went unstable: non-finite stress at step {} (t = {} T_n)",
                                             step, static_cast<double>(step) * scene.dt));
      }
      StressSample s;
      s.step = step;
      s.time = static_cast<double>(step) * scene.dt;
      s.strain = scene.shear_rate * s.time;
      s.collisional = -sample.contact_virial / volume;
      s.streaming = -sample.kinetic / volume;
      s.contacts_per_particle = 2.0 * static_cast<double>(sample.contacts) / particles;
      if (step > scene.warmup_steps) {
        result.mean_collisional += s.collisional;
        result.mean_streaming += s.streaming;
        result.mean_contacts_per_particle += s.contacts_per_particle;
        for (std::size_t b = 0; b < scene.profile_bins; ++b) {
          profile_sum[b] += sample.profile_velocity_sum[b];
          profile_count[b] += sample.profile_count[b];
        }
        ++result.averaged_samples;
      }
      result.samples.push_back(s);
    }
    if (observer) observer(step);
  }
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.counters = kernel->counters();
  result.particle_steps_per_second =
      result.wall_seconds > 0.0 ? particles * static_cast<double>(scene.steps) / result.wall_seconds : 0.0;
  if (result.averaged_samples > 0) {
    const auto count = static_cast<double>(result.averaged_samples);
    result.mean_collisional /= count;
    result.mean_streaming /= count;
    result.mean_contacts_per_particle /= count;
  }
  result.velocity_profile.resize(scene.profile_bins);
  for (std::size_t b = 0; b < scene.profile_bins; ++b) {
    result.velocity_profile[b] = profile_count[b] > 0.0 ? profile_sum[b] / profile_count[b] : 0.0;
  }
  return result;
}

}  // namespace shearbench
