#include "oracle/oracle_kernel.hpp"

#include <algorithm>
#include <stdexcept>

#include <shearbench/kernels/step_features.hpp>
#include <shearbench/physics/features.hpp>
#include <shearbench/physics/list_staleness.hpp>
#include <shearbench/physics/pair_geometry.hpp>

#include "common/phase_clock.hpp"

namespace shearbench {

OracleKernel::OracleKernel(const KernelSetup& setup)
    : setup_(setup), law_(step_law(setup.law, setup.dt, setup.scheme.update)) {}

void OracleKernel::load(const SystemState& state) {
  const std::size_t n = state.size();
  if (state.velocity.size() != n) throw std::invalid_argument("state has mismatched position and velocity arrays");
  step_ = state.step;
  position_ = state.position;
  velocity_ = state.velocity;
  history_.clear();
  force_.assign(n, Vec3::Zero());
  const double offset = setup_.box.offset(step_, setup_.dt);
  for (const ContactRecord& c : state.contacts) {
    if (c.i >= c.j || c.j >= n) throw std::invalid_argument("state has a contact with invalid particle ids");
    history_.emplace(PairKey{c.i, c.j}, c.force);
    const Separation sep = minimum_image(setup_.box, offset, position_[c.j] - position_[c.i]);
    const Vec3 normal = sep.vector.normalized();
    force_[c.i] -= c.force * normal;
    force_[c.j] += c.force * normal;
  }
  rebuild_neighbours(offset);
  // The net force as the run summed it, event corrections included: the
  // contacts give it only without them. The contacts are evaluated in (i, j)
  // order whatever the list's age, so nothing else of the list matters.
  const KernelContinuation& c = state.continuation;
  if (c.kernel == name && c.force.size() == n) force_ = c.force;
}

void OracleKernel::save(SystemState& state) const {
  state.step = step_;
  state.position = position_;
  state.velocity = velocity_;
  state.continuation = {};
  state.continuation.kernel = name;
  state.continuation.force = force_;  // by id: the oracle's storage order
  state.contacts.clear();
  state.contacts.reserve(history_.size());
  for (const auto& [key, force] : history_) state.contacts.push_back({key.first, key.second, force});
}

void OracleKernel::rebuild_neighbours(double offset) {
  const double cutoff = setup_.law.contact_distance + setup_.skin;
  const auto n = static_cast<std::uint32_t>(position_.size());
  neighbours_.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const Separation sep = minimum_image(setup_.box, offset, position_[j] - position_[i]);
      if (sep.vector.squaredNorm() < cutoff * cutoff) neighbours_.emplace_back(i, j);
    }
  }
  nonaffine_displacement_.assign(n, Vec3::Zero());
  build_height_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) build_height_[i] = position_[i].z();
  build_step_ = step_;
  ++counters_.rebuilds;
}

bool OracleKernel::neighbours_may_be_stale() const {
  double max_squared = 0.0;
  for (const Vec3& d : nonaffine_displacement_) max_squared = std::max(max_squared, d.squaredNorm());
  return neighbour_list_may_be_stale_after(max_squared, step_ - build_step_, setup_.dt, setup_.box.shear_rate,
                                           setup_.law.contact_distance, setup_.skin);
}

template <class Features>
void OracleKernel::evaluate_contacts(double offset, StepSample* sample) {
  constexpr ContactEvents Events = Features::events;
  const double r0 = setup_.law.contact_distance;
  const pair::StepLaw<double> law = law_;
  std::map<PairKey, double> next_history;
  std::fill(force_.begin(), force_.end(), Vec3::Zero());
  for (const PairKey& key : neighbours_) {
    const auto [i, j] = key;
    const Separation sep = nearest_image<Features::sheared>(setup_.box, offset, position_[j] - position_[i]);
    const double r = sep.vector.norm();
    const auto previous = history_.find(key);
    const bool known = previous != history_.end();
    if (r >= r0 && (Events != ContactEvents::corrected || !known)) continue;
    const Vec3 dv = relative_velocity<Features::sheared>(setup_.box, velocity_[i], velocity_[j], sep.image_z);
    const double approach = approach_increment(sep.vector, r, dv, setup_.dt);
    const Vec3 normal = sep.vector / r;
    // Without corrected events a pair beyond r0 was skipped above: in contact
    // here (a constant the compiler folds).
    const bool in_contact = Events != ContactEvents::corrected || r < r0;  // else released during this step
    const pair::PairStep<double> step = pair::contact_step<Features::model, Events, pair::Branching::branches>(
        known ? previous->second : 0.0, known, in_contact, approach, r0 - r, r, law);
    if (in_contact) next_history.emplace_hint(next_history.end(), key, step.history);
    const double applied = step.applied;
    force_[i] -= applied * normal;
    force_[j] += applied * normal;
    if constexpr (Features::sampled) add_contact_sample(*sample, sep.vector, r, applied);
  }
  counters_.contact_updates += next_history.size();
  history_ = std::move(next_history);
}

void OracleKernel::evaluate_contacts(double offset, StepSample* sample) {
  with_step_features(setup_, sample != nullptr, [&]<class F>() { evaluate_contacts<F>(offset, sample); });
}

void OracleKernel::evaluate_forces() { evaluate_contacts(setup_.box.offset(step_, setup_.dt), nullptr); }

StepSample OracleKernel::step(bool sample) {
  const double dt = setup_.dt;
  const double inv_mass = 1.0 / setup_.mass;
  const std::size_t n = position_.size();
  // Clock reads with setup_.time_phases: 3, plus 1 on a rebuild and 1 on a sampled step.
  common::PhaseClock clock(setup_.time_phases);

  // Kick with the forces at t, drift with the new half-step velocity.
  for (std::size_t i = 0; i < n; ++i) {
    velocity_[i] += (dt * inv_mass) * force_[i];
    position_[i] += dt * velocity_[i];
    Vec3 affine_velocity = Vec3::Zero();
    affine_velocity.x() = setup_.box.shear_rate * build_height_[i];
    nonaffine_displacement_[i] += dt * (velocity_[i] - affine_velocity);
  }
  ++step_;
  ++counters_.steps;
  const double offset = setup_.box.offset(step_, dt);
  for (std::size_t i = 0; i < n; ++i) {
    const int crossings = wrap_into_box(setup_.box, offset, position_[i], velocity_[i]);
    // The velocity jumped by the image velocity; move the affine reference with it.
    build_height_[i] -= crossings * setup_.box.side;
  }
  const bool stale = neighbours_may_be_stale();
  clock.lap(&KernelPhaseTimes::integration);
  if (stale) {
    rebuild_neighbours(offset);
    clock.lap(&KernelPhaseTimes::rebuild);
  }

  StepSample result;
  if (sample) {
    result.profile_velocity_sum.assign(setup_.profile_bins, 0.0);
    result.profile_count.assign(setup_.profile_bins, 0.0);
  }
  evaluate_contacts(offset, sample ? &result : nullptr);
  clock.lap(&KernelPhaseTimes::pair_loop);  // with the net forces and the contact virial, summed as it goes
  result.contacts = history_.size();
  if (sample) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 v_now = velocity_[i] + (0.5 * dt * inv_mass) * force_[i];
      add_particle_sample(result, setup_.box, setup_.mass, position_[i], v_now);
    }
    clock.lap(&KernelPhaseTimes::sampling);
  }
  phase_times_ += clock.times();
  return result;
}

}  // namespace shearbench
