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
//   3 rows:   the rows of the thread's range, with the history carried over
//             from the old list (or from a loaded state's contacts);
//   4 size:   one thread: where each range's entries start, the list's size;
//   5 join:   the range's row starts, entry rows and entries, and its
//             particles' build references;
//   6 finish: one thread: the split of the next ranges, the pair loop's
//             scratch.
// The cell order, the list and its history are those of the serial rebuild
// for any thread count.
//
// The layout is the kernel's: its particles by storage slot and its parts of
// a rebuild are the concept ChassisLayout below, which the chassis checks by
// static_assert where it calls them (and each layout beside its class).
// Besides, the chassis reads the kernel's setup_ (its KernelSetup),
// build_step_ (the step of the last build), cells_, ranges_, row_start_ and
// entry_row_ (the CSR row starts and the row of each entry) and, for
// step_ranges, step_, counters_, phase_times_, range_results_ (RangeResults)
// and block_samples_ (BlockSamples), as a friend of the kernel.

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <vector>

#include <shearbench/kernels/kernel.hpp>
#include <shearbench/physics/list_staleness.hpp>

#include "common/cell_sort.hpp"
#include "common/lees_edwards_cells.hpp"
#include "common/old_contacts.hpp"
#include "common/owner_ranges.hpp"
#include "common/phase_clock.hpp"
#include "common/range_step.hpp"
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
//   build_rows(thread, offset)      part 3
//   row_lengths(thread)             of the thread's range, after part 3
//   resize_entries(entries)         part 4
//   join_entries(thread, first)     part 5
//   finish_rebuild(step)            part 6
template <class Layout>
concept ChassisLayout = requires(Layout& layout, const Layout& view, std::size_t slot, int thread, double offset,
                                 std::uint64_t step) {
  { view.size() } -> std::convertible_to<std::size_t>;
  { view.position_of(slot) } -> std::convertible_to<Vec3>;
  { view.id_of(slot) } -> std::same_as<std::uint32_t>;
  { layout.swap_spares() } -> std::same_as<void>;
  { layout.move_particles(thread) } -> std::same_as<void>;
  { layout.build_rows(thread, offset) } -> std::same_as<void>;
  { view.row_lengths(thread) } -> std::same_as<const std::vector<std::uint32_t>&>;
  { layout.resize_entries(slot) } -> std::same_as<void>;
  { layout.join_entries(thread, slot) } -> std::same_as<void>;
  { layout.finish_rebuild(step) } -> std::same_as<void>;
};

// The members a list kernel shares through its own (see the top of the file).
template <class Kernel>
class ListChassis {
 protected:
  // A whole rebuild on the calling thread from a loaded state's contacts
  // (at load: sizes the rebuild's scratch for the kernel's particles).
  void rebuild_serially(double offset, const std::vector<ContactRecord>& history, std::uint64_t step) {
    Kernel& kernel = static_cast<Kernel&>(*this);
    const std::size_t n = kernel.size();
    cell_sort_.resize(kernel.setup_.threads, n, kernel.cells_.cell_count());
    cell_of_.resize(n);
    spare_cell_of_.resize(n);
    cell_start_.resize(kernel.cells_.cell_count() + 1);
    entry_start_.resize(static_cast<std::size_t>(kernel.setup_.threads) + 1);
    old_contacts_.use_records(n, history);
    rebuild_serially(offset, step);
  }

  // A whole rebuild on the calling thread from the current list: each part
  // for every thread in turn, the same list as the threads build together.
  void rebuild_serially(double offset, std::uint64_t step) {
    const int threads = static_cast<Kernel&>(*this).setup_.threads;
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
            thread, kernel.cells_, [&](std::size_t k) { return kernel.position_of(k); }, cell_of_.data());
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
      case 3:
        kernel.build_rows(thread, offset);
        break;
      case 4:
        if (thread == 0) size_list();
        break;
      case 5:
        join_rows(thread);
        break;
      default:
        if (thread == 0) {
          kernel.finish_rebuild(step);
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
    Kernel& kernel = static_cast<Kernel&>(*this);
    if constexpr (Sample) kernel.block_samples_.reset();
    TeamStep team(team_policy_, kernel.setup_.team, kernel.setup_.threads);
    const std::uint64_t contacts =
        step_owner_ranges<Sample>(kernel.setup_.threads, team.serial(), kernel.range_results_, range_step,
                                  kernel.setup_.time_phases ? &kernel.phase_times_ : nullptr);
    team.done(kernel.counters_);
    kernel.step_ = next_step;
    ++kernel.counters_.steps;
    kernel.counters_.contact_updates += contacts;
    if constexpr (Sample) {
      PhaseClock clock(kernel.setup_.time_phases);  // the serial sum of the block samples
      StepSample sampled = kernel.block_samples_.collect(contacts);
      clock.lap(&KernelPhaseTimes::sampling);
      kernel.phase_times_ += clock.times();
      return sampled;
    }
    StepSample result;
    result.contacts = contacts;
    return result;
  }

  // Whether the list built at build_step_ may miss a contact at `step`.
  [[nodiscard]] bool list_may_be_stale(double max_displacement_squared, std::uint64_t step) const {
    const Kernel& kernel = static_cast<const Kernel&>(*this);
    return list_may_be_stale_after(kernel.setup_, max_displacement_squared, step - kernel.build_step_);
  }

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
    const int threads = kernel.setup_.threads;
    std::size_t at = 0;
    for (int t = 0; t < threads; ++t) {
      entry_start_[static_cast<std::size_t>(t)] = at;
      for (const std::uint32_t length : kernel.row_lengths(t)) at += length;
    }
    entry_start_[static_cast<std::size_t>(threads)] = at;
    kernel.row_start_.resize(kernel.size() + 1);
    kernel.entry_row_.resize(at);
    kernel.resize_entries(at);
  }

  // Part 5: the CSR row starts and entry rows of thread's range, then the
  // kernel's entries and build references.
  void join_rows(int thread) {
    Kernel& kernel = static_cast<Kernel&>(*this);
    const std::size_t first = kernel.ranges_.begin(thread);
    const std::size_t first_entry = entry_start_[static_cast<std::size_t>(thread)];
    const std::vector<std::uint32_t>& lengths = kernel.row_lengths(thread);
    std::uint32_t* const row_start = kernel.row_start_.data();
    auto* const entry_row = kernel.entry_row_.data();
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
