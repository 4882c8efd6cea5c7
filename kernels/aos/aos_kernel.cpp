#include "aos/aos_kernel.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <shearbench/kernels/step_features.hpp>
#include <shearbench/physics/features.hpp>
#include <shearbench/physics/pair_geometry.hpp>

#include "common/contact_state.hpp"
#include "common/phase_clock.hpp"
#include "common/range_step.hpp"
#include "common/setup_check.hpp"

namespace shearbench {
AosKernel::AosKernel(const KernelSetup& setup)
    : ListChassis(setup, name, max_threads), law_(step_law(setup_.law, setup_.dt, setup_.scheme.update)) {
  scratch_.resize(static_cast<std::size_t>(setup_.threads));
}

void AosKernel::load(const SystemState& state) {
  common::check_loadable(state);
  const std::size_t n = state.size();
  step_ = state.step;
  size_cells(n);
  particles_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    particles_[k] = {state.position[k], state.velocity[k], state.position[k].z(), static_cast<std::uint32_t>(k)};
  }
  force_.assign(n, Vec3::Zero());
  nonaffine_displacement_.assign(n, Vec3::Zero());
  build_position_.assign(n, Vec3::Zero());
  block_samples_.resize(n);
  row_start_.clear();
  split_.by_particles(n);
  if (common::continues_list(state.continuation, name, n)) {
    load_continuation(state);
    return;
  }
  const double offset = setup_.box.offset(step_, setup_.dt);
  rebuild_serially(offset, state.contacts, step_);

  std::vector<std::uint32_t> ids(n);
  for (std::size_t k = 0; k < n; ++k) ids[k] = particles_[k].id;
  force_ = common::loaded_contact_forces(state, setup_.box, offset, common::slots_of(ids),
                                         [&](std::uint32_t k) { return particles_[k].position; });
}

void AosKernel::load_continuation(const SystemState& state) {
  // The list as the run built it: the particles at their build positions in
  // the run's storage order, which is already cell order there (the stable
  // re-sort keeps it), at the build step's offset. The old contacts are the
  // state's: the list entries' history flags then match the run's at the
  // saved step, and entries out of contact carry nothing the next step reads.
  const KernelContinuation& c = state.continuation;
  const std::size_t n = state.size();
  for (std::size_t k = 0; k < n; ++k)
    particles_[k] = {c.build_position[k], c.velocity[k], c.build_position[k].z(), c.id[k]};
  rebuild_serially(setup_.box.offset(c.build_step, setup_.dt), state.contacts, c.build_step);
  // Then the particles as they are now, slot by slot (by id, should the
  // re-sort have moved one).
  const std::vector<std::uint32_t> slot_of = common::slots_of(c.id);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t from = slot_of[particles_[k].id];
    particles_[k].position = c.position[from];
    particles_[k].velocity = c.velocity[from];
    particles_[k].build_height = c.build_height[from];
    force_[k] = c.force[from];
    nonaffine_displacement_[k] = c.nonaffine_displacement[from];
  }
}

std::vector<ContactRecord> AosKernel::current_contacts(bool sorted) const {
  std::vector<ContactRecord> contacts;
  const std::size_t n = particles_.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = row_start_[i]; p < row_start_[i + 1]; ++p) {
      const Neighbour& e = neighbours_[p];
      if (!e.in_contact) continue;
      contacts.push_back(common::contact_by_ids(particles_[i].id, particles_[e.partner].id, e.force));
    }
  }
  if (sorted) std::sort(contacts.begin(), contacts.end());
  return contacts;
}

void AosKernel::save(SystemState& state) const {
  const auto slot = [&](std::size_t k) {
    const Particle& p = particles_[k];
    return common::SavedSlot{p.id, p.position, p.velocity, force_[k], nonaffine_displacement_[k], p.build_height};
  };
  common::save_list_state(state, name, step_, build_step_, current_contacts(true), build_position_, particles_.size(),
                          slot);
}

void AosKernel::swap_spares() {
  // The arrays the move reads become the spares, whose storage it writes.
  sorted_.resize(particles_.size());
  particles_.swap(sorted_);
  cell_of_.swap(spare_cell_of_);
}

void AosKernel::move_particles(int thread) {
  // Storage order becomes cell order: the members of a cell are contiguous.
  cell_sort_.scatter(thread, spare_cell_of_.data(), [&](std::size_t k, std::uint32_t to, std::uint32_t cell) {
    particles_[to] = sorted_[k];
    cell_of_[to] = cell;
  });
}

void AosKernel::join_entries(int thread, std::size_t first_entry) {
  const common::ListRows::Rows& rows = rows_.rows(thread);
  for (std::size_t m = 0; m < rows.partner.size(); ++m) {
    const double f = rows.history[m];
    const bool in_contact = !std::isnan(f);
    neighbours_[first_entry + m] = {rows.partner[m], in_contact ? 1u : 0u, in_contact ? f : 0.0};
  }
  // The build references of the range's particles.
  const std::size_t first = range_begin(thread), last = range_end(thread);
  for (std::size_t k = first; k < last; ++k) {
    nonaffine_displacement_[k].setZero();
    particles_[k].build_height = particles_[k].position.z();
    build_position_[k] = particles_[k].position;
  }
}

void AosKernel::finish_rebuild() {
  // Pair-loop scratch for the widest sweep of rows.
  const std::size_t widest = common::widest_sweep(row_start_, kSweep);
  for (Scratch& s : scratch_) {
    if (s.candidates.size() < widest + 1) s.candidates.resize(widest + 1);
    if (s.kept_slots.size() < widest + 1) s.kept_slots.resize(widest + 1);
  }
}

double AosKernel::kick_drift_wrap(std::size_t first, std::size_t last, double offset) {
  const auto [dt, kick, shear_rate, side] = common::kick_constants(setup_);
  double max_squared = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    Particle& p = particles_[i];
    // Component by component, the same operations as the oracle's vector
    // expressions, without whole-vector reads of just-written memory.
    double* const x = p.position.data();
    double* const v = p.velocity.data();
    const double* const f = force_[i].data();
    double* const displacement = nonaffine_displacement_[i].data();
    double squared = 0.0;
    for (int d = 0; d < 3; ++d) {
      v[d] += kick * f[d];
      x[d] += dt * v[d];
      // Non-affine velocity: v minus the mean flow at the build height.
      const double affine = d == 0 ? shear_rate * p.build_height : 0.0;
      displacement[d] += dt * (v[d] - affine);
      squared += displacement[d] * displacement[d];
    }
    max_squared = std::max(max_squared, squared);
    // Inside the box wrap_into_box changes nothing; skip it there.
    if (!(x[0] >= 0.0 && x[0] < side && x[1] >= 0.0 && x[1] < side && x[2] >= 0.0 && x[2] < side)) {
      const int crossings = wrap_into_box(setup_.box, offset, p.position, p.velocity);
      // The velocity jumped by the image velocity; move the affine reference with it.
      p.build_height -= crossings * side;
    }
  }
  return max_squared;
}

template <class F>
std::uint64_t AosKernel::evaluate_range(int thread, double offset) {
  constexpr ContactModel Model = F::model;
  constexpr ContactEvents Events = F::events;
  constexpr bool Sample = F::sampled;
  const pair::StepLaw<double> law = law_;
  const LeesEdwardsBox box = setup_.box;
  const double dt = setup_.dt;
  const double r0 = setup_.law.contact_distance;
  // Pairs with r^2 at or above this cannot have r < r0 after rounding of the sqrt.
  const double r0_squared_bound = r0 * r0 * (1.0 + 1e-12);
  const std::size_t first = range_begin(thread), last = range_end(thread);
  deferred_.clear(thread);
  std::uint64_t contacts = 0;
  const Particle* const particles = particles_.data();
  Vec3* const force = force_.data();
  Neighbour* const neighbours = neighbours_.data();
  const std::uint32_t* const entry_row = entry_row_.data();
  Scratch& scratch = scratch_[static_cast<std::size_t>(thread)];
  Candidate* const candidates = scratch.candidates.data();
  std::uint32_t* const kept_slots = scratch.kept_slots.data();

  // Sweeps of kSweep rows from the top of the range down. The loops below run
  // over list entries, not rows: rows are short and of varying length, and a
  // loop per row would mispredict its exit about once per particle.
  for (std::size_t sweep_end = last; sweep_end > first;) {
    const std::size_t sweep_begin = std::max(first, (sweep_end - 1) / kSweep * kSweep);
    const std::uint32_t entries_begin = row_start_[sweep_begin], entries_end = row_start_[sweep_end];

    // Pass 1, every entry: separation into its own slot; the slot is listed as
    // kept when the pair may be in contact. The kept count advances without a
    // branch: the in/out test is unpredictable. As few stores as possible here:
    // the rest waits for pass 2, which sees the kept pairs only.
    std::uint32_t kept = 0;
    for (std::uint32_t p = entries_begin; p < entries_end; ++p) {
      Neighbour& e = neighbours[p];
      const Particle& pi = particles[entry_row[p]];
      const Particle& pj = particles[e.partner];
      const Separation sep = nearest_image<F::sheared>(box, offset, pj.position - pi.position);
      // Copied and reduced component by component: whole-vector (packet) reads
      // of these just-written temporaries would stall on store forwarding.
      const double dx = sep.vector.x(), dy = sep.vector.y(), dz = sep.vector.z();
      const std::uint32_t slot = p - entries_begin;
      Candidate& c = candidates[slot];
      c.separation.x() = dx;
      c.separation.y() = dy;
      c.separation.z() = dz;
      c.image_z = sep.image_z;
      c.r_squared = dx * dx + dy * dy + dz * dz;
      c.in_contact = e.in_contact;
      e.in_contact = 0;
      kept_slots[kept] = slot;
      // With corrected events a pair in contact last step is kept: it may have
      // been released. Bitwise |: a short-circuit would be a branch.
      const unsigned in_reach = c.r_squared < r0_squared_bound ? 1u : 0u;
      kept += in_reach | (Events == ContactEvents::corrected ? c.in_contact : 0u);
    }

    // Pass 2, the kept pairs: contact law and history. Independent iterations,
    // so the square roots and divisions of successive pairs overlap.
    for (std::uint32_t k = 0; k < kept; ++k) {
      const std::uint32_t slot = kept_slots[k];
      Candidate& c = candidates[slot];
      Neighbour& e = neighbours[entries_begin + slot];
      c.row = entry_row[entries_begin + slot];
      c.partner = e.partner;
      const double r = std::sqrt(c.r_squared);
      const bool was_in_contact = c.in_contact != 0;
      if (r >= r0 && (Events != ContactEvents::corrected || !was_in_contact)) {  // r^2 within rounding of r0^2
        c.force = 0.0;
        c.force_over_distance = 0.0;
        c.in_contact = 0;
        if constexpr (Sample) c.r_squared = r;
        continue;
      }
      const Vec3 dv =
          relative_velocity<F::sheared>(box, particles[c.row].velocity, particles[c.partner].velocity, c.image_z);
      // Through memory, component by component (see pass 1).
      Vec3& relative_velocity = c.relative_velocity;
      relative_velocity.x() = dv.x();
      relative_velocity.y() = dv.y();
      relative_velocity.z() = dv.z();
      const double approach = approach_increment(c.separation, r, relative_velocity, dt);
      if constexpr (Sample) c.r_squared = r;
      // Without corrected events a pair beyond r0 was skipped above: in contact
      // here (a constant the compiler folds).
      const bool in_contact = Events != ContactEvents::corrected || r < r0;  // else released during this step
      const pair::PairStep<double> step = pair::contact_step<Model, Events, pair::Branching::branches>(
          e.force, was_in_contact, in_contact, approach, r0 - r, r, law);
      e.force = step.history;  // read next step only where in contact now
      e.in_contact = in_contact ? 1 : 0;
      c.force = step.applied;
      c.force_over_distance = step.applied / r;
      c.in_contact = e.in_contact;
    }

    // Pass 3, net forces in the fixed order: entries from the last down, so a
    // particle gets its own entries (last first) and then those of the rows
    // below it, from the nearest down. Rows are zeroed first; a kept pair that
    // is not in contact adds an exact zero.
    for (std::size_t i = sweep_begin; i < sweep_end; ++i) force[i].setZero();
    for (std::uint32_t k = kept; k-- > 0;) {
      const Candidate& c = candidates[kept_slots[k]];
      contacts += c.in_contact;
      const Vec3 pair_force = c.force_over_distance * c.separation;  // on j; -pair_force on i
      force[c.row] -= pair_force;
      const std::uint32_t j = c.partner;
      if (j < last) {
        force[j] += pair_force;
      } else {
        // Partner owned by a higher thread: deferred (only when threads > 1).
        deferred_.defer(split_.ranges(), thread, j, pair_force.x(), pair_force.y(), pair_force.z());
      }
      if constexpr (Sample) {
        // Pairs out of contact add nothing, except a release correction.
        if (c.force != 0.0) add_contact_sample(block_samples_.of_slot(c.row), c.separation, c.r_squared, c.force);
      }
    }
    sweep_end = sweep_begin;
  }
  return contacts;
}

void AosKernel::apply_deferred(int thread) {
  deferred_.apply(thread, [this](const common::DeferredForces::Force& d) {
    Vec3& f = force_[d.particle];
    f.x() += d.x;
    f.y() += d.y;
    f.z() += d.z;
  });
}

void AosKernel::sample_particles(int thread) {
  const double half_kick = 0.5 * setup_.dt * (1.0 / setup_.mass);
  const std::size_t first = range_begin(thread), last = range_end(thread);
  for (std::size_t i = first; i < last; ++i) {
    const Particle& p = particles_[i];
    const Vec3 v_now = p.velocity + half_kick * force_[i];
    add_particle_sample(block_samples_.of_slot(i), setup_.box, setup_.mass, p.position, v_now);
  }
}

// The kernel's part of common::step_owner_ranges (range_step.hpp) at one
// step's offset.
template <class F>
struct AosKernel::RangeStep {
  AosKernel& kernel;
  double offset;
  std::uint64_t next_step;

  double kick_range(int thread) {
    return kernel.kick_drift_wrap(kernel.range_begin(thread), kernel.range_end(thread), offset);
  }
  bool list_may_be_stale(double largest) { return kernel.list_may_be_stale(largest, next_step); }
  void rebuild_serially() { kernel.rebuild_serially(offset, next_step); }
  void rebuild_part(int part, int thread) { kernel.rebuild_part(part, thread, offset, next_step); }
  std::uint64_t evaluate_range(int thread) { return kernel.evaluate_range<F>(thread, offset); }
  void apply_deferred(int thread) { kernel.apply_deferred(thread); }
  void sample_particles(int thread) { kernel.sample_particles(thread); }
};

template <class F>
StepSample AosKernel::step_with() {
  const std::uint64_t next_step = step_ + 1;
  RangeStep<F> range_step{*this, setup_.box.offset(next_step, setup_.dt), next_step};
  return step_ranges<F::sampled>(range_step, next_step);
}

template <class F>
void AosKernel::forces_with() {
  RangeStep<F> range_step{*this, setup_.box.offset(step_, setup_.dt), step_};
  counters_.contact_updates += common::forces_owner_ranges(setup_.threads, range_results_, range_step);
}

void AosKernel::evaluate_forces() {
  with_step_features(setup_, false, [&]<class F>() { forces_with<F>(); });
}

StepSample AosKernel::step(bool sample) {
  return with_step_features(setup_, sample, [&]<class F>() { return step_with<F>(); });
}

}  // namespace shearbench
