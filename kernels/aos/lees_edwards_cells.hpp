#pragma once
// A uniform cell grid over the Lees-Edwards box for building neighbour lists in
// O(N). Lengths in units of a (physics/units.hpp).
//
// Cells are at least the list cutoff wide in every direction, so within a z layer
// a particle's neighbours lie in the 3 x 3 block of cells around its own. Across
// the z boundary the image layer is displaced along x by the current offset,
// which is not a whole number of cells: there the x range of candidate cells is
// computed from the shifted interval itself and is 3 or 4 cells wide. Cells are
// numbered z-major (z slowest), so sorting particles by cell makes contiguous
// index ranges into z slabs.

#include <array>
#include <cstdint>
#include <vector>

#include <shearbench/physics/lees_edwards.hpp>

namespace shearbench::aos {

class LeesEdwardsCells {
 public:
  // Throws std::invalid_argument unless the box is wider than 2 cutoffs (one
  // image per pair) and the cutoff is positive.
  LeesEdwardsCells(const LeesEdwardsBox& box, double cutoff);

  [[nodiscard]] std::uint32_t cell_count() const noexcept { return cells_[0] * cells_[1] * cells_[2]; }
  [[nodiscard]] std::array<std::uint32_t, 3> cells_per_side() const noexcept { return cells_; }

  // Cell of a position inside [0, L)^3.
  [[nodiscard]] std::uint32_t cell_of(const Vec3& x) const noexcept;

  // Every cell that may hold a particle within the cutoff of a particle in
  // `cell` at this offset, each listed once (small grids wrap onto themselves),
  // the cell itself included. Replaces the contents of `out`.
  void candidate_cells(std::uint32_t cell, double offset, std::vector<std::uint32_t>& out) const;

 private:
  [[nodiscard]] std::uint32_t index(std::int64_t x, std::int64_t y, std::int64_t z) const noexcept;

  double side_;
  double cutoff_;
  std::array<std::uint32_t, 3> cells_{};
  std::array<double, 3> inverse_width_{};
};

}  // namespace shearbench::aos
