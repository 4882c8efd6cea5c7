#pragma once
// The stable counting sort of a rebuild by cell, in three parts that the
// threads of a parallel region run one after another with a barrier between
// them (or one thread runs for every thread in turn, list_chassis.hpp):
//   count(t):   the cell of each slot of thread t's slice, and the slice's
//               count per cell;
//   place(t):   for the cells of thread t's share of the grid, where each
//               slice's members of each cell go: the prefix over (cell, slice)
//               in that order;
//   scatter(t): each slot of thread t's slice to its place, in ascending order.
// Slices are contiguous and ascending, so the members of a cell come out in
// ascending storage order for any thread count: the result is the serial
// stable counting sort, slot for slot. The counts are a cells x threads table,
// so a thread's part of the prefix is O(cells) whatever the thread count.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "common/lees_edwards_cells.hpp"

namespace shearbench::common {

class CellSort {
 public:
  // For this many threads and slots into a grid of this many cells (at load).
  void resize(int threads, std::size_t slots, std::uint32_t cells) {
    threads_ = static_cast<std::size_t>(threads);
    slots_ = slots;
    cells_ = cells;
    counts_.resize(threads_);
    below_.resize(threads_);
    for (std::vector<std::uint32_t>& c : counts_) c.assign(cells, 0);
    for (std::vector<std::uint32_t>& b : below_) b.assign(threads_, 0);
  }

  // Thread t's slice of the slots and share of the cells.
  [[nodiscard]] std::size_t slice_begin(int thread) const noexcept {
    return slots_ * static_cast<std::size_t>(thread) / threads_;
  }
  [[nodiscard]] std::size_t slice_end(int thread) const noexcept { return slice_begin(thread + 1); }
  [[nodiscard]] std::uint32_t cells_begin(std::size_t thread) const noexcept {
    return static_cast<std::uint32_t>(std::uint64_t{cells_} * thread / threads_);
  }

  // cell_of[k] = the cell of position(k) for the slots of thread t's slice,
  // and their counts per cell.
  template <class PositionOf>
  void count(int thread, const LeesEdwardsCells& cells, PositionOf&& position, std::uint32_t* cell_of) {
    const auto t = static_cast<std::size_t>(thread);
    std::vector<std::uint32_t>& counts = counts_[t];
    std::fill(counts.begin(), counts.end(), 0u);
    const std::size_t end = slice_end(thread);
    for (std::size_t k = slice_begin(thread); k < end; ++k) {
      const std::uint32_t c = cells.cell_of(position(k));
      cell_of[k] = c;
      ++counts[c];
    }
    // The slice's members of the cells below each thread's share, so that
    // place() needs no second pass over the table to find where its share
    // starts.
    std::vector<std::uint32_t>& below = below_[t];
    std::uint32_t sum = 0;
    std::size_t share = 0;
    for (std::uint32_t c = 0; c < cells_ && share < threads_; ++c) {
      while (share < threads_ && cells_begin(share) == c) below[share++] = sum;
      sum += counts[c];
    }
    while (share < threads_) below[share++] = sum;
  }

  // cell_start[c] for the cells of thread t's share (cell_start[cells] by the
  // last thread), and each slice's first place in each of them.
  void place(int thread, std::uint32_t* cell_start) {
    const auto t = static_cast<std::size_t>(thread);
    std::uint32_t at = 0;
    for (const std::vector<std::uint32_t>& b : below_) at += b[t];
    const std::uint32_t end = cells_begin(t + 1);
    for (std::uint32_t c = cells_begin(t); c < end; ++c) {
      cell_start[c] = at;
      for (std::vector<std::uint32_t>& counts : counts_) {
        const std::uint32_t members = counts[c];
        counts[c] = at;
        at += members;
      }
    }
    if (t + 1 == threads_) cell_start[cells_] = at;
  }

  // move(k, place, cell) for the slots k of thread t's slice, ascending;
  // cell_of as count() wrote it.
  template <class Move>
  void scatter(int thread, const std::uint32_t* cell_of, Move&& move) {
    std::vector<std::uint32_t>& next = counts_[static_cast<std::size_t>(thread)];
    const std::size_t end = slice_end(thread);
    for (std::size_t k = slice_begin(thread); k < end; ++k) {
      const std::uint32_t c = cell_of[k];
      move(k, next[c]++, c);
    }
  }

 private:
  std::size_t threads_ = 1;
  std::size_t slots_ = 0;
  std::uint32_t cells_ = 0;
  std::vector<std::vector<std::uint32_t>> counts_;  // [slice][cell]: counts, then next places
  std::vector<std::vector<std::uint32_t>> below_;   // [slice][share]
};

}  // namespace shearbench::common
