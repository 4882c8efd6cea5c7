#include <shearbench/harness/shear_run.hpp>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/packing.hpp>
#include <shearbench/harness/scene_fields.hpp>

#include "checkpoint_format.hpp"

namespace shearbench {

SystemState initial_shear_state(const CheckedShearScene& checked, double* packing_acceptance, bool progress,
                                double* largest_overlap, const std::atomic<bool>* stop) {
  const ShearScene& scene = *checked;
  const double side = scene.box_side();
  const Packing packing = initial_packing({scene.particles, side, scene.law.contact_distance, scene.seed,
                                           scene.packing_sweeps, progress, scene.initial, stop});
  if (packing_acceptance) *packing_acceptance = packing.acceptance;
  if (largest_overlap) *largest_overlap = packing.largest_overlap;
  SystemState state;
  state.position = packing.position;
  state.velocity.reserve(scene.particles);
  // No contacts at t = 0, so no force: the half-step velocity is the initial one.
  for (const Vec3& x : state.position) state.velocity.emplace_back(scene.shear_rate * x.z(), 0.0, 0.0);
  return state;
}

std::string find_state_fault(const SystemState& state, std::size_t particles, double side) {
  if (state.position.size() != particles || state.velocity.size() != particles) {
    return fmt::format("{} positions and {} velocities for N = {} particles (particles lost)", state.position.size(),
                       state.velocity.size(), particles);
  }
  const double low = -kWrapTolerance * side, high = side * (1.0 + kWrapTolerance);
  for (std::size_t p = 0; p < particles; ++p) {
    const Vec3& x = state.position[p];
    const Vec3& v = state.velocity[p];
    if (!x.allFinite())
      return fmt::format("particle {} has a non-finite position ({}, {}, {})", p, x.x(), x.y(), x.z());
    if (!v.allFinite())
      return fmt::format("particle {} has a non-finite velocity ({}, {}, {})", p, v.x(), v.y(), v.z());
    if ((x.array() < low).any() || (x.array() >= high).any()) {
      return fmt::format("particle {} is outside the box [0, L = {}): position ({}, {}, {})", p, side, x.x(), x.y(),
                         x.z());
    }
  }
  for (const ContactRecord& c : state.contacts) {
    if (!std::isfinite(c.force))
      return fmt::format("the contact of particles {} and {} has force {}", c.i, c.j, c.force);
  }
  return {};
}

double fluctuation_speed_limit(const ShearScene& scene) {
  const double r0 = scene.law.contact_distance;
  double limit = 2.0 * r0 / scene.spring_time() + std::fabs(scene.shear_rate) * r0;
  if (scene.model == ContactModel::parallel) limit += 2.0 * scene.law.dashpot * r0 / scene.mass;
  return limit;
}

std::string find_runaway_particle(const SystemState& state, double shear_rate, double limit) {
  for (std::size_t p = 0; p < state.position.size() && p < state.velocity.size(); ++p) {
    Vec3 relative = state.velocity[p];
    relative.x() -= shear_rate * state.position[p].z();
    const double speed = relative.norm();
    if (speed > limit) {
      const Vec3& v = state.velocity[p];
      return fmt::format(
          "particle {} moves at {:.4g} relative to the mean flow (velocity ({:.4g}, {:.4g}, {:.4g}) at z = {:.4g}), "
          "above the speed limit {:.4g} at which a head-on contact overlaps by the whole contact distance r0 (no "
          "resolved contact does; speeds in the scene's length per time): dt is too large for the contacts met, or "
          "the shear is far outside the model's regime",
          p, speed, v.x(), v.y(), v.z(), state.position[p].z(), limit);
    }
  }
  return {};
}

std::vector<std::string> shear_regime_warnings(const ShearScene& scene) {
  std::vector<std::string> warnings;
  const double shear_spring = std::fabs(scene.shear_rate) * scene.spring_time();
  if (shear_spring > 0.1) {
    warnings.push_back(fmt::format(
        "gamma T_n = {:.4g} is above 0.1, outside the model's regime: contacts last a large fraction of the shear "
        "time 1/gamma, so the flow is no longer made of resolved binary collisions (the run stops, status 1, if a "
        "particle outruns the contacts)",
        shear_spring));
  }
  const double shear_relaxation = std::fabs(scene.shear_rate) * scene.relaxation_time();
  if (scene.model == ContactModel::series && scene.shear_rate != 0.0 && !(shear_relaxation < 1.0)) {
    warnings.push_back(fmt::format(
        "gamma T_r = {:.4g} is 1 or more, outside the series model's regime (gamma T_r << 1): the dashpot relaxes "
        "contact forces more slowly than the shear renews the contacts, so the dissipation cannot keep up with the "
        "shear heating{}",
        shear_relaxation, std::isinf(shear_relaxation) ? " (T_r infinite: no dissipation at all)" : ""));
  }
  return warnings;
}

namespace {

// Steps between full state checks: one save() per 100 steps, about 1 % of a
// step's cost at most (a save copies N particles and sorts the contacts).
constexpr std::uint64_t kFullCheckEvery = 100;

// The scene's kernel set-up with its phases timed: a handful of clock reads
// per step and thread (kernels/common/phase_clock.hpp and the kernels' step
// comments: 3 to 7 on a plain step of the list kernels, a few more on rebuild
// and sampled steps, 2 more per colour for cells-coloured).
KernelSetup timed_kernel_setup(const ShearScene& scene) {
  KernelSetup setup = scene.kernel_setup();
  setup.time_phases = true;
  return setup;
}

[[noreturn]] void throw_unstable(const ShearScene& scene, std::uint64_t step, const std::string& fault) {
  const double time = static_cast<double>(step) * scene.dt / scene.spring_time();
  throw UnstableRunError(fmt::format("the run went unstable at step {} (t = {:.6g} T_n, dt = {} T_n): {}", step, time,
                                     scene.dt / scene.spring_time(), fault),
                         step);
}

}  // namespace

struct ShearRun::Impl {
  ShearScene scene;
  std::unique_ptr<Kernel> kernel;
  ShearProgress progress;    // everything a checkpoint must carry besides the state
  KernelCounters counted;    // of this kernel object's counters, already added to progress
  bool failed = false;       // an UnstableRunError was thrown: no further steps or checkpoints
  double speed_limit = 0.0;  // fluctuation_speed_limit(scene)
  // This object's own share of progress.wall_seconds and progress.timed_steps
  // (a resumed run's progress carries the earlier invocations' too).
  double invocation_wall_seconds = 0.0;
  std::uint64_t invocation_steps = 0;

  // Throws UnstableRunError (and marks the run failed) when `state` is faulty.
  void check(const SystemState& state, const std::string& fallback = {}) {
    std::string fault = find_state_fault(state, scene.particles, scene.box_side());
    if (fault.empty()) fault = find_runaway_particle(state, scene.shear_rate, speed_limit);
    if (fault.empty()) fault = fallback;
    if (fault.empty()) return;
    failed = true;
    throw_unstable(scene, progress.step, fault);
  }
};

ShearRun::ShearRun(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ShearRun::ShearRun(ShearRun&&) noexcept = default;
ShearRun& ShearRun::operator=(ShearRun&&) noexcept = default;
ShearRun::~ShearRun() = default;

ShearRun::ShearRun(const CheckedShearScene& checked, const SystemState& initial) : impl_(std::make_unique<Impl>()) {
  const ShearScene& scene = *checked;
  impl_->scene = scene;
  impl_->speed_limit = fluctuation_speed_limit(scene);
  impl_->kernel = make_kernel(scene.kernel, timed_kernel_setup(scene));
  impl_->kernel->load(initial);
  impl_->progress.step = initial.step;
  impl_->progress.profile_velocity_sum.assign(scene.profile_bins, 0.0);
  impl_->progress.profile_count.assign(scene.profile_bins, 0.0);
  impl_->progress.profile_mean_sum.assign(scene.profile_bins, 0.0);
  impl_->progress.profile_mean_square_sum.assign(scene.profile_bins, 0.0);
  impl_->progress.profile_mean_samples.assign(scene.profile_bins, 0.0);
}

ShearRun ShearRun::resume(const CheckedShearScene& checked, const std::filesystem::path& checkpoint) {
  const ShearScene& scene = *checked;
  ShearCheckpoint saved = read_checkpoint(checkpoint);
  const std::string expected = scene_fingerprint(scene);
  if (saved.scene != expected) {
    throw std::invalid_argument(
        fmt::format("checkpoint {} belongs to another scene:\n  checkpoint: {}\n  this run:   {}", checkpoint.string(),
                    saved.scene, expected));
  }
  if (saved.progress.step > scene.steps) {
    throw std::invalid_argument(fmt::format("steps = {} is out of range for resuming {}: it must be at least {}",
                                            scene.steps, checkpoint.string(), saved.progress.step));
  }
  for (const std::vector<double>* bins :
       {&saved.progress.profile_velocity_sum, &saved.progress.profile_count, &saved.progress.profile_mean_sum,
        &saved.progress.profile_mean_square_sum, &saved.progress.profile_mean_samples}) {
    if (bins->size() != scene.profile_bins) {
      throw std::invalid_argument(fmt::format("checkpoint {} is inconsistent: {} profile bins for a scene of {}",
                                              checkpoint.string(), bins->size(), scene.profile_bins));
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->scene = scene;
  impl->speed_limit = fluctuation_speed_limit(scene);
  impl->kernel = make_kernel(scene.kernel, timed_kernel_setup(scene));
  impl->kernel->load(saved.state);
  impl->progress = std::move(saved.progress);
  return ShearRun(std::move(impl));
}

std::uint64_t ShearRun::step() const noexcept { return impl_->progress.step; }
bool ShearRun::finished() const noexcept { return impl_->progress.step >= impl_->scene.steps; }

void ShearRun::advance(std::uint64_t last_step, const StepObserver& observer, const std::atomic<bool>* stop) {
  const ShearScene& scene = impl_->scene;
  ShearProgress& p = impl_->progress;
  const double volume = scene.kernel_setup().box.volume();
  const auto particles = static_cast<double>(scene.particles);
  last_step = std::min(last_step, scene.steps);
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t first_step = p.step;
  if (impl_->failed) throw std::logic_error("ShearRun::advance after the run went unstable");
  while (p.step < last_step && !(stop && stop->load(std::memory_order_relaxed))) {
    const std::uint64_t step = p.step + 1;
    const bool sampled = scene.sample_every != 0 && step % scene.sample_every == 0;
    const StepSample sample = impl_->kernel->step(sampled);
    p.step = step;
    if (sampled) {
      // The cheap guard, every sample: any non-finite velocity or position
      // makes the kinetic sum non-finite, any non-finite force the virial. The
      // state then names the particle.
      if (!sample.contact_virial.allFinite() || !sample.kinetic.allFinite()) {
        impl_->check(state(), fmt::format("non-finite stress sample (contact virial xx = {}, kinetic xx = {})",
                                          sample.contact_virial(0, 0), sample.kinetic(0, 0)));
      }
      // The kinetic sum's trace is sum m |w'|^2: below m limit^2 no particle
      // can be above the speed limit, so the state is saved only when one may be.
      if (sample.kinetic.trace() > scene.mass * impl_->speed_limit * impl_->speed_limit) impl_->check(state());
      StressSample s;
      s.step = step;
      s.time = static_cast<double>(step) * scene.dt;
      s.strain = scene.shear_rate * s.time;
      s.collisional = -sample.contact_virial / volume;
      s.streaming = -sample.kinetic / volume;
      s.contacts_per_particle = 2.0 * static_cast<double>(sample.contacts) / particles;
      if (step > scene.warmup_steps) {
        p.sum_collisional += s.collisional;
        p.sum_streaming += s.streaming;
        p.sum_contacts_per_particle += s.contacts_per_particle;
        for (std::size_t b = 0; b < scene.profile_bins; ++b) {
          p.profile_velocity_sum[b] += sample.profile_velocity_sum[b];
          p.profile_count[b] += sample.profile_count[b];
          if (sample.profile_count[b] > 0.0) {
            const double bin_mean = sample.profile_velocity_sum[b] / sample.profile_count[b];
            p.profile_mean_sum[b] += bin_mean;
            p.profile_mean_square_sum[b] += bin_mean * bin_mean;
            p.profile_mean_samples[b] += 1.0;
          }
        }
        ++p.averaged_samples;
      }
      p.samples.push_back(s);
    }
    // The full guard (positions inside the box, nothing lost, nothing
    // non-finite) costs a save() of the state: every kFullCheckEvery steps, at
    // the end of the run and before every checkpoint. It catches what the cheap
    // one cannot: a particle so fast that the kernel's wrap no longer brings it
    // back (|x| >> L, where floor(x/L) L loses the fraction).
    if (step % kFullCheckEvery == 0 || step == scene.steps) impl_->check(state());
    if (observer) observer(step);
  }
  if (p.step > first_step) {
    if (p.segments.empty() || p.segments.back().kernel != scene.kernel || p.segments.back().threads != scene.threads ||
        p.segments.back().last_step != first_step) {
      p.segments.push_back({scene.kernel, scene.threads, first_step, p.step});
    } else {
      p.segments.back().last_step = p.step;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  p.wall_seconds += seconds;
  p.timed_steps += p.step - first_step;
  impl_->invocation_wall_seconds += seconds;
  impl_->invocation_steps += p.step - first_step;
  const KernelCounters now = impl_->kernel->counters();
  p.rebuilds += now.rebuilds - impl_->counted.rebuilds;
  p.contact_updates += now.contact_updates - impl_->counted.contact_updates;
  impl_->counted = now;
}

SystemState ShearRun::state() const {
  SystemState state;
  impl_->kernel->save(state);
  return state;
}

void ShearRun::write_checkpoint(const std::filesystem::path& path) const {
  ShearCheckpoint checkpoint;
  checkpoint.scene = scene_fingerprint(impl_->scene);
  checkpoint.state = state();
  // Never replace a good checkpoint by a bad state.
  impl_->check(checkpoint.state);
  checkpoint.progress = impl_->progress;
  shearbench::write_checkpoint(path, checkpoint);
}

ShearResult ShearRun::result() const {
  const ShearScene& scene = impl_->scene;
  const ShearProgress& p = impl_->progress;
  ShearResult result;
  result.side = scene.box_side();
  result.samples = p.samples;
  result.averaged_samples = p.averaged_samples;
  if (p.averaged_samples > 0) {
    const auto count = static_cast<double>(p.averaged_samples);
    result.mean_collisional = p.sum_collisional / count;
    result.mean_streaming = p.sum_streaming / count;
    result.mean_contacts_per_particle = p.sum_contacts_per_particle / count;
  }
  result.velocity_profile.assign(scene.profile_bins, NAN);
  result.profile_count.assign(scene.profile_bins, 0.0);
  result.profile_standard_error.assign(scene.profile_bins, NAN);
  for (std::size_t b = 0; b < scene.profile_bins; ++b) {
    result.profile_count[b] = p.profile_count[b];
    if (p.profile_count[b] > 0.0) result.velocity_profile[b] = p.profile_velocity_sum[b] / p.profile_count[b];
    const double n = p.profile_mean_samples[b];
    if (n >= 2.0) {
      const double mean = p.profile_mean_sum[b] / n;
      const double variance = std::max(0.0, (p.profile_mean_square_sum[b] - n * mean * mean) / (n - 1.0));
      result.profile_standard_error[b] = std::sqrt(variance / n);
    }
  }
  result.segments = p.segments;
  result.counters = {p.step, p.rebuilds, p.contact_updates};
  result.wall_seconds = p.wall_seconds;
  result.particle_steps_per_second =
      p.wall_seconds > 0.0 ? static_cast<double>(scene.particles) * static_cast<double>(p.timed_steps) / p.wall_seconds
                           : 0.0;
  result.invocation_steps = impl_->invocation_steps;
  result.invocation_serial_steps = impl_->kernel->counters().serial_steps;
  result.invocation_phase_seconds = impl_->kernel->phase_times();
  result.invocation_wall_seconds = impl_->invocation_wall_seconds;
  if (impl_->invocation_steps > 0 && impl_->invocation_wall_seconds > 0.0) {
    result.invocation_particle_steps_per_second = static_cast<double>(scene.particles) *
                                                  static_cast<double>(impl_->invocation_steps) /
                                                  impl_->invocation_wall_seconds;
  }
  return result;
}

ShearResult run_shear(const CheckedShearScene& scene, const SystemState& initial, const StepObserver& observer) {
  ShearRun run(scene, initial);
  run.advance(scene->steps, observer);
  return run.result();
}

ShearResult run_shear(const CheckedShearScene& scene, const StepObserver& observer) {
  double acceptance = 0.0, overlap = 0.0;
  const SystemState initial = initial_shear_state(scene, &acceptance, false, &overlap);
  ShearResult result = run_shear(scene, initial, observer);
  result.packing_acceptance = acceptance;
  result.initial_overlap = overlap;
  return result;
}

}  // namespace shearbench
