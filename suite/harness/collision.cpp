#include <shearbench/harness/collision.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/kernels/registry.hpp>
#include <shearbench/io/validate.hpp>

namespace shearbench {

CollisionMeasurement simulate_collision(const CollisionSetup& setup) {
  require_range("ratio T_n/T_r", setup.ratio, 0.0, 1e12);
  if (setup.model == ContactModel::parallel && setup.ratio == 0.0) {
    throw std::invalid_argument(
        "ratio T_n/T_r = 0 is out of range for the parallel model: it needs a finite dashpot, ratio > 0");
  }
  require_positive("time step dt", setup.dt);
  require_range("time step dt", setup.dt, 0.0, 1.0, /*lower_open=*/true);
  if (!(setup.phase >= 0.0 && setup.phase < 1.0)) {
    throw std::invalid_argument(fmt::format("phase = {} is out of range: it must be in [0, 1)", setup.phase));
  }
  require_positive("maximum time", setup.max_time);

  constexpr double r0 = 2.0;
  constexpr double side = 40.0;
  KernelSetup kernel_setup;
  kernel_setup.model = setup.model;
  kernel_setup.law = ContactLaw::from_ratio(1.0, setup.ratio, 1.0, r0);
  kernel_setup.mass = 1.0;
  kernel_setup.dt = setup.dt;
  kernel_setup.box = {side, 0.0};
  kernel_setup.skin = setup.skin;
  kernel_setup.scheme = setup.scheme;
  kernel_setup.allow_unstable_scheme = setup.allow_unstable_scheme;
  auto kernel = make_kernel(setup.kernel, kernel_setup);

  // The collision is linear, so the outcome does not depend on the speed; keep
  // the largest overlap (about v (0.7 + ratio/2) T_n) below 1% of r0 so the pair
  // never passes through itself, even when it sticks.
  const double speed = 0.01 * r0 / (1.0 + setup.ratio);  // of each particle
  const double approach_speed = 2.0 * speed;
  const double gap = approach_speed * setup.phase * setup.dt;  // touch at t = phase * dt
  SystemState state;
  const double centre = side / 2.0;
  state.position = {Vec3(centre - (r0 + gap) / 2.0, centre, centre), Vec3(centre + (r0 + gap) / 2.0, centre, centre)};
  // No force before touch, so the half-step velocities equal the initial ones.
  state.velocity = {Vec3(speed, 0, 0), Vec3(-speed, 0, 0)};
  kernel->load(state);

  CollisionMeasurement result;
  result.approach_speed = approach_speed;
  const auto max_steps = static_cast<std::uint64_t>(std::ceil(setup.max_time / setup.dt));
  auto distance = [](const SystemState& s) { return (s.position[1] - s.position[0]).norm(); };
  double previous = distance(state);
  std::optional<double> touch_time;
  for (std::uint64_t step = 1; step <= max_steps; ++step) {
    kernel->step(false);
    kernel->save(state);
    const double now = distance(state);
    const double step_start = static_cast<double>(step - 1) * setup.dt;
    // Within a step both particles drift with constant velocity, so the distance
    // is linear in time and the crossing of r0 interpolates exactly.
    if (!touch_time && now < r0) {
      touch_time = step_start + setup.dt * (previous - r0) / (previous - now);
    } else if (touch_time && now >= r0) {
      const double release = step_start + setup.dt * (r0 - previous) / (now - previous);
      result.contact_time = release - *touch_time;
      // Corrected events apply the release correction at the next kick: take
      // the rebound velocity after it (for the other schemes no force acts).
      kernel->step(false);
      kernel->save(state);
      const Vec3 separation = state.position[1] - state.position[0];
      const Vec3 normal = separation / separation.norm();
      result.restitution = (state.velocity[1] - state.velocity[0]).dot(normal) / approach_speed;
      result.steps = step;
      break;
    }
    previous = now;
    result.steps = step;
  }
  result.rebuilds = kernel->counters().rebuilds;
  return result;
}

}  // namespace shearbench
