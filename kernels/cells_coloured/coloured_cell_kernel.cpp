#include "cells_coloured/coloured_cell_kernel.hpp"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <shearbench/kernels/step_features.hpp>
#include <shearbench/physics/features.hpp>
#include <shearbench/physics/pair_geometry.hpp>

#include "common/contact_state.hpp"
#include "common/exact_team.hpp"
#include "common/list_chassis.hpp"
#include "common/setup_check.hpp"

namespace shearbench {
namespace {

using cells_coloured::HistoryEntry;
using cells_coloured::kMaxSegmentsPerRow;
using cells_coloured::PairHistoryTable;
using cells_coloured::Segment;

// Stamps are renumbered well before they could wrap around.
constexpr std::uint32_t kLastStamp = 0xfffffff0u;

}  // namespace

void ColouredCellKernel::Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz}) v->resize(n);
  id.resize(n);
}

ColouredCellKernel::ColouredCellKernel(const KernelSetup& setup)
    : setup_(common::checked_setup(setup, name, max_threads)),
      law_(step_law(setup_.law, setup_.dt, setup_.scheme.update)),
      grid_(setup.box, setup.law.contact_distance + setup.skin, 0),
      threads_(static_cast<std::size_t>(setup.threads)),
      block_samples_(setup_.profile_bins) {}

void ColouredCellKernel::load(const SystemState& state) {
  common::check_loadable(state);
  const std::size_t n = state.size();
  step_ = state.step;
  // Cells for this many particles (a dilute box gets wider cells).
  grid_ = cells_coloured::ColouredGrid(setup_.box, setup_.law.contact_distance + setup_.skin, n);
  units_.assign(grid_.row_count(), UnitScratch{});
  cell_start_.assign(grid_.cell_count() + 1, 0);
  particles_.resize(n);
  sorted_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    particles_.x[k] = state.position[k].x();
    particles_.y[k] = state.position[k].y();
    particles_.z[k] = state.position[k].z();
    particles_.vx[k] = state.velocity[k].x();
    particles_.vy[k] = state.velocity[k].y();
    particles_.vz[k] = state.velocity[k].z();
    particles_.id[k] = static_cast<std::uint32_t>(k);
  }
  for (auto* v : {&fx_, &fy_, &fz_, &build_x_, &build_y_, &build_z_}) v->assign(n, 0.0);
  cell_of_.resize(n);
  source_slot_.resize(n);
  block_samples_.resize(n);

  // Sort first (with no history), then key the loaded history by slot.
  history_[0].reset(n, 4);
  history_[1].reset(n, 4);
  current_ = 0;
  stamp_ = 1;
  new_slot_.resize(n);
  const double offset = setup_.box.offset(step_, setup_.dt);
  // A state this kernel saved: the cells and pair lists as the run built them,
  // from the particles at their build positions (inside the box, so the wrap
  // changes nothing) in the run's storage order, which is already cell order
  // there (the stable re-sort keeps it), at the build step's offset. Then the
  // particles as the run holds them (unwrapped since the build) and its net
  // forces: the run continues bit for bit.
  const KernelContinuation& saved = state.continuation;
  const bool continuing = continues_from(saved, name, n);
  if (continuing) {
    for (std::size_t k = 0; k < n; ++k) {
      particles_.x[k] = saved.build_position[k].x();
      particles_.y[k] = saved.build_position[k].y();
      particles_.z[k] = saved.build_position[k].z();
      particles_.id[k] = saved.id[k];
    }
    step_ = saved.build_step;
    rebuild(0, 1, setup_.box.offset(step_, setup_.dt));
    step_ = state.step;
  } else {
    rebuild(0, 1, offset);
  }
  for (int t = 0; t < setup_.threads; ++t) build_pairs(t, setup_.threads, threads_[0]);
  const std::vector<std::uint32_t> slot_of = common::slots_of(particles_.id);
  std::vector<std::uint32_t> per_row(n, 0);
  for (const ContactRecord& c : state.contacts) ++per_row[std::min(slot_of[c.i], slot_of[c.j])];
  const std::size_t capacity = std::max<std::size_t>(4, n ? *std::max_element(per_row.begin(), per_row.end()) : 0);
  history_[0].reset(n, capacity);
  history_[1].reset(n, capacity);
  for (const ContactRecord& c : state.contacts) {
    const std::uint32_t a = slot_of[c.i], b = slot_of[c.j];
    history_[current_].append(std::min(a, b), std::max(a, b), c.force, stamp_);
  }

  if (continuing) {
    const std::vector<std::uint32_t> saved_slot = common::slots_of(saved.id);
    Particles& p = particles_;
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t from = saved_slot[p.id[k]];
      p.x[k] = saved.position[from].x();
      p.y[k] = saved.position[from].y();
      p.z[k] = saved.position[from].z();
      p.vx[k] = saved.velocity[from].x();
      p.vy[k] = saved.velocity[from].y();
      p.vz[k] = saved.velocity[from].z();
      fx_[k] = saved.force[from].x();
      fy_[k] = saved.force[from].y();
      fz_[k] = saved.force[from].z();
    }
    return;
  }

  const Particles& p = particles_;
  const std::vector<Vec3> force = common::loaded_contact_forces(
      state, setup_.box, offset, slot_of, [&](std::uint32_t k) { return Vec3(p.x[k], p.y[k], p.z[k]); });
  for (std::size_t k = 0; k < n; ++k) {
    fx_[k] = force[k].x();
    fy_[k] = force[k].y();
    fz_[k] = force[k].z();
  }
}

void ColouredCellKernel::save(SystemState& state) const {
  const std::size_t n = particles_.id.size();
  const double offset = setup_.box.offset(step_, setup_.dt);
  state.step = step_;
  state.position.resize(n);
  state.velocity.resize(n);
  const Particles& p = particles_;
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 x(p.x[k], p.y[k], p.z[k]);
    Vec3 v(p.vx[k], p.vy[k], p.vz[k]);
    wrap_into_box(setup_.box, offset, x, v);  // positions are unwrapped between rebuilds
    state.position[p.id[k]] = x;
    state.velocity[p.id[k]] = v;
  }
  state.contacts.clear();
  const PairHistoryTable& table = history_[current_];
  for (std::size_t k = 0; k < n; ++k) {
    for (std::uint32_t e = 0, count = table.count(k, stamp_); e < count; ++e) {
      state.contacts.push_back(common::contact_by_ids(p.id[k], p.id[table.partner(k, e)], table.force(k, e)));
    }
  }
  std::sort(state.contacts.begin(), state.contacts.end());
  KernelContinuation& c = state.continuation;
  c = {};
  c.kernel = name;
  c.build_step = build_step_;
  c.id = p.id;
  c.position.resize(n);
  c.velocity.resize(n);
  c.force.resize(n);
  c.build_position.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    c.position[k] = Vec3(p.x[k], p.y[k], p.z[k]);
    c.velocity[k] = Vec3(p.vx[k], p.vy[k], p.vz[k]);
    c.force[k] = Vec3(fx_[k], fy_[k], fz_[k]);
    c.build_position[k] = Vec3(build_x_[k], build_y_[k], build_z_[k]);
  }
}

// Wraps every particle into the box, sorts the storage by cell (stable, so the
// order is the same for any thread count) and moves the history rows along.
// Called by every thread of the team (or serially with threads = 1).
void ColouredCellKernel::rebuild(int thread, int threads, double offset) {
  const std::uint32_t cells = grid_.cell_count();
  const std::size_t first = range_begin(thread, threads), last = range_begin(thread + 1, threads);
  ThreadScratch& scratch = threads_[static_cast<std::size_t>(thread)];
  scratch.cell_counts.assign(cells, 0);
  Particles& p = particles_;
  for (std::size_t k = first; k < last; ++k) {
    Vec3 x(p.x[k], p.y[k], p.z[k]);
    Vec3 v(p.vx[k], p.vy[k], p.vz[k]);
    wrap_into_box(setup_.box, offset, x, v);
    p.x[k] = x.x();
    p.y[k] = x.y();
    p.z[k] = x.z();
    p.vx[k] = v.x();
    p.vy[k] = v.y();
    p.vz[k] = v.z();
    const std::uint32_t c = grid_.cell_of(x.x(), x.y(), x.z());
    cell_of_[k] = c;
    ++scratch.cell_counts[c];
  }
#pragma omp barrier
#pragma omp single
  {
    std::uint32_t running = 0;
    for (std::uint32_t c = 0; c < cells; ++c) {
      cell_start_[c] = running;
      for (int t = 0; t < threads; ++t) {
        std::uint32_t& count = threads_[static_cast<std::size_t>(t)].cell_counts[c];
        const std::uint32_t here = count;
        count = running;  // becomes thread t's fill position in cell c
        running += here;
      }
    }
    cell_start_[cells] = running;
  }
  for (std::size_t k = first; k < last; ++k) {
    source_slot_[scratch.cell_counts[cell_of_[k]]++] = static_cast<std::uint32_t>(k);
  }
#pragma omp barrier
  for (std::size_t k = first; k < last; ++k) {
    const std::uint32_t o = source_slot_[k];
    new_slot_[o] = static_cast<std::uint32_t>(k);
    sorted_.x[k] = p.x[o];
    sorted_.y[k] = p.y[o];
    sorted_.z[k] = p.z[o];
    sorted_.vx[k] = p.vx[o];
    sorted_.vy[k] = p.vy[o];
    sorted_.vz[k] = p.vz[o];
    sorted_.id[k] = p.id[o];
    build_x_[k] = p.x[o];
    build_y_[k] = p.y[o];
    build_z_[k] = p.z[o];
  }
#pragma omp barrier
  // The history moves to the new slots, each pair under its lower new slot.
  // Every thread reads all old rows and keeps the pairs whose new row is in
  // its own range: each row is written by one thread, in old-row order.
  PairHistoryTable& target = history_[1 - current_];
  const PairHistoryTable& source = history_[current_];
  scratch.overflow.clear();
  for (std::size_t o = 0, rows = source.rows(); o < rows; ++o) {
    const std::uint32_t count = source.count(o, stamp_);
    for (std::uint32_t e = 0; e < count; ++e) {
      const std::uint32_t a = new_slot_[o], b = new_slot_[source.partner(o, e)];
      const std::uint32_t row = std::min(a, b);
      if (row < first || row >= last) continue;
      const std::uint32_t partner = std::max(a, b);
      if (!target.append(row, partner, source.force(o, e), stamp_)) {
        scratch.overflow.push_back({row, partner, source.force(o, e)});
      }
    }
  }
#pragma omp barrier
#pragma omp single
  {
    std::swap(particles_, sorted_);
    current_ = 1 - current_;
    ++counters_.rebuilds;
    build_step_ = step_;
    split_colours(setup_.threads);
    std::vector<HistoryEntry> overflow;
    for (int t = 0; t < threads; ++t) {
      const ThreadScratch& s = threads_[static_cast<std::size_t>(t)];
      overflow.insert(overflow.end(), s.overflow.begin(), s.overflow.end());
    }
    if (!overflow.empty()) grow_history(overflow);
  }
}

// Each thread's share of every colour: a contiguous run of its bases (which
// run along z), cut where the particles of the bases' rows A (plus a quarter
// of rows B, whose particles have only the B-C relation) reach the thread's
// share. The storage is sorted along z as well, so a thread traverses about
// the same particles as it kicks and they stay in its own cache; the cut
// follows the particle count, not the base count, because the benchmark's
// barely randomised fcc lattice makes alternate cell layers denser.
void ColouredCellKernel::split_colours(int threads) {
  const auto& colours = grid_.colours();
  const std::uint32_t n = grid_.per_side();
  const auto t = static_cast<std::size_t>(threads);
  colour_split_.assign(colours.size() * (t + 1), 0);
  auto particles_in_row = [&](std::uint32_t row) { return cell_start_[(row + 1) * n] - cell_start_[row * n]; };
  for (std::size_t c = 0; c < colours.size(); ++c) {
    const std::vector<std::uint32_t>& rows = colours[c];
    std::vector<double> cumulative(rows.size() + 1, 0.0);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const std::uint32_t y = rows[k] % n, z = rows[k] / n;
      const std::uint32_t row_b = z * n + (y + 1 == n ? 0 : y + 1);
      cumulative[k + 1] = cumulative[k] + particles_in_row(rows[k]) + 0.25 * particles_in_row(row_b);
    }
    std::uint32_t* split = &colour_split_[c * (t + 1)];
    for (std::size_t thread = 1; thread < t; ++thread) {
      const double share = cumulative.back() * static_cast<double>(thread) / static_cast<double>(t);
      split[thread] = static_cast<std::uint32_t>(std::lower_bound(cumulative.begin(), cumulative.end(), share) -
                                                 cumulative.begin());
    }
    split[t] = static_cast<std::uint32_t>(rows.size());
  }
}

// Kick, drift, and the largest squared displacement since the last rebuild
// relative to the mean flow: x - x(t0) - gamma z(t0) (t - t0) e_x, with t the
// time after this drift (positions are not wrapped between rebuilds, so z(t0)
// is the build height of the same image).
double ColouredCellKernel::kick_drift(std::size_t first, std::size_t last) {
  const double dt = setup_.dt;
  const double affine_strain_rate = setup_.box.shear_rate * (static_cast<double>(step_ + 1 - build_step_) * dt);
  const double kick = dt * (1.0 / setup_.mass);
  Particles& p = particles_;
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict fx = fx_.data();
  double* __restrict fy = fy_.data();
  double* __restrict fz = fz_.data();
  const double* __restrict bx = build_x_.data();
  const double* __restrict by = build_y_.data();
  const double* __restrict bz = build_z_.data();
  double max_squared = 0.0;
  for (std::size_t k = first; k < last; ++k) {
    vx[k] += kick * fx[k];
    vy[k] += kick * fy[k];
    vz[k] += kick * fz[k];
    x[k] += dt * vx[k];
    y[k] += dt * vy[k];
    z[k] += dt * vz[k];
    fx[k] = 0.0;
    fy[k] = 0.0;
    fz[k] = 0.0;
    const double dx = x[k] - bx[k] - affine_strain_rate * bz[k], dy = y[k] - by[k], dz = z[k] - bz[k];
    const double d2 = dx * dx + dy * dy + dz * dz;
    max_squared = d2 > max_squared ? d2 : max_squared;
  }
  return max_squared;
}

// Evaluates the candidate pairs (i, j) of one unit in their order: the exact
// contact test, the contact law with history, and the pair force added to both
// particles (to i, then to j), so that each particle's force is summed in the
// unit's pair order. Batched per unit, in three passes: the minimum-image
// separation of every candidate, kept (without a branch: the in/out test is
// unpredictable) when it may be within r0 (with corrected events, also when it
// was in contact last step: it may have been released, and its release
// correction is applied this step); the relative velocity of the kept ones and
// a prefetch of their history rows; then the contact law. Independent
// iterations let the square roots and divisions of successive pairs overlap;
// passing the geometry through memory between the passes avoids whole-vector
// reads of just-written Eigen temporaries, which stall on store forwarding
// (measured: 4.2e6 -> 6.9e6 particle-steps/s on one core at N = 10976).
template <class F>
void ColouredCellKernel::evaluate_pairs(const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                                        std::uint32_t count, double offset, UnitScratch& unit, ThreadScratch& scratch) {
  constexpr ContactModel Model = F::model;
  constexpr bool Sample = F::sampled;
  const pair::StepLaw<double> law = law_;
  const LeesEdwardsBox box = setup_.box;
  const double dt = setup_.dt;
  const double r0 = setup_.law.contact_distance;
  const Particles& p = particles_;
  const double* __restrict px = p.x.data();
  const double* __restrict py = p.y.data();
  const double* __restrict pz = p.z.data();
  if (scratch.geometry.size() < count) scratch.geometry.resize(2 * std::size_t{count});
  PairGeometry* __restrict geometry = scratch.geometry.data();
  const double* __restrict pvx = p.vx.data();
  const double* __restrict pvy = p.vy.data();
  const double* __restrict pvz = p.vz.data();
  if (scratch.kept.size() < count) scratch.kept.resize(2 * std::size_t{count});
  std::uint32_t* __restrict kept_slots = scratch.kept.data();
  // Pairs with r^2 at or above this cannot have r < r0 after rounding of the sqrt.
  const double r0_squared_bound = r0 * r0 * (1.0 + 1e-12);
  const PairHistoryTable& previous_table = history_[current_];
  const std::uint32_t previous_stamp = stamp_, next_stamp = stamp_ + 1;
  std::uint32_t kept = 0;
  for (std::uint32_t c = 0; c < count; ++c) {
    const std::uint32_t i = first[c], j = second[c];
    const Separation sep =
        nearest_image<F::sheared>(box, offset, Vec3(px[j], py[j], pz[j]) - Vec3(px[i], py[i], pz[i]));
    const double dx = sep.vector.x(), dy = sep.vector.y(), dz = sep.vector.z();
    PairGeometry& g = geometry[c];
    g.separation.x() = dx;
    g.separation.y() = dy;
    g.separation.z() = dz;
    g.image_z = sep.image_z;
    kept_slots[kept] = c;
    unsigned keep = dx * dx + dy * dy + dz * dz < r0_squared_bound ? 1u : 0u;
    if constexpr (F::events == ContactEvents::corrected) {
      bool known = false;
      (void)previous_table.find_or(i < j ? i : j, i < j ? j : i, previous_stamp, 0.0, known);
      keep |= known ? 1u : 0u;  // bitwise: the tests are unpredictable
    }
    kept += keep;
  }
  for (std::uint32_t k = 0; k < kept; ++k) {
    const std::uint32_t c = kept_slots[k];
    const std::uint32_t i = first[c], j = second[c];
    PairGeometry& g = geometry[c];
    const Vec3 dv =
        relative_velocity<F::sheared>(box, Vec3(pvx[i], pvy[i], pvz[i]), Vec3(pvx[j], pvy[j], pvz[j]), g.image_z);
    g.relative_velocity.x() = dv.x();
    g.relative_velocity.y() = dv.y();
    g.relative_velocity.z() = dv.z();
    const std::uint32_t row = i < j ? i : j;
    history_[current_].prefetch(row);
    history_[1 - current_].prefetch(row);
  }

  PairHistoryTable& next_table = history_[1 - current_];
  double* __restrict fx = fx_.data();
  double* __restrict fy = fy_.data();
  double* __restrict fz = fz_.data();
  std::uint64_t contacts = 0;
  for (std::uint32_t k = 0; k < kept; ++k) {
    const std::uint32_t c = kept_slots[k];
    const PairGeometry& g = geometry[c];
    const double dx = g.separation.x(), dy = g.separation.y(), dz = g.separation.z();
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    // Rare without corrected events: r^2 within rounding of r0^2.
    if (r >= r0 && F::events != ContactEvents::corrected) continue;
    const std::uint32_t i = first[c], j = second[c];
    const std::uint32_t row = i < j ? i : j;
    const std::uint32_t partner = i < j ? j : i;
    bool known = false;
    const double before = previous_table.find_or(row, partner, previous_stamp, 0.0, known);
    if (r >= r0 && !known) continue;  // corrected events: beyond r0 and not released now
    const double approach = approach_increment(g.separation, r, g.relative_velocity, dt);
    // Without corrected events a pair beyond r0 was skipped above: in contact
    // here (a constant the compiler folds).
    const bool in_contact = F::events != ContactEvents::corrected || r < r0;  // else released during this step
    const pair::PairStep<double> step = pair::contact_step<Model, F::events, pair::Branching::branches>(
        before, known, in_contact, approach, r0 - r, r, law);
    if (in_contact) {
      if (!next_table.append(row, partner, step.history, next_stamp)) {
        unit.overflow.push_back({row, partner, step.history});
      }
      ++contacts;
    }
    const double f = step.applied;
    // f n on j, -f n on i, with n = d / r as the oracle forms it.
    const double pair_x = f * (dx / r), pair_y = f * (dy / r), pair_z = f * (dz / r);
    fx[i] -= pair_x;
    fy[i] -= pair_y;
    fz[i] -= pair_z;
    fx[j] += pair_x;
    fy[j] += pair_y;
    fz[j] += pair_z;
    if constexpr (Sample) add_contact_sample(unit.sample, g.separation, r, f);
  }
  unit.contacts += contacts;
}

namespace {

// Room the vector loops may write past what they return (whole vectors).
constexpr std::uint32_t kVectorSlack = 8;

// The candidates of one cell, gathered once: the segments' positions with
// their image shifts applied, and their slots, contiguous, so that each
// particle of the cell then scans one array instead of a few short segments
// (whose loop exits would mispredict about once per segment and particle).
struct Gathered {
  double* x;
  double* y;
  double* z;
  std::uint32_t* slot;
};

std::uint32_t gather_segments(const Segment* segments, int count, const double* __restrict x,
                              const double* __restrict y, const double* __restrict z, Gathered out, std::uint32_t n) {
  for (int s = 0; s < count; ++s) {
    const Segment& seg = segments[s];
#if defined(__AVX512F__) && defined(__AVX512VL__)
    const __m512d sx = _mm512_set1_pd(seg.shift_x), sy = _mm512_set1_pd(seg.shift_y), sz = _mm512_set1_pd(seg.shift_z);
    const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (std::uint32_t j = seg.begin; j < seg.end; j += 8) {
      const std::uint32_t left = seg.end - j;
      const auto valid = static_cast<__mmask8>(left >= 8 ? 0xffu : (1u << left) - 1u);
      _mm512_storeu_pd(out.x + n, _mm512_add_pd(_mm512_maskz_loadu_pd(valid, x + j), sx));
      _mm512_storeu_pd(out.y + n, _mm512_add_pd(_mm512_maskz_loadu_pd(valid, y + j), sy));
      _mm512_storeu_pd(out.z + n, _mm512_add_pd(_mm512_maskz_loadu_pd(valid, z + j), sz));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.slot + n),
                          _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(j)), lanes));
      n += left >= 8 ? 8 : left;
    }
#else
    for (std::uint32_t j = seg.begin; j < seg.end; ++j, ++n) {
      out.x[n] = x[j] + seg.shift_x;
      out.y[n] = y[j] + seg.shift_y;
      out.z[n] = z[j] + seg.shift_z;
      out.slot[n] = j;
    }
#endif
  }
  return n;
}

// Slots of gathered candidates [from, to) within sqrt(threshold) of (xi, yi,
// zi), appended to pairs[n...] in order, without data-dependent branches. The
// test only pre-selects: the exact contact test follows on the minimum-image
// separation, so the vector and scalar versions give the same contacts.
std::uint32_t scan_gathered(const Gathered& g, std::uint32_t from, std::uint32_t to, std::uint32_t i, double xi,
                            double yi, double zi, double threshold, std::uint32_t* __restrict first,
                            std::uint32_t* __restrict pairs, std::uint32_t n) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  const __m512d limit = _mm512_set1_pd(threshold);
  const __m512d cx = _mm512_set1_pd(xi), cy = _mm512_set1_pd(yi), cz = _mm512_set1_pd(zi);
  const __m256i own = _mm256_set1_epi32(static_cast<int>(i));
  for (std::uint32_t k = from; k < to; k += 8) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(first + n), own);
    const std::uint32_t left = to - k;
    const auto valid = static_cast<__mmask8>(left >= 8 ? 0xffu : (1u << left) - 1u);
    const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(g.x + k), cx);
    const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(g.y + k), cy);
    const __m512d dz = _mm512_sub_pd(_mm512_loadu_pd(g.z + k), cz);
    const __m512d d2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
    const __mmask8 hit = _mm512_mask_cmp_pd_mask(valid, d2, limit, _CMP_LT_OQ);
    const __m256i slots = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(g.slot + k));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(pairs + n), _mm256_maskz_compress_epi32(hit, slots));
    n += static_cast<std::uint32_t>(__builtin_popcount(hit));
  }
#else
  for (std::uint32_t k = from; k < to; ++k) {
    const double dx = g.x[k] - xi, dy = g.y[k] - yi, dz = g.z[k] - zi;
    first[n] = i;
    pairs[n] = g.slot[k];
    n += (dx * dx + dy * dy + dz * dz < threshold) ? 1u : 0u;
  }
#endif
  return n;
}

std::uint32_t segment_slots(const Segment* segments, int count) {
  std::uint32_t total = 0;
  for (int s = 0; s < count; ++s) total += segments[s].end - segments[s].begin;
  return total;
}

}  // namespace

// The unit's candidate pairs: every pair of its relations within r0 + skin at
// the rebuild that has just sorted the cells (positions and Lees-Edwards
// offset of that step), in traversal order, which is the order of every later
// evaluation (and so of the net-force sums) until the next rebuild.
void ColouredCellKernel::build_unit_pairs(std::uint32_t base, double build_offset, ThreadScratch& scratch) {
  const std::uint32_t n = grid_.per_side();
  const std::uint32_t y = base % n, z = base / n;
  const std::uint32_t y_next = y + 1 == n ? 0 : y + 1;
  const std::uint32_t z_next = z + 1 == n ? 0 : z + 1;
  const std::uint32_t row_a = base, row_b = z * n + y_next, row_c = z_next * n + y, row_d = z_next * n + y_next;
  const double side = setup_.box.side;
  const double b_y = y + 1 == n ? side : 0.0;  // image shift of row B
  const bool across = z + 1 == n;              // rows C and D are the Lees-Edwards image above
  const double c_x = across ? build_offset : 0.0, c_z = across ? side : 0.0;
  const double r0 = setup_.law.contact_distance;
  // Within r0 + skin now, with a rounding margin: the staleness decision
  // guarantees that every pair within r0 before the next rebuild is among them.
  const double reach = r0 + setup_.skin;
  const double threshold = reach * reach * (1.0 + 1e-10);
  const std::uint32_t* cs = cell_start_.data();
  const double* x = particles_.x.data();
  const double* yy = particles_.y.data();
  const double* zz = particles_.z.data();

  UnitScratch& unit = units_[base];
  Segment segments[2 + 3 * kMaxSegmentsPerRow];
  // Candidate pairs of the whole unit: (first[k], second[k]).
  std::uint32_t pairs = 0;
  auto ensure = [&scratch, &pairs](std::uint32_t cell_size, std::uint32_t gathered) {
    const std::size_t needed = std::size_t{pairs} + std::size_t{cell_size} * gathered + kVectorSlack;
    if (scratch.second.size() < needed) {
      scratch.first.resize(2 * needed);
      scratch.second.resize(2 * needed);
    }
    if (scratch.gathered_slot.size() < gathered + kVectorSlack) {
      const std::size_t size = 2 * std::size_t{gathered} + kVectorSlack;
      for (auto* v : {&scratch.gathered_x, &scratch.gathered_y, &scratch.gathered_z}) v->resize(size);
      scratch.gathered_slot.resize(size);
    }
  };
  auto gathered = [&scratch]() {
    return Gathered{scratch.gathered_x.data(), scratch.gathered_y.data(), scratch.gathered_z.data(),
                    scratch.gathered_slot.data()};
  };
  auto columns_above = [&](std::uint32_t cx, std::int64_t& first, std::int64_t& last) {
    if (across) {
      grid_.shifted_columns(cx, c_x, first, last);
    } else {
      first = static_cast<std::int64_t>(cx) - 1;
      last = static_cast<std::int64_t>(cx) + 1;
    }
  };

  // Particles of row A: the rest of their own cell, the next cell of row A,
  // and rows B, C, D. The own cell is gathered first, so that particle i
  // scans from just after itself.
  for (std::uint32_t cx = 0; cx < n; ++cx) {
    const std::uint32_t a = row_a * n + cx;
    const std::uint32_t a_begin = cs[a], a_end = cs[a + 1];
    if (a_begin == a_end) continue;
    const auto col = static_cast<std::int64_t>(cx);
    segments[0] = {a_begin, a_end, 0.0, 0.0, 0.0};
    int count = 1;
    count += grid_.append_row_segments(segments + count, row_a, col + 1, col + 1, 0.0, 0.0, 0.0, cs);
    count += grid_.append_row_segments(segments + count, row_b, col - 1, col + 1, 0.0, b_y, 0.0, cs);
    std::int64_t first = 0, last = 0;
    columns_above(cx, first, last);
    count += grid_.append_row_segments(segments + count, row_c, first, last, c_x, 0.0, c_z, cs);
    count += grid_.append_row_segments(segments + count, row_d, first, last, c_x, b_y, c_z, cs);
    ensure(a_end - a_begin, segment_slots(segments, count));
    const Gathered g = gathered();
    const std::uint32_t total = gather_segments(segments, count, x, yy, zz, g, 0);
    for (std::uint32_t i = a_begin; i < a_end; ++i) {
      pairs = scan_gathered(g, i - a_begin + 1, total, i, x[i], yy[i], zz[i], threshold, scratch.first.data(),
                            scratch.second.data(), pairs);
    }
  }
  // Particles of row B: row C (the B-C relation, direction (-1, +1) in (y, z)).
  for (std::uint32_t cx = 0; cx < n; ++cx) {
    const std::uint32_t b = row_b * n + cx;
    const std::uint32_t b_begin = cs[b], b_end = cs[b + 1];
    if (b_begin == b_end) continue;
    std::int64_t first = 0, last = 0;
    columns_above(cx, first, last);
    const int count = grid_.append_row_segments(segments, row_c, first, last, c_x, -b_y, c_z, cs);
    if (count == 0) continue;
    ensure(b_end - b_begin, segment_slots(segments, count));
    const Gathered g = gathered();
    const std::uint32_t total = gather_segments(segments, count, x, yy, zz, g, 0);
    for (std::uint32_t i = b_begin; i < b_end; ++i) {
      pairs = scan_gathered(g, 0, total, i, x[i], yy[i], zz[i], threshold, scratch.first.data(), scratch.second.data(),
                            pairs);
    }
  }
  unit.first.assign(scratch.first.begin(), scratch.first.begin() + pairs);
  unit.second.assign(scratch.second.begin(), scratch.second.begin() + pairs);
}

template <class F>
void ColouredCellKernel::process_unit(std::uint32_t base, double offset, ThreadScratch& scratch) {
  constexpr bool Sample = F::sampled;
  UnitScratch& unit = units_[base];
  unit.contacts = 0;
  unit.overflow.clear();
  if constexpr (Sample) unit.sample.contact_virial.setZero();
  evaluate_pairs<F>(unit.first.data(), unit.second.data(), static_cast<std::uint32_t>(unit.first.size()), offset, unit,
                    scratch);
}

void ColouredCellKernel::sample_block(std::size_t block) {
  const std::size_t n = particles_.id.size();
  const double half_kick = 0.5 * setup_.dt * (1.0 / setup_.mass);
  const double offset = setup_.box.offset(step_, setup_.dt);
  block_samples_.reset(block);
  StepSample& s = block_samples_.block(block);
  const Particles& p = particles_;
  for (std::size_t k = block * kBlock, end = std::min(n, (block + 1) * kBlock); k < end; ++k) {
    Vec3 x(p.x[k], p.y[k], p.z[k]);
    Vec3 v = Vec3(p.vx[k], p.vy[k], p.vz[k]) + half_kick * Vec3(fx_[k], fy_[k], fz_[k]);
    wrap_into_box(setup_.box, offset, x, v);  // no-op unless unwrapped since the last rebuild
    add_particle_sample(s, setup_.box, setup_.mass, x, v);
  }
}

// Entries that did not fit their rows in table current_ (valid with stamp_):
// regrows both tables to fit and puts them in. Rare: capacity only grows.
void ColouredCellKernel::grow_history(const std::vector<HistoryEntry>& overflow) {
  PairHistoryTable& table = history_[current_];
  const std::size_t n = table.rows();
  std::vector<std::uint32_t> needed(n);
  for (std::size_t r = 0; r < n; ++r) needed[r] = table.count(r, stamp_);
  for (const HistoryEntry& e : overflow) ++needed[e.row];
  const std::size_t capacity = *std::max_element(needed.begin(), needed.end()) + 2;
  PairHistoryTable grown;
  grown.reset(n, capacity);
  for (std::size_t r = 0; r < n; ++r) {
    for (std::uint32_t e = 0, count = table.count(r, stamp_); e < count; ++e) {
      grown.append(r, table.partner(r, e), table.force(r, e), stamp_);
    }
  }
  for (const HistoryEntry& e : overflow) grown.append(e.row, e.partner, e.force, stamp_);
  table = std::move(grown);
  history_[1 - current_].reset(n, capacity);
}

bool ColouredCellKernel::cells_may_be_stale(double max_displacement_squared) const {
  return common::list_may_be_stale_after(setup_, max_displacement_squared, step_ - build_step_);
}

void ColouredCellKernel::renumber_stamps_if_needed() {
  if (stamp_ >= kLastStamp) {
    history_[current_].restamp(stamp_, 1);
    history_[1 - current_].clear_stamps();
    stamp_ = 1;
  }
}

// The candidate pairs of the bases this member evaluates (its runs of every
// colour), right after a rebuild; each unit's list is written by the member
// that reads it, so no barrier is needed before the evaluation.
void ColouredCellKernel::build_pairs(int member, int members, ThreadScratch& scratch) {
  const auto& colours = grid_.colours();
  const double build_offset = setup_.box.offset(build_step_, setup_.dt);
  for (std::size_t c = 0; c < colours.size(); ++c) {
    const auto [first, last] = bases_of(c, member, members);
    for (std::uint32_t k = first; k < last; ++k) build_unit_pairs(colours[c][k], build_offset, scratch);
  }
}

// Every colour in turn, this member's run of its bases, a barrier after each
// colour. Called by every member of the team. `clock` laps the pair loop and
// each barrier wait (2 clock reads per colour when enabled).
template <class F>
void ColouredCellKernel::evaluate_colours(int member, int members, double offset, ThreadScratch& scratch,
                                          common::PhaseClock& clock) {
  const auto& colours = grid_.colours();
  for (std::size_t c = 0; c < colours.size(); ++c) {
    const std::vector<std::uint32_t>& rows = colours[c];
    const auto [first, last] = bases_of(c, member, members);
    for (std::uint32_t k = first; k < last; ++k) process_unit<F>(rows[k], offset, scratch);
    clock.lap(&KernelPhaseTimes::pair_loop);
#pragma omp barrier
    clock.lap(&KernelPhaseTimes::barrier);
  }
}

// After the colours: this step's history table becomes the one to read, rows
// that overflowed are regrown (in unit processing order, so the same for any
// thread count), and the contacts are counted. Serial.
std::uint64_t ColouredCellKernel::finish_evaluation() {
  current_ = 1 - current_;
  ++stamp_;
  std::vector<HistoryEntry> overflow;
  for (const auto& rows : grid_.colours()) {
    for (const std::uint32_t base : rows) {
      overflow.insert(overflow.end(), units_[base].overflow.begin(), units_[base].overflow.end());
    }
  }
  if (!overflow.empty()) grow_history(overflow);
  std::uint64_t contacts = 0;
  for (const UnitScratch& u : units_) contacts += u.contacts;
  counters_.contact_updates += contacts;
  return contacts;
}

template <class F>
StepSample ColouredCellKernel::step_with() {
  using P = KernelPhaseTimes;
  constexpr bool Sample = F::sampled;
  const std::size_t blocks = block_samples_.size();
  // The team of this step: the kernel's threads, or (TeamMode::serial, or
  // adaptive when measured faster) one member that does their work in turn:
  // every unit of a colour in the threads' order, the same step bit for bit,
  // since each particle's force is summed in colour order whatever the split.
  common::TeamStep team(team_policy_, setup_.team, setup_.threads);
  const int members = team.serial() ? 1 : setup_.threads;
  common::ExactTeam exact(members);  // before anything changes
  renumber_stamps_if_needed();

  // With setup_.time_phases, clock reads per step and member: 4 (5 on the
  // member that runs the single) plus 2 per colour, plus 1 on a rebuild step
  // and 1 on a sampled step, and 2 or 3 after the region. The rebuild's own
  // barriers count as rebuild time.
#pragma omp parallel num_threads(members)
  if (!exact.short_team()) {
    const int member = omp_get_thread_num();
    ThreadScratch& scratch = threads_[static_cast<std::size_t>(member)];
    common::PhaseClock clock(setup_.time_phases);
    scratch.max_displacement_squared = kick_drift(range_begin(member, members), range_begin(member + 1, members));
    clock.lap(&P::integration);
#pragma omp barrier
    clock.lap(&P::barrier);
#pragma omp single
    {
      double max_squared = 0.0;
      for (int t = 0; t < members; ++t) {
        max_squared = std::max(max_squared, threads_[static_cast<std::size_t>(t)].max_displacement_squared);
      }
      ++step_;
      ++counters_.steps;
      stale_ = cells_may_be_stale(max_squared);
      clock.lap(&P::integration);
    }
    clock.lap(&P::barrier);
    const double offset = setup_.box.offset(step_, setup_.dt);  // step_ is the new step here
    if (stale_) {
      rebuild(member, members, offset);
      build_pairs(member, members, scratch);
      clock.lap(&P::rebuild);
    }
    evaluate_colours<F>(member, members, offset, scratch, clock);
    if constexpr (Sample) {
      const auto count = static_cast<std::ptrdiff_t>(blocks);
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < count; ++b) sample_block(static_cast<std::size_t>(b));
      clock.lap(&P::sampling);  // with the wait at the loop's end
    }
    if (clock.enabled()) scratch.phase_times = clock.times();
  }
  exact.rethrow_if_short();
  common::PhaseClock clock(setup_.time_phases);
  const std::uint64_t contacts = finish_evaluation();
  clock.lap(&P::net_forces);

  StepSample result;
  if constexpr (Sample) {
    // The blocks (kinetic and profile; their contact virial is zero), then the
    // contact virial per base, in index order.
    result = block_samples_.collect(contacts);
    for (const UnitScratch& u : units_) result.contact_virial += u.sample.contact_virial;
    clock.lap(&P::sampling);
  }
  result.contacts = contacts;
  if (clock.enabled()) {
    KernelPhaseTimes region;
    for (int t = 0; t < members; ++t) region += threads_[static_cast<std::size_t>(t)].phase_times;
    for (const KernelPhase& phase : kKernelPhases) region.*phase.seconds /= members;
    phase_times_ += region;
    phase_times_ += clock.times();
  }
  team.done(counters_);
  return result;
}

// The contact pass of a step at the current positions: forces zeroed (as
// kick_drift leaves them), the same colours, units and pair order.
template <class F>
void ColouredCellKernel::forces_with() {
  common::ExactTeam team(setup_.threads);  // before anything changes
  renumber_stamps_if_needed();
  std::fill(fx_.begin(), fx_.end(), 0.0);
  std::fill(fy_.begin(), fy_.end(), 0.0);
  std::fill(fz_.begin(), fz_.end(), 0.0);
  const double offset = setup_.box.offset(step_, setup_.dt);
#pragma omp parallel num_threads(setup_.threads)
  if (!team.short_team()) {
    const int thread = omp_get_thread_num();
    common::PhaseClock untimed(false);
    evaluate_colours<F>(thread, setup_.threads, offset, threads_[static_cast<std::size_t>(thread)], untimed);
  }
  team.rethrow_if_short();
  finish_evaluation();
}

void ColouredCellKernel::evaluate_forces() {
  with_step_features<contact_events_of<ColouredCellKernel>()>(setup_, false, [&]<class F>() { forces_with<F>(); });
}

StepSample ColouredCellKernel::step(bool sample) {
  return with_step_features<contact_events_of<ColouredCellKernel>()>(setup_, sample,
                                                                     [&]<class F>() { return step_with<F>(); });
}

}  // namespace shearbench
