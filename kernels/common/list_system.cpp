#include "common/list_system.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/contact_state.hpp"
#include "common/setup_check.hpp"

namespace shearbench::common {
namespace {}  // namespace

void SweepScratch::reserve(std::size_t entries) {
  const std::size_t n = entries + kPadding;
  if (dx.size() >= n) return;
  for (AlignedVector<double>* a : {&pair_force_x, &pair_force_y, &pair_force_z, &separation_x, &separation_y,
                                   &separation_z, &dx, &dy, &dz, &r_squared, &image_z}) {
    a->assign(n, 0.0);
  }
  for (AlignedVector<std::uint32_t>* a : {&kept, &row, &partner}) a->assign(n, 0);
}

ListSystem::ListSystem(const KernelSetup& setup, std::string_view kernel_name, int max_threads)
    : ListChassis(setup, kernel_name, max_threads), kernel_name_(kernel_name), run_constants_(run_constants(setup_)) {
  const auto t = static_cast<std::size_t>(setup_.threads);
  sweep_scratch_.resize(t);
}

PairConstants ListSystem::run_constants(const KernelSetup& setup) {
  PairConstants k;
  k.side = setup.box.side;
  k.inverse_side = 1.0 / setup.box.side;
  k.image_velocity = setup.box.image_velocity();
  k.dt = setup.dt;
  const double r0 = setup.law.contact_distance;
  k.contact_squared_bound = r0 * r0 * (1.0 + 1e-12);
  k.contact_squared_sure = r0 * r0 * (1.0 - 1e-12);
  k.law = step_law(setup.law, setup.dt, setup.scheme.update);
  return k;
}

void ListSystem::load(const SystemState& state) {
  check_loadable(state);
  const std::size_t n = state.size();
  step_ = state.step;
  size_cells(n);
  for (AlignedVector<double>* a :
       {&x_, &y_, &z_, &vx_, &vy_, &vz_, &fx_, &fy_, &fz_, &dx_, &dy_, &dz_, &build_height_}) {
    a->assign(n, 0.0);
  }
  id_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    x_[k] = state.position[k].x();
    y_[k] = state.position[k].y();
    z_[k] = state.position[k].z();
    vx_[k] = state.velocity[k].x();
    vy_[k] = state.velocity[k].y();
    vz_[k] = state.velocity[k].z();
    id_[k] = static_cast<std::uint32_t>(k);
  }
  build_position_.assign(n, Vec3::Zero());
  block_samples_.resize(n);
  split_.by_particles(n);
  if (continues_list(state.continuation, kernel_name_, n)) {
    load_continuation(state);
    return;
  }
  const double offset = setup_.box.offset(step_, setup_.dt);
  rebuild_serially(offset, state.contacts, step_);

  const std::vector<Vec3> force = loaded_contact_forces(state, setup_.box, offset, slots_of(id_),
                                                        [&](std::uint32_t k) { return Vec3(x_[k], y_[k], z_[k]); });
  for (std::size_t k = 0; k < n; ++k) {
    fx_[k] = force[k].x();
    fy_[k] = force[k].y();
    fz_[k] = force[k].z();
  }
}

void ListSystem::load_continuation(const SystemState& state) {
  // The list as the run built it: the particles at their build positions in
  // the run's storage order, which is already cell order there (the stable
  // re-sort keeps it), at the build step's offset. The old contacts are the
  // state's: the list's history then matches the run's at the saved step
  // (every entry is written at every step: f or NaN).
  const KernelContinuation& c = state.continuation;
  const std::size_t n = state.size();
  for (std::size_t k = 0; k < n; ++k) {
    x_[k] = c.build_position[k].x();
    y_[k] = c.build_position[k].y();
    z_[k] = c.build_position[k].z();
    id_[k] = c.id[k];
  }
  rebuild_serially(setup_.box.offset(c.build_step, setup_.dt), state.contacts, c.build_step);
  // Then the particles as they are now, slot by slot (by id, should the
  // re-sort have moved one).
  const std::vector<std::uint32_t> slot_of = slots_of(c.id);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t from = slot_of[id_[k]];
    x_[k] = c.position[from].x();
    y_[k] = c.position[from].y();
    z_[k] = c.position[from].z();
    vx_[k] = c.velocity[from].x();
    vy_[k] = c.velocity[from].y();
    vz_[k] = c.velocity[from].z();
    fx_[k] = c.force[from].x();
    fy_[k] = c.force[from].y();
    fz_[k] = c.force[from].z();
    dx_[k] = c.nonaffine_displacement[from].x();
    dy_[k] = c.nonaffine_displacement[from].y();
    dz_[k] = c.nonaffine_displacement[from].z();
    build_height_[k] = c.build_height[from];
  }
}

std::vector<ContactRecord> ListSystem::current_contacts(bool sorted) const {
  std::vector<ContactRecord> contacts;
  const std::size_t entries = history_.size();
  for (std::size_t e = 0; e < entries; ++e) {
    const double f = history_[e];
    if (std::isnan(f)) continue;
    contacts.push_back(contact_by_ids(id_[entry_row_[e]], id_[partner_[e]], f));
  }
  if (sorted) std::sort(contacts.begin(), contacts.end());
  return contacts;
}

void ListSystem::save(SystemState& state) const {
  const auto slot = [&](std::size_t k) {
    return SavedSlot{id_[k],
                     Vec3(x_[k], y_[k], z_[k]),
                     Vec3(vx_[k], vy_[k], vz_[k]),
                     Vec3(fx_[k], fy_[k], fz_[k]),
                     Vec3(dx_[k], dy_[k], dz_[k]),
                     build_height_[k]};
  };
  save_list_state(state, kernel_name_, step_, build_step_, current_contacts(true), build_position_, size(), slot);
}

void ListSystem::swap_spares() {
  // The arrays the move reads become the spares, whose storage it writes.
  const std::size_t n = size();
  const std::array<AlignedVector<double>*, 6> arrays = {&x_, &y_, &z_, &vx_, &vy_, &vz_};
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    spare_[a].resize(n);
    arrays[a]->swap(spare_[a]);
  }
  spare_id_.resize(n);
  id_.swap(spare_id_);
  cell_of_.swap(spare_cell_of_);
}

void ListSystem::move_particles(int thread) {
  // Storage order becomes cell order, so the members of a cell are one
  // contiguous, ascending storage range. The net forces are consumed by the
  // kick before any rebuild and recomputed after it; they need no re-ordering.
  const double* const x = spare_[0].data();
  const double* const y = spare_[1].data();
  const double* const z = spare_[2].data();
  const double* const vx = spare_[3].data();
  const double* const vy = spare_[4].data();
  const double* const vz = spare_[5].data();
  const std::uint32_t* const id = spare_id_.data();
  cell_sort_.scatter(thread, spare_cell_of_.data(), [&](std::size_t k, std::uint32_t to, std::uint32_t cell) {
    x_[to] = x[k];
    y_[to] = y[k];
    z_[to] = z[k];
    vx_[to] = vx[k];
    vy_[to] = vy[k];
    vz_[to] = vz[k];
    id_[to] = id[k];
    cell_of_[to] = cell;
  });
}

void ListSystem::resize_entries(std::size_t entries) {
  partner_.resize(entries);
  history_.resize(entries);
}

void ListSystem::join_entries(int thread, std::size_t first_entry) {
  const ListRows::Rows& s = rows_.rows(thread);
  std::copy(s.partner.begin(), s.partner.end(), partner_.begin() + static_cast<std::ptrdiff_t>(first_entry));
  std::copy(s.history.begin(), s.history.end(), history_.begin() + static_cast<std::ptrdiff_t>(first_entry));
  // The build references of the range's particles.
  const std::size_t first = range_begin(thread), last = range_end(thread);
  std::fill(dx_.begin() + first, dx_.begin() + last, 0.0);
  std::fill(dy_.begin() + first, dy_.begin() + last, 0.0);
  std::fill(dz_.begin() + first, dz_.begin() + last, 0.0);
  std::copy(z_.begin() + first, z_.begin() + last, build_height_.begin() + first);
  for (std::size_t k = first; k < last; ++k) build_position_[k] = Vec3(x_[k], y_[k], z_[k]);
}

void ListSystem::finish_rebuild() {
  // Pair-loop scratch for the widest sweep of rows.
  const std::size_t widest = widest_sweep(row_start_, kSweep);
  for (SweepScratch& s : sweep_scratch_) s.reserve(widest);
}

double ListSystem::kick_drift_wrap(std::size_t first, std::size_t last, double offset) {
  const auto [dt, kick, shear_rate, side] = kick_constants(setup_);
  double* __restrict x = x_.data();
  double* __restrict y = y_.data();
  double* __restrict z = z_.data();
  double* __restrict vx = vx_.data();
  double* __restrict vy = vy_.data();
  double* __restrict vz = vz_.data();
  const double* __restrict fx = fx_.data();
  const double* __restrict fy = fy_.data();
  const double* __restrict fz = fz_.data();
  double* __restrict dx = dx_.data();
  double* __restrict dy = dy_.data();
  double* __restrict dz = dz_.data();
  const double* __restrict height = build_height_.data();
  // The largest squared displacement as the largest bit pattern: for doubles
  // >= +0 the order of the patterns is the order of the values, and an integer
  // max reduction vectorises where a floating-point one (without
  // -ffinite-math-only) does not.
  std::uint64_t max_bits = 0;
  // In chunks, so that the scalar wrap check runs only over the few chunks in
  // which a particle has left the box.
  constexpr std::size_t kChunk = 128;
  for (std::size_t chunk = first; chunk < last; chunk += kChunk) {
    const std::size_t chunk_end = std::min(last, chunk + kChunk);
    std::uint32_t outside = 0;
    // ivdep: the arrays are distinct (GCC does not trust local restrict pointers).
#pragma GCC ivdep
    for (std::size_t i = chunk; i < chunk_end; ++i) {
      // The oracle's operations, component by component.
      vx[i] += kick * fx[i];
      vy[i] += kick * fy[i];
      vz[i] += kick * fz[i];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
      z[i] += dt * vz[i];
      // Non-affine velocity: v minus the mean flow at the build height.
      dx[i] += dt * (vx[i] - shear_rate * height[i]);
      dy[i] += dt * vy[i];
      dz[i] += dt * vz[i];
      const double squared = dx[i] * dx[i] + dy[i] * dy[i] + dz[i] * dz[i];
      const std::uint64_t bits = std::bit_cast<std::uint64_t>(squared);
      max_bits = bits > max_bits ? bits : max_bits;
      // & rather than &&: no branches in the vector loop.
      const bool inside = (x[i] >= 0.0) & (x[i] < side) & (y[i] >= 0.0) & (y[i] < side) & (z[i] >= 0.0) & (z[i] < side);
      outside |= inside ? 0u : 1u;
    }
    if (outside == 0) continue;
    for (std::size_t i = chunk; i < chunk_end; ++i) {
      // Inside the box wrap_into_box changes nothing; skip it there.
      if (x[i] >= 0.0 && x[i] < side && y[i] >= 0.0 && y[i] < side && z[i] >= 0.0 && z[i] < side) continue;
      Vec3 position(x[i], y[i], z[i]), velocity(vx[i], vy[i], vz[i]);
      const int crossings = wrap_into_box(setup_.box, offset, position, velocity);
      x[i] = position.x();
      y[i] = position.y();
      z[i] = position.z();
      vx[i] = velocity.x();
      vy[i] = velocity.y();
      vz[i] = velocity.z();
      // The velocity jumped by the image velocity; move the affine reference with it.
      build_height_[i] -= crossings * side;
    }
  }
  return std::bit_cast<double>(max_bits);
}

void ListSystem::clear_deferred(int thread) { deferred_.clear(thread); }

template <bool Sample>
std::uint64_t ListSystem::accumulate_sweep(int thread, std::size_t sweep_begin, std::size_t sweep_end,
                                           const SweepScratch& scratch, std::uint32_t kept) {
  const std::size_t last = range_end(thread);
  const std::uint32_t* const row = scratch.row.data();
  const std::uint32_t* const partner = scratch.partner.data();
  const double* const pair_x = scratch.pair_force_x.data();
  const double* const pair_y = scratch.pair_force_y.data();
  const double* const pair_z = scratch.pair_force_z.data();
  double* const fx = fx_.data();
  double* const fy = fy_.data();
  double* const fz = fz_.data();
  // Kept entries from the last down: a particle gets its own pairs (partners
  // descending), then those of the rows below it, from the nearest down. A
  // kept pair that is not in contact adds an exact zero; rows without kept
  // pairs stay zero.
  std::fill(fx + sweep_begin, fx + sweep_end, 0.0);
  std::fill(fy + sweep_begin, fy + sweep_end, 0.0);
  std::fill(fz + sweep_begin, fz + sweep_end, 0.0);
  // A row's own sum runs in registers and is stored after every entry, never
  // loaded back: no other row writes the row's particle before its own entries
  // are done (partners lie above their rows), so f_i = ((0 - p1) - p2) ... as
  // if summed in memory.
  std::uint32_t current = std::numeric_limits<std::uint32_t>::max();
  double sum_x = 0.0, sum_y = 0.0, sum_z = 0.0;
  for (std::uint32_t k = kept; k-- > 0;) {
    const std::uint32_t i = row[k], j = partner[k];
    const double px = pair_x[k], py = pair_y[k], pz = pair_z[k];
    // The sums restart at +0 on a new row: by masking their bits, since a select
    // compiles to a branch, and whether the row changes is unpredictable.
    const std::uint64_t keep = -static_cast<std::uint64_t>(i == current);
    current = i;
    sum_x = std::bit_cast<double>(std::bit_cast<std::uint64_t>(sum_x) & keep) - px;
    sum_y = std::bit_cast<double>(std::bit_cast<std::uint64_t>(sum_y) & keep) - py;
    sum_z = std::bit_cast<double>(std::bit_cast<std::uint64_t>(sum_z) & keep) - pz;
    fx[i] = sum_x;
    fy[i] = sum_y;
    fz[i] = sum_z;
    if (j < last) {
      fx[j] += px;
      fy[j] += py;
      fz[j] += pz;
    } else {
      // Partner owned by a higher thread: deferred (only when threads > 1).
      deferred_.defer(split_.ranges(), thread, j, px, py, pz);
    }
    if constexpr (Sample) {
      // add_contact_sample: (f / r) d d^T = (f n) d^T. Every kept pair: one
      // out of contact has a zero force (adds exact zeros) unless it carries
      // the release correction of corrected events, which the oracle samples.
      const Vec3 pair_force(px, py, pz);
      const Vec3 d(scratch.separation_x[k], scratch.separation_y[k], scratch.separation_z[k]);
      block_samples_.of_slot(i).contact_virial.noalias() += pair_force * d.transpose();
    }
  }
  return scratch.contacts;
}

template std::uint64_t ListSystem::accumulate_sweep<false>(int, std::size_t, std::size_t, const SweepScratch&,
                                                           std::uint32_t);
template std::uint64_t ListSystem::accumulate_sweep<true>(int, std::size_t, std::size_t, const SweepScratch&,
                                                          std::uint32_t);

void ListSystem::apply_deferred(int thread) {
  deferred_.apply(thread, [this](const DeferredForces::Force& d) {
    fx_[d.particle] += d.x;
    fy_[d.particle] += d.y;
    fz_[d.particle] += d.z;
  });
}

void ListSystem::sample_particles(int thread) {
  const double half_kick = 0.5 * setup_.dt * (1.0 / setup_.mass);
  const std::size_t first = range_begin(thread), last = range_end(thread);
  for (std::size_t i = first; i < last; ++i) {
    const Vec3 v_now = Vec3(vx_[i], vy_[i], vz_[i]) + half_kick * Vec3(fx_[i], fy_[i], fz_[i]);
    add_particle_sample(block_samples_.of_slot(i), setup_.box, setup_.mass, Vec3(x_[i], y_[i], z_[i]), v_now);
  }
}

}  // namespace shearbench::common
