#pragma once
// The cell grid of the `cells-coloured` kernel: cells, rows of cells along x,
// the colouring of the rows, and the Lees-Edwards-aware x stencil. Lengths in
// units of a (physics/units.hpp).
//
// Cells. n^3 cubic cells of width w = L / n >= reach (r0 + skin), numbered with
// x fastest, then y, then z. Particles are stored in cell order, so the cells of
// one row (fixed y and z, all x) hold one contiguous run of storage slots, and
// any run of consecutive cells of a row is one contiguous range of slots.
//
// Rows and the Lees-Edwards shift. The Lees-Edwards image of the cell above is
// displaced along x, the direction of the rows, so a work unit that always
// owns whole rows never needs colouring along x: the shifted stencil across the
// z boundary (3 or 4 x cells, at any offset) stays inside rows the unit owns.
// Within a z layer, and between interior layers, the x stencil of a cell in
// column cx is the aligned columns cx - 1 .. cx + 1; across the z boundary it
// is computed from the shifted interval itself (shifted_columns below).
//
// Colouring. See coloured_cell_kernel.hpp for the whole argument. The base row
// (y, z) owns the 2 x 2 block of rows {y, y + 1} x {z, z + 1} (indices mod n);
// two bases whose y (or z) indices have the same colour, and differ, own
// disjoint blocks. Colour of an index k along y or z: k mod 2, except that for
// odd n the last index n - 1 gets colour 2 (its block wraps onto index 0, which
// has colour 0). The colour of a base is (colour of z) * 3 + (colour of y): 4
// colours for even n, 9 for odd n.

#include <cstdint>
#include <vector>

#include <shearbench/physics/lees_edwards.hpp>

#include "common/lees_edwards_cells.hpp"

namespace shearbench::cells_coloured {

// A run of consecutive storage slots [begin, end) and the vector to add to the
// positions stored there to get the image that the stencil sees.
struct Segment {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
  double shift_x = 0.0;
  double shift_y = 0.0;
  double shift_z = 0.0;
};

// At most this many segments come from one call of append_row_segments: up to
// 5 columns of a row (a shifted stencil), split where the columns wrap.
inline constexpr int kMaxSegmentsPerRow = 4;

class ColouredGrid {
 public:
  // Throws std::invalid_argument unless reach > 0 and L > 2 reach (two cells per
  // side and one image per pair). Sized for `particles` (common::grid_cells_per_side,
  // at least 2 per side; the colouring takes either parity).
  ColouredGrid(const LeesEdwardsBox& box, double reach, std::size_t particles);

  [[nodiscard]] std::uint32_t per_side() const noexcept { return n_; }
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return n_ * n_ * n_; }
  [[nodiscard]] std::uint32_t row_count() const noexcept { return n_ * n_; }
  [[nodiscard]] double width() const noexcept { return width_; }

  // Cell of a position inside [0, L)^3; any other position (outside, or not
  // finite) gets the nearest cell in range.
  [[nodiscard]] std::uint32_t cell_of(double x, double y, double z) const noexcept {
    return (column(z) * n_ + column(y)) * n_ + column(x);
  }

  // Base rows (index z * n + y) of every non-empty colour, in processing order;
  // within a colour in ascending row index, so a colour's bases in one z layer
  // are consecutive.
  [[nodiscard]] const std::vector<std::vector<std::uint32_t>>& colours() const noexcept { return colours_; }

  // Columns first .. last (unwrapped, may lie outside 0 .. n - 1) of the row
  // across the z boundary that may hold a partner, seen through the image
  // displaced by shift_x along x, of a particle in column cx.
  void shifted_columns(std::uint32_t cx, double shift_x, std::int64_t& first, std::int64_t& last) const noexcept;

  // Appends to `out` the segments of row `row` for unwrapped columns first ..
  // last: consecutive columns with the same wrap count form one segment, whose
  // x shift is shift_x + (wrap count) L; y and z shifts are passed through.
  // `cell_start` has cell_count() + 1 entries. Returns the number appended
  // (empty segments are skipped).
  int append_row_segments(Segment* out, std::uint32_t row, std::int64_t first, std::int64_t last, double shift_x,
                          double shift_y, double shift_z, const std::uint32_t* cell_start) const noexcept {
    if (first >= 0 && last < static_cast<std::int64_t>(n_)) {  // no wrap: the common case
      const std::uint32_t begin = cell_start[row * n_ + static_cast<std::uint32_t>(first)];
      const std::uint32_t end = cell_start[row * n_ + static_cast<std::uint32_t>(last) + 1];
      if (end == begin) return 0;
      *out = {begin, end, shift_x, shift_y, shift_z};
      return 1;
    }
    return append_wrapped_row_segments(out, row, first, last, shift_x, shift_y, shift_z, cell_start);
  }

 private:
  int append_wrapped_row_segments(Segment* out, std::uint32_t row, std::int64_t first, std::int64_t last,
                                  double shift_x, double shift_y, double shift_z,
                                  const std::uint32_t* cell_start) const noexcept;

  // Never out of range, for any x (common::clamped_column).
  [[nodiscard]] std::uint32_t column(double x) const noexcept { return common::clamped_column(x * inverse_width_, n_); }

  double side_;
  double reach_;
  std::uint32_t n_ = 0;
  double width_ = 0.0;
  double inverse_width_ = 0.0;
  std::vector<std::vector<std::uint32_t>> colours_;
};

}  // namespace shearbench::cells_coloured
