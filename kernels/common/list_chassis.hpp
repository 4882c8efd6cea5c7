#pragma once
// The parts of a Verlet half-list kernel that do not depend on how it stores
// its particles, written once for `aos` (array of structs) and ListSystem
// (struct of arrays: soa, simd, simd-float): the staleness test, the rebuild
// (its parts, run by the threads of a step together or by one thread), the
// scratch size of the pair loop and what the kick reads of the setup.
// Units: physics/units.hpp.
//
// A rebuild is kRebuildParts parts; every thread runs part p (for its slice or
// range) before any runs part p + 1 (range_step.hpp puts a barrier between
// them; rebuild_serially runs each part for every thread in turn):
//   0 bin:    the cell of each particle of the thread's slice (CellSort) and
//             the old storage slot of each of its ids (OldContacts);
//   1 place:  the thread's share of the prefix over (cell, slice); thread 0
//             swaps the particle arrays with their spares;
//   2 move:   the slice's particles from the spares into cell order;
//   3 rows:   the rows of the thread's range (list_rows.hpp), with the
//             history carried over from the old list (or from a loaded
//             state's contacts);
//   4 size:   one thread: where each range's entries start, the list's size;
//   5 join:   the range's row starts, entry rows and entries, and its
//             particles' build references;
//   6 finish: one thread: the pair loop's scratch, then the split of the
//             next ranges (range_split.hpp).
// The cell order, the list and its history are those of the serial rebuild
// for any thread count.
//
// The layout is the kernel's: its particles by storage slot and its parts of
// a rebuild are the concept ChassisLayout below, which the chassis checks by
// static_assert where it calls them (and each layout beside its class). The
// chassis owns the rest of a list kernel's state, which its layouts read as
// their base's: the setup, the cells, the step and the step of the last
// build, the list's CSR row starts and the row of each entry, the thread
// ranges and their split (range_split.hpp), the deferred forces, the block
// samples, the counters and the phase times.

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <vector>

#include <shearbench/kernels/kernel.hpp>
#include <shearbench/physics/list_staleness.hpp>

#include "common/aligned_vector.hpp"
#include "common/block_samples.hpp"
#include "common/cell_sort.hpp"
#include "common/lees_edwards_cells.hpp"
#include "common/list_rows.hpp"
#include "common/old_contacts.hpp"
#include "common/owner_ranges.hpp"
#include "common/phase_clock.hpp"
#include "common/range_split.hpp"
#include "common/range_step.hpp"
#include "common/setup_check.hpp"
#include "common/team_policy.hpp"

namespace shearbench::common {

// Whether a list (or cell structure) built steps_since_build steps ago, with
// skin setup.skin, may miss a contact now, given the largest squared
// non-affine displacement since the build.
[[nodiscard]] inline bool list_may_be_stale_after(const KernelSetup& setup, double max_displacement_squared,
                                                  std::uint64_t steps_since_build) {
  return neighbour_list_may_be_stale_after(max_displacement_squared, steps_since_build, setup.dt, setup.box.shear_rate,
                                           setup.law.contact_distance, setup.skin);
}

// What the kick, drift and wrap of a step read of the setup.
struct KickConstants {
  double dt;
  double kick;  // dt / m, as dt * (1 / m)
  double shear_rate;
  double side;
};

[[nodiscard]] inline KickConstants kick_constants(const KernelSetup& setup) noexcept {
  return {setup.dt, setup.dt * (1.0 / setup.mass), setup.box.shear_rate, setup.box.side};
}

// The most list entries in one sweep of `sweep` rows (sweeps start at
// multiples of it): what the pair loop's per-sweep scratch must hold.
[[nodiscard]] inline std::size_t widest_sweep(const std::vector<std::uint32_t>& row_start, std::size_t sweep) {
  const std::size_t n = row_start.size() - 1;
  std::size_t widest = 0;
  for (std::size_t begin = 0; begin < n; begin += sweep) {
    const std::size_t end = std::min(n, begin + sweep);
    widest = std::max<std::size_t>(widest, row_start[end] - row_start[begin]);
  }
  return widest;
}

// What a layout gives the chassis (the parts at the top of the file):
//   size()                          particles
//   position_of(k), id_of(k)        of storage slot k
//   swap_spares()                   part 1 (thread 0)
//   move_particles(thread)          part 2, with cell_sort_.scatter
//   old_partner(e), old_force(e)    part 3: entry e of the old list, its
//                                   partner and its f (null if not in contact)
//   resize_entries(entries)         part 4
//   join_entries(thread, first)     part 5, from the thread's rows_.rows()
//   finish_rebuild()                part 6, before the chassis splits the ranges
template <class Layout>
concept ChassisLayout = requires(Layout& layout, const Layout& view, std::size_t slot, std::uint32_t entry,
                                 int thread) {
  { view.size() } -> std::convertible_to<std::size_t>;
  { view.position_of(slot) } -> std::convertible_to<Vec3>;
  { view.id_of(slot) } -> std::same_as<std::uint32_t>;
  { layout.swap_spares() } -> std::same_as<void>;
  { layout.move_particles(thread) } -> std::same_as<void>;
  { view.old_partner(entry) } -> std::same_as<std::uint32_t>;
  { view.old_force(entry) } -> std::same_as<const double*>;
  { layout.resize_entries(slot) } -> std::same_as<void>;
  { layout.join_entries(thread, slot) } -> std::same_as<void>;
  { layout.finish_rebuild() } -> std::same_as<void>;
};

// The members a list kernel shares through its own (see the top of the file).
template <class Kernel>
class ListChassis {
 public:
  static constexpr std::size_t kBlock = OwnerRanges::kBlock;  // particles per thread-range and sampling block
  static constexpr std::size_t kSweep = 64;                   // rows per sweep of the pair loop; divides kBlock

  [[nodiscard]] KernelCounters counters() const { return counters_; }
  [[nodiscard]] KernelPhaseTimes phase_times() const { return phase_times_; }
  [[nodiscard]] std::size_t grid_cells() const noexcept { return cells_.cell_count(); }

 protected:
  // Throws std::invalid_argument for a thread count outside [1, max_threads], a
  // negative skin, or a box not wider than 2 (r0 + skin).
  ListChassis(const KernelSetup& setup, std::string_view kernel_name, int max_threads)
      : setup_(checked_setup(setup, kernel_name, max_threads)),
        cells_(setup_.box, list_cutoff(), 0),
        split_(setup_.threads),
        rows_(setup_.threads),
        deferred_(setup_.threads),
        block_samples_(setup_.profile_bins),
        range_results_(setup_.threads) {}

  // The list's reach, r0 + skin: the cells' width and the rows' cutoff.
  [[nodiscard]] double list_cutoff() const noexcept { return setup_.law.contact_distance + setup_.skin; }

  // Thread t owns particles and rows [range_begin(t), range_end(t)): whole
  // blocks, so that every sampling block has one owner and the sweeps
  // (multiples of kSweep) are the same for every thread count.
  [[nodiscard]] std::size_t range_begin(int thread) const noexcept { return split_.ranges().begin(thread); }
  [[nodiscard]] std::size_t range_end(int thread) const noexcept { return split_.ranges().end(thread); }

  // A whole rebuild on the calling thread from a loaded state's contacts
  // (at load: sizes the rebuild's scratch for the kernel's particles).
  void rebuild_serially(double offset, const std::vector<ContactRecord>& history, std::uint64_t step) {
    const std::size_t n = static_cast<Kernel&>(*this).size();
    cell_sort_.resize(setup_.threads, n, cells_.cell_count());
    cell_of_.resize(n);
    spare_cell_of_.resize(n);
    cell_start_.resize(cells_.cell_count() + 1);
    entry_start_.resize(static_cast<std::size_t>(setup_.threads) + 1);
    old_contacts_.use_records(n, history);
    rebuild_serially(offset, step);
  }

  // A whole rebuild on the calling thread from the current list: each part
  // for every thread in turn, the same list as the threads build together.
  void rebuild_serially(double offset, std::uint64_t step) {
    const int threads = setup_.threads;
    for (int part = 0; part < kRebuildParts; ++part) {
      for (int t = 0; t < threads; ++t) rebuild_part(part, t, offset, step);
    }
  }

  // Part `part` of a rebuild (the top of the file) for `thread`.
  void rebuild_part(int part, int thread, double offset, std::uint64_t step) {
    static_assert(ChassisLayout<Kernel>, "a list kernel's layout gives the chassis what ChassisLayout names");
    Kernel& kernel = static_cast<Kernel&>(*this);
    switch (part) {
      case 0: {
        cell_sort_.count(
            thread, cells_, [&](std::size_t k) { return kernel.position_of(k); }, cell_of_.data());
        const std::size_t end = cell_sort_.slice_end(thread);
        for (std::size_t k = cell_sort_.slice_begin(thread); k < end; ++k) {
          old_contacts_.record_slot(k, kernel.id_of(k));
        }
        break;
      }
      case 1:
        cell_sort_.place(thread, cell_start_.data());
        if (thread == 0) kernel.swap_spares();
        break;
      case 2:
        kernel.move_particles(thread);
        break;
      case 3: {
        const auto history_of = [&](std::uint32_t i, std::uint32_t j) {
          const double* force = old_contacts_.find(
              kernel.id_of(i), kernel.id_of(j), row_start_.data(),
              [&](std::uint32_t e) { return kernel.old_partner(e); },
              [&](std::uint32_t e) { return kernel.old_force(e); });
          return force ? *force : ListRows::kNotInContact;
        };
        rows_.build(
            thread, range_begin(thread), range_end(thread), offset, cells_, setup_.box, list_cutoff(), cell_of_.data(),
            cell_start_.data(), [&](std::size_t k) { return Vec3(kernel.position_of(k)); }, history_of);
        break;
      }
      case 4:
        if (thread == 0) size_list();
        break;
      case 5:
        join_rows(thread);
        break;
      default:
        if (thread == 0) {
          kernel.finish_rebuild();
          split_.by_work(row_start_);
          build_step_ = step;
          ++counters_.rebuilds;
          // The next rebuild reads this list.
          old_contacts_.use_list(kernel.size());
        }
        break;
    }
  }

  // One step of the owner ranges (range_step.hpp) by `range_step`, the
  // kernel's Step object, and its bookkeeping: the step count and counters
  // advanced, and on a sampled step the block samples summed in block order,
  // whatever the thread count.
  template <bool Sample, class Step>
  StepSample step_ranges(Step& range_step, std::uint64_t next_step) {
    if constexpr (Sample) block_samples_.reset();
    TeamStep team(team_policy_, setup_.team, setup_.threads);
    const std::uint64_t contacts = step_owner_ranges<Sample>(setup_.threads, team.serial(), range_results_, range_step,
                                                             setup_.time_phases ? &phase_times_ : nullptr);
    team.done(counters_);
    if (setup_.threads > 1) {
      for (int t = 0; t < setup_.threads; ++t)
        split_.add_busy(t, range_results_.busy_seconds[static_cast<std::size_t>(t)]);
    }
    step_ = next_step;
    ++counters_.steps;
    counters_.contact_updates += contacts;
    if constexpr (Sample) {
      PhaseClock clock(setup_.time_phases);  // the serial sum of the block samples
      StepSample sampled = block_samples_.collect(contacts);
      clock.lap(&KernelPhaseTimes::sampling);
      phase_times_ += clock.times();
      return sampled;
    }
    StepSample result;
    result.contacts = contacts;
    return result;
  }

  // The cell grid for this many particles (a dilute box gets wider cells) and
  // the row builder's stencils for it.
  void size_cells(std::size_t particles) {
    cells_ = LeesEdwardsCells(setup_.box, list_cutoff(), particles);
    rows_.size_cells(cells_);
  }

  // Whether the list built at build_step_ may miss a contact at `step`.
  [[nodiscard]] bool list_may_be_stale(double max_displacement_squared, std::uint64_t step) const {
    return list_may_be_stale_after(setup_, max_displacement_squared, step - build_step_);
  }

  KernelSetup setup_;
  LeesEdwardsCells cells_;
  std::uint64_t step_ = 0;
  std::uint64_t build_step_ = 0;            // the step of the last list build
  std::vector<std::uint32_t> row_start_;    // CSR over storage index, size N + 1
  AlignedVector<std::uint32_t> entry_row_;  // the row (storage index) of each entry
  RangeSplit split_;                        // the thread ranges
  ListRows rows_;                           // each thread's rows, during a rebuild
  DeferredForces deferred_;                 // cross-range pair forces
  BlockSamples block_samples_;              // sampled steps' sums, per block
  RangeResults range_results_;              // what the threads of a step hand each other
  KernelCounters counters_;
  KernelPhaseTimes phase_times_;  // of the steps, when setup_.time_phases

  CellSort cell_sort_;
  OldContacts old_contacts_;
  TeamPolicy team_policy_;                    // of setup_.team, from the first step on
  std::vector<std::uint32_t> cell_of_;        // cell of each storage slot
  std::vector<std::uint32_t> spare_cell_of_;  // the binning's, while the particles move
  std::vector<std::uint32_t> cell_start_;     // CSR over cells: the storage range of each cell

 private:
  // Part 4: the entries of the threads' ranges in thread order (the ranges
  // cover [0, n) in order), so that each range's start is a prefix over the
  // threads' entry counts.
  void size_list() {
    Kernel& kernel = static_cast<Kernel&>(*this);
    const int threads = setup_.threads;
    std::size_t at = 0;
    for (int t = 0; t < threads; ++t) {
      entry_start_[static_cast<std::size_t>(t)] = at;
      for (const std::uint32_t length : rows_.rows(t).row_length) at += length;
    }
    entry_start_[static_cast<std::size_t>(threads)] = at;
    row_start_.resize(kernel.size() + 1);
    entry_row_.resize(at);
    kernel.resize_entries(at);
  }

  // Part 5: the CSR row starts and entry rows of thread's range, then the
  // kernel's entries and build references.
  void join_rows(int thread) {
    Kernel& kernel = static_cast<Kernel&>(*this);
    const std::size_t first = range_begin(thread);
    const std::size_t first_entry = entry_start_[static_cast<std::size_t>(thread)];
    const std::vector<std::uint32_t>& lengths = rows_.rows(thread).row_length;
    std::uint32_t* const row_start = row_start_.data();
    std::uint32_t* const entry_row = entry_row_.data();
    if (thread == 0) row_start[0] = 0;
    auto at = static_cast<std::uint32_t>(first_entry);
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      const auto row = static_cast<std::uint32_t>(first + r);
      std::fill(entry_row + at, entry_row + at + lengths[r], row);
      at += lengths[r];
      row_start[first + r + 1] = at;
    }
    kernel.join_entries(thread, first_entry);
  }

  std::vector<std::size_t> entry_start_;  // per thread range, and the total
};
}  // namespace shearbench::common
