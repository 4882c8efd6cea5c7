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

namespace shearbench::common {

// The column 0 .. n - 1 of a position given in cell widths (x / w). Inside
// the box that is its integer part (x == L - tiny can round up to n: the last
// column). Outside, or not finite (a run gone unstable, which the harness
// detects and reports from the saved state), the nearest column: binning must
// never index out of the grid, whatever the position.
[[nodiscard]] inline std::uint32_t clamped_column(double cells, std::uint32_t n) noexcept {
  if (!(cells >= 0.0)) return 0;  // negative or NaN
  if (!(cells < static_cast<double>(n))) return n - 1;
  const auto c = static_cast<std::uint32_t>(cells);
  return c < n ? c : n - 1;
}

// Cells per side of a cubic grid over a box of side L for neighbours within
// `reach`: as many as fit with every cell strictly wider than the reach (the
// factor absorbs rounding, so that a 3-cell stencil is exact), but at most
// kCellsPerParticle cells per particle in all (at least kMinCellCap), and at
// least `minimum`. Without the cap a dilute box would hold cells in proportion
// to its empty volume (phi = 1e-6, N = 256: 1e9 cells); a wider cell only adds
// candidate pairs, never loses one. Boxes at phi above about 0.05 (r0 = 2 a,
// skin 0.3 a) are below the cap and keep the finest grid.
inline constexpr double kCellsPerParticle = 8.0;
inline constexpr double kMinCellCap = 4096.0;
[[nodiscard]] std::uint32_t grid_cells_per_side(double side, double reach, std::size_t particles,
                                                std::uint32_t minimum);

class LeesEdwardsCells {
 public:
  // Throws std::invalid_argument unless the box is wider than 2 cutoffs (one
  // image per pair) and the cutoff is positive. The grid is sized for
  // `particles` (grid_cells_per_side).
  LeesEdwardsCells(const LeesEdwardsBox& box, double cutoff, std::size_t particles);

  [[nodiscard]] std::uint32_t cell_count() const noexcept { return cells_[0] * cells_[1] * cells_[2]; }
  [[nodiscard]] std::array<std::uint32_t, 3> cells_per_side() const noexcept { return cells_; }

  // Cell of a position inside [0, L)^3; any other position (outside, or not
  // finite) gets the nearest cell in range.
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

}  // namespace shearbench::common
