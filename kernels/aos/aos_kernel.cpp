#include "aos/aos_kernel.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <shearbench/kernels/step_features.hpp>
#include <shearbench/physics/features.hpp>
#include <shearbench/physics/list_staleness.hpp>
#include <shearbench/physics/pair_geometry.hpp>

namespace shearbench {
namespace {

const KernelSetup& checked(const KernelSetup& setup) {
  if (setup.threads < 1 || setup.threads > AosKernel::max_threads) {
    throw std::invalid_argument("threads = " + std::to_string(setup.threads) +
                                " is out of range for kernel 'aos': it must be between 1 and " +
                                std::to_string(AosKernel::max_threads));
  }
  if (!(setup.skin >= 0.0)) {
    throw std::invalid_argument("skin = " + std::to_string(setup.skin) + " is out of range: it must be >= 0");
  }
  return setup;
}

void reset_sample(StepSample& s, std::size_t bins) {
  s.contact_virial.setZero();
  s.kinetic.setZero();
  s.profile_velocity_sum.assign(bins, 0.0);
  s.profile_count.assign(bins, 0.0);
  s.contacts = 0;
}

}  // namespace

AosKernel::AosKernel(const KernelSetup& setup, AosOptions options)
    : setup_(checked(setup)),
      options_(options),
      coefficients_(setup_),
      cells_(setup.box, setup.law.contact_distance + setup.skin, 0) {
  const auto t = static_cast<std::size_t>(setup_.threads);
  deferred_.resize(t * t);
  scratch_.resize(t);
  range_first_.assign(t + 1, 0);
  thread_max_displacement_.assign(t, 0.0);
  thread_contacts_.assign(t, 0);
}

void AosKernel::split_ranges() {
  // Whole blocks per thread, so that every sampling block has one owner, and
  // about equal work: a list entry costs about twice a particle's kick and drift.
  // Any split gives the same results (see the header); only the speed differs.
  const std::size_t n = particles_.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  auto cost_before = [&](std::size_t block) {
    const std::size_t i = std::min(block * kBlock, n);
    return static_cast<double>(row_start_.empty() ? 0 : row_start_[i]) + 0.5 * static_cast<double>(i);
  };
  const double total = cost_before(blocks);
  std::fill(range_first_.begin(), range_first_.end(), n);
  range_first_[0] = 0;
  std::size_t block = 0;
  for (int t = 1; t < setup_.threads; ++t) {
    const double target = total * t / setup_.threads;
    while (block < blocks && cost_before(block + 1) <= target) ++block;
    // The nearer of the two block boundaries around the target.
    if (block < blocks && target - cost_before(block) > cost_before(block + 1) - target) ++block;
    range_first_[static_cast<std::size_t>(t)] = std::min(block * kBlock, n);
  }
}

void AosKernel::load(const SystemState& state) {
  const std::size_t n = state.size();
  if (state.velocity.size() != n) throw std::invalid_argument("state has mismatched position and velocity arrays");
  if (n >= std::size_t{0xffffffff}) throw std::invalid_argument("state has too many particles for 32-bit ids");
  for (const ContactRecord& c : state.contacts) {
    if (c.i >= c.j || c.j >= n) throw std::invalid_argument("state has a contact with invalid particle ids");
  }
  step_ = state.step;
  // Cells for this many particles (a dilute box gets wider cells).
  cells_ = common::LeesEdwardsCells(setup_.box, setup_.law.contact_distance + setup_.skin, n);
  particles_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    particles_[k] = {state.position[k], state.velocity[k], state.position[k].z(), static_cast<std::uint32_t>(k)};
  }
  force_.assign(n, Vec3::Zero());
  nonaffine_displacement_.assign(n, Vec3::Zero());
  build_position_.assign(n, Vec3::Zero());
  block_samples_.resize((n + kBlock - 1) / kBlock);
  row_start_.clear();
  split_ranges();
  const KernelContinuation& saved = state.continuation;
  if (continues_from(saved, name, n) && saved.build_height.size() == n && saved.nonaffine_displacement.size() == n) {
    load_continuation(state);
    return;
  }
  const double offset = setup_.box.offset(step_, setup_.dt);
  rebuild_serially(offset, state.contacts, step_);

  // The net force at the loaded time, summed over the given contacts in their
  // order, as the oracle does.
  std::vector<std::uint32_t> storage_of(n);
  for (std::size_t k = 0; k < n; ++k) storage_of[particles_[k].id] = static_cast<std::uint32_t>(k);
  for (const ContactRecord& c : state.contacts) {
    const std::uint32_t i = storage_of[c.i], j = storage_of[c.j];
    const Separation sep = minimum_image(setup_.box, offset, particles_[j].position - particles_[i].position);
    const Vec3 normal = sep.vector.normalized();
    force_[i] -= c.force * normal;
    force_[j] += c.force * normal;
  }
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
  std::vector<std::uint32_t> slot_of(n);
  for (std::size_t k = 0; k < n; ++k) slot_of[c.id[k]] = static_cast<std::uint32_t>(k);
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
      const std::uint32_t a = particles_[i].id, b = particles_[e.partner].id;
      contacts.push_back({std::min(a, b), std::max(a, b), e.force});
    }
  }
  if (sorted) std::sort(contacts.begin(), contacts.end());
  return contacts;
}

void AosKernel::save(SystemState& state) const {
  const std::size_t n = particles_.size();
  state.step = step_;
  state.position.resize(n);
  state.velocity.resize(n);
  for (const Particle& p : particles_) {
    state.position[p.id] = p.position;
    state.velocity[p.id] = p.velocity;
  }
  state.contacts = current_contacts(true);
  KernelContinuation& c = state.continuation;
  c.kernel = name;
  c.build_step = build_step_;
  c.id.resize(n);
  c.position.resize(n);
  c.velocity.resize(n);
  c.build_height.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    c.id[k] = particles_[k].id;
    c.position[k] = particles_[k].position;
    c.velocity[k] = particles_[k].velocity;
    c.build_height[k] = particles_[k].build_height;
  }
  c.force = force_;
  c.build_position = build_position_;
  c.nonaffine_displacement = nonaffine_displacement_;
}

void AosKernel::begin_rebuild(const std::vector<ContactRecord>& history) {
  const std::size_t n = particles_.size();
  history_.assign(n, history);
  const std::uint32_t cell_count = cells_.cell_count();
  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) cell_of_[k] = cells_.cell_of(particles_[k].position);
  cell_start_.assign(cell_count + 1, 0);
  for (std::uint32_t c : cell_of_) ++cell_start_[c + 1];
  for (std::uint32_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
  // Counting sort by cell; stable, so the members of a cell stay in storage order.
  cell_members_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) cell_members_[fill[cell_of_[k]]++] = static_cast<std::uint32_t>(k);
  }
  if (options_.sort_at_rebuild) {
    // Storage order becomes cell order: the members of a cell are contiguous.
    sorted_.resize(n);
    for (std::size_t k = 0; k < n; ++k) sorted_[k] = particles_[cell_members_[k]];
    particles_.swap(sorted_);
    for (std::uint32_t c = 0; c < cell_count; ++c) {
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        cell_of_[k] = c;
        cell_members_[k] = k;
      }
    }
  }
}

void AosKernel::build_rows(int thread, double offset) {
  Scratch& scratch = scratch_[static_cast<std::size_t>(thread)];
  const std::size_t first = range_begin(thread), last = range_end(thread);
  scratch.rows.clear();
  scratch.row_length.assign(last - first, 0);
  const double cutoff = setup_.law.contact_distance + setup_.skin;
  const double cutoff_squared = cutoff * cutoff;
  std::vector<std::uint32_t> candidates;
  std::vector<std::uint32_t> row;
  std::uint32_t candidates_of = cells_.cell_count();  // none yet
  for (std::size_t i = first; i < last; ++i) {
    if (cell_of_[i] != candidates_of) {
      candidates_of = cell_of_[i];
      cells_.candidate_cells(candidates_of, offset, candidates);
      std::size_t members = 0;
      for (std::uint32_t c : candidates) members += cell_start_[c + 1] - cell_start_[c];
      row.resize(members);
    }
    const Vec3& xi = particles_[i].position;
    std::uint32_t found = 0;
    for (std::uint32_t c : candidates) {
      // The members of a cell are in ascending storage order: skip those up to i.
      std::uint32_t k = cell_start_[c];
      const std::uint32_t end = cell_start_[c + 1];
      while (k < end && cell_members_[k] <= i) ++k;
      for (; k < end; ++k) {
        const std::uint32_t j = cell_members_[k];
        const Separation sep = minimum_image(setup_.box, offset, particles_[j].position - xi);
        const Vec3& d = sep.vector;  // reduced by components: see evaluate_range
        row[found] = j;
        found += d.x() * d.x() + d.y() * d.y() + d.z() * d.z() < cutoff_squared ? 1u : 0u;
      }
    }
    const std::uint32_t id_i = particles_[i].id;
    for (std::uint32_t m = 0; m < found; ++m) {
      const std::uint32_t j = row[m];
      const std::uint32_t id_j = particles_[j].id;
      const double* force = history_.find(std::min(id_i, id_j), std::max(id_i, id_j));
      scratch.rows.push_back({j, force ? 1u : 0u, force ? *force : 0.0});
    }
    scratch.row_length[i - first] = found;
  }
}

void AosKernel::finish_rebuild(std::uint64_t step) {
  const std::size_t n = particles_.size();
  row_start_.resize(n + 1);
  row_start_[0] = 0;
  std::size_t entries = 0;
  for (int t = 0; t < setup_.threads; ++t) entries += scratch_[static_cast<std::size_t>(t)].rows.size();
  neighbours_.resize(entries);
  entry_row_.resize(entries);
  std::size_t at = 0;
  for (int t = 0; t < setup_.threads; ++t) {
    const Scratch& s = scratch_[static_cast<std::size_t>(t)];
    std::copy(s.rows.begin(), s.rows.end(), neighbours_.begin() + static_cast<std::ptrdiff_t>(at));
    at += s.rows.size();
    const std::size_t first = range_begin(t);
    for (std::size_t r = 0; r < s.row_length.size(); ++r) {
      const std::size_t i = first + r;
      row_start_[i + 1] = row_start_[i] + s.row_length[r];
      std::fill(entry_row_.begin() + row_start_[i], entry_row_.begin() + row_start_[i + 1],
                static_cast<std::uint32_t>(i));
    }
  }
  // Pair-loop scratch for the widest sweep of rows.
  std::size_t widest = 0;
  for (std::size_t begin = 0; begin < n; begin += kSweep) {
    const std::size_t end = std::min(n, begin + kSweep);
    widest = std::max<std::size_t>(widest, row_start_[end] - row_start_[begin]);
  }
  for (Scratch& s : scratch_) {
    if (s.candidates.size() < widest + 1) s.candidates.resize(widest + 1);
    if (s.kept_slots.size() < widest + 1) s.kept_slots.resize(widest + 1);
  }
  for (std::size_t k = 0; k < n; ++k) {
    nonaffine_displacement_[k].setZero();
    particles_[k].build_height = particles_[k].position.z();
    build_position_[k] = particles_[k].position;
  }
  split_ranges();
  build_step_ = step;
  ++counters_.rebuilds;
}

void AosKernel::rebuild_serially(double offset, const std::vector<ContactRecord>& history, std::uint64_t step) {
  begin_rebuild(history);
  for (int t = 0; t < setup_.threads; ++t) build_rows(t, offset);
  finish_rebuild(step);
}

bool AosKernel::list_may_be_stale(double max_displacement_squared, std::uint64_t step) const {
  return neighbour_list_may_be_stale_after(max_displacement_squared, step - build_step_, setup_.dt,
                                           setup_.box.shear_rate, setup_.law.contact_distance, setup_.skin);
}

double AosKernel::kick_drift_wrap(std::size_t first, std::size_t last, double offset) {
  const double dt = setup_.dt;
  const double kick = dt * (1.0 / setup_.mass);
  const double shear_rate = setup_.box.shear_rate;
  const double side = setup_.box.side;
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
  const ContactUpdate<Model> update = coefficients_.of<Model>();
  const LeesEdwardsBox box = setup_.box;
  const double dt = setup_.dt;
  const double r0 = setup_.law.contact_distance;
  // Pairs with r^2 at or above this cannot have r < r0 after rounding of the sqrt.
  const double r0_squared_bound = r0 * r0 * (1.0 + 1e-12);
  const std::size_t first = range_begin(thread), last = range_end(thread);
  const auto threads = static_cast<std::size_t>(setup_.threads);
  for (std::size_t owner = static_cast<std::size_t>(thread) + 1; owner < threads; ++owner) {
    deferred_[static_cast<std::size_t>(thread) * threads + owner].clear();
  }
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
      if constexpr (Model == ContactModel::series && Events == ContactEvents::corrected) {
        if (r >= r0) {  // released during this step
          c.force = update.release_correction(e.force, approach, r, r0);
          c.force_over_distance = c.force / r;
          c.in_contact = 0;
          continue;
        }
      }
      const bool new_contact = !was_in_contact;
      double f;
      if constexpr (Model == ContactModel::series) {
        f = update.template advance<Events>(new_contact ? 0.0 : e.force, approach, r0 - r, new_contact);
      } else {
        f = update(0.0, approach, r0 - r, new_contact);
      }
      e.force = f;
      e.in_contact = 1;
      c.force = f;
      if constexpr (Model == ContactModel::series && Events == ContactEvents::corrected) {
        if (new_contact) c.force += update.start_correction(approach, r0 - r);
      }
      c.force_over_distance = c.force / r;
      c.in_contact = 1;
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
        std::size_t owner = static_cast<std::size_t>(thread) + 1;
        while (j >= range_end(static_cast<int>(owner))) ++owner;
        deferred_[static_cast<std::size_t>(thread) * threads + owner].push_back({j, pair_force});
      }
      if constexpr (Sample) {
        // Pairs out of contact add nothing, except a release correction.
        if (c.force != 0.0) add_contact_sample(block_samples_[c.row / kBlock], c.separation, c.r_squared, c.force);
      }
    }
    sweep_end = sweep_begin;
  }
  return contacts;
}

void AosKernel::apply_deferred(int thread) {
  const auto threads = static_cast<std::size_t>(setup_.threads);
  const auto owner = static_cast<std::size_t>(thread);
  // The nearest lower range holds the higher rows: its contributions come first.
  for (std::size_t source = owner; source-- > 0;) {
    for (const DeferredForce& d : deferred_[source * threads + owner]) force_[d.particle] += d.force;
  }
}

void AosKernel::sample_particles(int thread) {
  const double half_kick = 0.5 * setup_.dt * (1.0 / setup_.mass);
  const std::size_t first = range_begin(thread), last = range_end(thread);
  for (std::size_t i = first; i < last; ++i) {
    const Particle& p = particles_[i];
    const Vec3 v_now = p.velocity + half_kick * force_[i];
    add_particle_sample(block_samples_[i / kBlock], setup_.box, setup_.mass, p.position, v_now);
  }
}

template <class F>
StepSample AosKernel::step_with() {
  constexpr bool Sample = F::sampled;
  const std::size_t n = particles_.size();
  const std::uint64_t next_step = step_ + 1;
  const double offset = setup_.box.offset(next_step, setup_.dt);
  if constexpr (Sample) {
    for (StepSample& s : block_samples_) reset_sample(s, setup_.profile_bins);
  }

  std::uint64_t contacts = 0;
  if (setup_.threads == 1) {
    if (list_may_be_stale(kick_drift_wrap(0, n, offset), next_step)) {
      rebuild_serially(offset, current_contacts(false), next_step);
    }
    contacts = evaluate_range<F>(0, offset);
    if constexpr (Sample) sample_particles(0);
  } else {
    std::vector<ContactRecord> history;
#pragma omp parallel num_threads(setup_.threads)
    {
      const int thread = omp_get_thread_num();
      thread_max_displacement_[static_cast<std::size_t>(thread)] =
          kick_drift_wrap(range_begin(thread), range_end(thread), offset);
#pragma omp barrier
      double max_squared = 0.0;
      for (const double d : thread_max_displacement_) max_squared = std::max(max_squared, d);
      // Every thread reaches the same decision from the same numbers.
      if (list_may_be_stale(max_squared, next_step)) {
#pragma omp single
        {
          history = current_contacts(false);
          begin_rebuild(history);
        }  // implicit barrier
        build_rows(thread, offset);
#pragma omp barrier
#pragma omp single
        finish_rebuild(next_step);
      }
      thread_contacts_[static_cast<std::size_t>(thread)] = evaluate_range<F>(thread, offset);
#pragma omp barrier
      apply_deferred(thread);
      // A thread's own particles are final once its deferred forces are in.
      if constexpr (Sample) sample_particles(thread);
    }
    for (const std::uint64_t c : thread_contacts_) contacts += c;
  }
  step_ = next_step;
  ++counters_.steps;
  counters_.contact_updates += contacts;

  StepSample result;
  if constexpr (Sample) {
    reset_sample(result, setup_.profile_bins);
    // Block order, whatever the thread count.
    for (const StepSample& s : block_samples_) {
      result.contact_virial += s.contact_virial;
      result.kinetic += s.kinetic;
      for (std::size_t b = 0; b < setup_.profile_bins; ++b) {
        result.profile_velocity_sum[b] += s.profile_velocity_sum[b];
        result.profile_count[b] += s.profile_count[b];
      }
    }
  }
  result.contacts = contacts;
  return result;
}

// The pair loop and the deferred forces of step_with, at the current offset:
// the same sums in the same order, so the net forces equal a step's bitwise.
template <class F>
void AosKernel::forces_with() {
  const double offset = setup_.box.offset(step_, setup_.dt);
  std::uint64_t contacts = 0;
  if (setup_.threads == 1) {
    contacts = evaluate_range<F>(0, offset);
  } else {
#pragma omp parallel num_threads(setup_.threads)
    {
      const int thread = omp_get_thread_num();
      thread_contacts_[static_cast<std::size_t>(thread)] = evaluate_range<F>(thread, offset);
#pragma omp barrier
      apply_deferred(thread);
    }
    for (const std::uint64_t c : thread_contacts_) contacts += c;
  }
  counters_.contact_updates += contacts;
}

void AosKernel::evaluate_forces() {
  with_step_features(setup_, false, [&]<class F>() { forces_with<F>(); });
}

StepSample AosKernel::step(bool sample) {
  return with_step_features(setup_, sample, [&]<class F>() { return step_with<F>(); });
}

}  // namespace shearbench
