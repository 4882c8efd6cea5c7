#pragma once
// The one builder of a list kernel's rows (part 3 of a rebuild,
// list_chassis.hpp), for aos and ListSystem alike: for each particle i of a
// thread's range, in storage order, its partners j > i within r0 + skin, in
// ascending storage order, each with its history carried over from the old
// list (or NaN: not in contact). Lengths in a (physics/units.hpp).
//
// Storage is in cell order, so a cell is a contiguous storage range and a run
// of consecutive candidate cells is one range. The members of a cell's
// candidate cells are copied once per cell into contiguous arrays, so that the
// distances from each particle to those above it are one vector loop. The runs
// of the cells away from the z boundary do not depend on the Lees-Edwards
// offset and are computed once per grid (size_cells); those of the two layers
// at the z boundary move with the offset and are computed at every rebuild.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <shearbench/physics/lees_edwards.hpp>
#include <shearbench/physics/pair_update.hpp>

#include "common/aligned_vector.hpp"
#include "common/lees_edwards_cells.hpp"

namespace shearbench::common {

class ListRows {
 public:
  // What a thread's rows hold until the chassis joins them into the list.
  struct Rows {
    std::vector<std::uint32_t> partner;     // the rows' partners, concatenated
    std::vector<double> history;            // f, or NaN when not in contact
    std::vector<std::uint32_t> row_length;  // entries per row
  };

  static constexpr double kNotInContact = std::numeric_limits<double>::quiet_NaN();

  explicit ListRows(int threads) : scratch_(static_cast<std::size_t>(threads)) {}

  [[nodiscard]] const Rows& rows(int thread) const noexcept { return scratch_[static_cast<std::size_t>(thread)].rows; }

  // The offset-free candidate runs of the interior cells of this grid.
  void size_cells(const LeesEdwardsCells& cells) {
    stencil_runs_.clear();
    const auto per_side = cells.cells_per_side();
    const std::uint32_t layer = per_side[0] * per_side[1];
    const std::uint32_t cell_count = cells.cell_count();
    stencil_start_.assign(cell_count + 1, 0);
    std::vector<std::uint32_t> candidates;
    std::vector<CellRun> runs;
    for (std::uint32_t c = 0; c < cell_count; ++c) {
      const std::uint32_t z = c / layer;
      if (z > 0 && z + 1 < per_side[2]) {
        cells.candidate_cells(c, 0.0, candidates);
        merge_runs(candidates, runs);
        stencil_runs_.insert(stencil_runs_.end(), runs.begin(), runs.end());
      }
      stencil_start_[c + 1] = static_cast<std::uint32_t>(stencil_runs_.size());
    }
  }

  // The rows of storage slots [first, last) for `thread`: cell_of and
  // cell_start the sorted storage's cells, position_of(k) a slot's position,
  // history_of(i, j) the old list's f of the pair (i, j), or NaN.
  template <class PositionOf, class HistoryOf>
  void build(int thread, std::size_t first, std::size_t last, double offset, const LeesEdwardsCells& cells,
             const LeesEdwardsBox& box, double cutoff, const std::uint32_t* cell_of, const std::uint32_t* cell_start,
             PositionOf&& position_of, HistoryOf&& history_of) {
    Scratch& scratch = scratch_[static_cast<std::size_t>(thread)];
    Rows& rows = scratch.rows;
    rows.partner.clear();
    rows.history.clear();
    rows.row_length.assign(last - first, 0);
    const double cutoff_squared = cutoff * cutoff;
    const double side = box.side, inverse_side = 1.0 / side;
    std::uint32_t candidates_of = cells.cell_count();  // none yet
    std::size_t candidates = 0;
    for (std::size_t i = first; i < last; ++i) {
      if (cell_of[i] != candidates_of) {
        candidates_of = cell_of[i];
        candidates = gather_candidates(scratch, candidates_of, offset, cells, cell_start, position_of);
      }
      const auto above = static_cast<std::size_t>(
          std::upper_bound(scratch.index.begin(), scratch.index.begin() + static_cast<std::ptrdiff_t>(candidates),
                           static_cast<std::uint32_t>(i)) -
          scratch.index.begin());
      const Vec3 position = position_of(i);
      const double xi = position.x(), yi = position.y(), zi = position.z();
      const double* __restrict cx = scratch.x.data();
      const double* __restrict cy = scratch.y.data();
      const double* __restrict cz = scratch.z.data();
      double* __restrict r_squared = scratch.r_squared.data();
#pragma GCC ivdep
      for (std::size_t m = above; m < candidates; ++m) {
        double ddx = cx[m] - xi, ddy = cy[m] - yi, ddz = cz[m] - zi;
        (void)pair::minimum_image<true>(ddx, ddy, ddz, side, inverse_side, offset);
        r_squared[m] = ddx * ddx + ddy * ddy + ddz * ddz;
      }
      // Branch-free: the in/out test is unpredictable.
      std::uint32_t found = 0;
      for (std::size_t m = above; m < candidates; ++m) {
        scratch.found[found] = scratch.index[m];
        found += r_squared[m] < cutoff_squared ? 1u : 0u;
      }
      for (std::uint32_t m = 0; m < found; ++m) {
        const std::uint32_t j = scratch.found[m];
        rows.partner.push_back(j);
        rows.history.push_back(history_of(static_cast<std::uint32_t>(i), j));
      }
      rows.row_length[i - first] = found;
    }
  }

 private:
  using CellRun = std::pair<std::uint32_t, std::uint32_t>;  // cells [first, second)

  struct Scratch {
    Rows rows;
    std::vector<std::uint32_t> candidates;                        // cells
    std::vector<CellRun> runs;                                    // the same, merged
    std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;  // their storage ranges
    // Members of the candidate cells: storage slot, position, r^2 to one particle.
    std::vector<std::uint32_t> index;
    AlignedVector<double> x, y, z, r_squared;
    std::vector<std::uint32_t> found;  // partners of one row
  };

  // Sorts a list of cells and merges it into runs of consecutive cells.
  // Mostly in order already (z, y, x): typically 9 runs of 3 cells. Repeats
  // (candidate_cells lists each cell once; kept out here all the same) would
  // list a pair twice.
  static void merge_runs(std::vector<std::uint32_t>& cells, std::vector<CellRun>& runs) {
    if (!std::is_sorted(cells.begin(), cells.end())) std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    runs.clear();
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (k > 0 && cells[k] == cells[k - 1] + 1) {
        runs.back().second = cells[k] + 1;
      } else {
        runs.emplace_back(cells[k], cells[k] + 1);
      }
    }
  }

  // The members of cell's candidate cells into the scratch, in ascending
  // storage order; returns how many.
  template <class PositionOf>
  std::size_t gather_candidates(Scratch& scratch, std::uint32_t cell, double offset, const LeesEdwardsCells& cells,
                                const std::uint32_t* cell_start, PositionOf&& position_of) {
    const CellRun* runs_begin;
    const CellRun* runs_end;
    if (stencil_start_[cell] < stencil_start_[cell + 1]) {
      runs_begin = stencil_runs_.data() + stencil_start_[cell];
      runs_end = stencil_runs_.data() + stencil_start_[cell + 1];
    } else {
      // A layer next to a Lees-Edwards boundary: its stencil moves with the offset.
      cells.candidate_cells(cell, offset, scratch.candidates);
      merge_runs(scratch.candidates, scratch.runs);
      runs_begin = scratch.runs.data();
      runs_end = runs_begin + scratch.runs.size();
    }
    scratch.ranges.clear();
    std::size_t candidates = 0;
    for (const CellRun* r = runs_begin; r != runs_end; ++r) {
      scratch.ranges.emplace_back(cell_start[r->first], cell_start[r->second]);
      candidates += cell_start[r->second] - cell_start[r->first];
    }
    if (scratch.index.size() < candidates) {
      scratch.index.resize(candidates);
      scratch.found.resize(candidates);
      for (AlignedVector<double>* a : {&scratch.x, &scratch.y, &scratch.z, &scratch.r_squared}) a->resize(candidates);
    }
    std::size_t at = 0;
    for (const auto& [begin, end] : scratch.ranges) {
      for (std::uint32_t j = begin; j < end; ++j, ++at) {
        const Vec3 position = position_of(j);
        scratch.index[at] = j;
        scratch.x[at] = position.x();
        scratch.y[at] = position.y();
        scratch.z[at] = position.z();
      }
    }
    return candidates;
  }

  // Candidate-cell runs of every cell away from the z boundary (CSR by cell;
  // empty for the boundary layers).
  std::vector<std::uint32_t> stencil_start_;
  std::vector<CellRun> stencil_runs_;
  std::vector<Scratch> scratch_;  // per thread
};

}  // namespace shearbench::common
