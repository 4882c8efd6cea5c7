#pragma once
// The parts of a Verlet half-list kernel that do not depend on how it stores
// its particles, written once for `aos` (array of structs) and ListSystem
// (struct of arrays: soa, simd, simd-float): the staleness test, the serial
// rebuild, the binning of a rebuild, the join of rows built per thread range,
// the scratch size of the pair loop and what the kick reads of the setup.
// Units: physics/units.hpp.
//
// The layout is the kernel's. Besides the members setup_ (its KernelSetup)
// and build_step_ (the step of the last list build), a kernel built on
// ListChassis has the three parts of a rebuild, so that threads can share the
// middle one:
//   void begin_rebuild(const std::vector<ContactRecord>& history);  // serial: bin (and sort) the
//                                                                   // particles, index the old contacts
//   void build_rows(int thread, double offset);  // the rows of one thread's range
//   void finish_rebuild(std::uint64_t step);     // serial: join the rows into the list
// and makes ListChassis<itself> a friend, which calls them.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <shearbench/kernels/kernel.hpp>
#include <shearbench/physics/list_staleness.hpp>

#include "common/lees_edwards_cells.hpp"
#include "common/owner_ranges.hpp"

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

// Bins the n storage slots (position(k) of slot k) into the cells: cell_of[k],
// cell_start (size cells + 1, the CSR starts of the cells) and order, a stable
// counting sort by cell: order[cell_start[c]], ... are the slots of cell c in
// ascending storage order.
template <class PositionOf>
void sort_by_cell(const LeesEdwardsCells& cells, std::size_t n, PositionOf&& position,
                  std::vector<std::uint32_t>& cell_of, std::vector<std::uint32_t>& cell_start,
                  std::vector<std::uint32_t>& order) {
  const std::uint32_t cell_count = cells.cell_count();
  cell_of.resize(n);
  for (std::size_t k = 0; k < n; ++k) cell_of[k] = cells.cell_of(position(k));
  cell_start.assign(cell_count + 1, 0);
  for (std::uint32_t c : cell_of) ++cell_start[c + 1];
  for (std::uint32_t c = 0; c < cell_count; ++c) cell_start[c + 1] += cell_start[c];
  order.resize(n);
  std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) order[fill[cell_of[k]]++] = static_cast<std::uint32_t>(k);
}

// The CSR row starts (size n + 1) of a list whose rows were built per thread
// range, and the row of every entry: row_length(t)[r] is the length of row
// ranges.begin(t) + r. The threads' ranges cover [0, n) in order, so the
// entries are the threads' rows concatenated in thread order.
template <class RowLengths, class EntryRows>
void join_rows(std::size_t n, const OwnerRanges& ranges, int threads, RowLengths&& row_length,
               std::vector<std::uint32_t>& row_start, EntryRows& entry_row) {
  row_start.resize(n + 1);
  row_start[0] = 0;
  for (int t = 0; t < threads; ++t) {
    const std::vector<std::uint32_t>& lengths = row_length(t);
    const std::size_t first = ranges.begin(t);
    for (std::size_t r = 0; r < lengths.size(); ++r) row_start[first + r + 1] = row_start[first + r] + lengths[r];
  }
  entry_row.resize(row_start[n]);
  for (std::size_t i = 0; i < n; ++i) {
    std::fill(entry_row.begin() + row_start[i], entry_row.begin() + row_start[i + 1], static_cast<std::uint32_t>(i));
  }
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

// The members a list kernel shares through its own (see the top of the file).
template <class Kernel>
class ListChassis {
 protected:
  // A whole rebuild on the calling thread, the ranges' rows in thread order:
  // the same list as the threads build together.
  void rebuild_serially(double offset, const std::vector<ContactRecord>& history, std::uint64_t step) {
    Kernel& kernel = static_cast<Kernel&>(*this);
    kernel.begin_rebuild(history);
    for (int t = 0; t < kernel.setup_.threads; ++t) kernel.build_rows(t, offset);
    kernel.finish_rebuild(step);
  }

  // Whether the list built at build_step_ may miss a contact at `step`.
  [[nodiscard]] bool list_may_be_stale(double max_displacement_squared, std::uint64_t step) const {
    const Kernel& kernel = static_cast<const Kernel&>(*this);
    return list_may_be_stale_after(kernel.setup_, max_displacement_squared, step - kernel.build_step_);
  }
};

}  // namespace shearbench::common
