#include "cells_coloured/coloured_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/setup_check.hpp"

namespace shearbench::cells_coloured {
namespace {

// Floor division for a possibly negative column.
std::int64_t wraps_of(std::int64_t column, std::int64_t n) noexcept {
  return column >= 0 ? column / n : -((-column + n - 1) / n);
}

// Colour of a base index along y or z.
std::uint32_t index_colour(std::uint32_t k, std::uint32_t n) noexcept {
  if (n % 2 == 1 && k == n - 1) return 2;
  return k % 2;
}

}  // namespace

ColouredGrid::ColouredGrid(const LeesEdwardsBox& box, double reach, std::size_t particles)
    : side_(box.side), reach_(reach) {
  common::check_reach(box, reach);
  n_ = common::grid_cells_per_side(side_, reach, particles, 2);
  width_ = side_ / n_;
  inverse_width_ = n_ / side_;

  std::array<std::vector<std::uint32_t>, 9> by_colour;
  for (std::uint32_t z = 0; z < n_; ++z) {
    for (std::uint32_t y = 0; y < n_; ++y) {
      by_colour[index_colour(z, n_) * 3 + index_colour(y, n_)].push_back(z * n_ + y);
    }
  }
  for (auto& rows : by_colour) {
    if (!rows.empty()) colours_.push_back(std::move(rows));
  }
}

void ColouredGrid::shifted_columns(std::uint32_t cx, double shift_x, std::int64_t& first,
                                   std::int64_t& last) const noexcept {
  // A partner's image x_j + shift_x lies within the reach of x_i in
  // [cx w, (cx + 1) w), so x_j (unwrapped) lies in this interval. The slack
  // covers rounding of the offset, of the positions and of their cells; an
  // extra column only costs distance checks.
  const double slack = 1e-9 * side_;
  const double low = static_cast<double>(cx) * width_ - reach_ - shift_x - slack;
  const double high = static_cast<double>(cx + 1) * width_ + reach_ - shift_x + slack;
  first = static_cast<std::int64_t>(std::floor(low * inverse_width_));
  last = static_cast<std::int64_t>(std::floor(high * inverse_width_));
}

int ColouredGrid::append_wrapped_row_segments(Segment* out, std::uint32_t row, std::int64_t first, std::int64_t last,
                                              double shift_x, double shift_y, double shift_z,
                                              const std::uint32_t* cell_start) const noexcept {
  const auto n = static_cast<std::int64_t>(n_);
  const std::uint32_t row_cell = row * n_;
  int count = 0;
  for (std::int64_t k = first; k <= last;) {
    const std::int64_t wraps = wraps_of(k, n);
    const std::int64_t stop = std::min(last, (wraps + 1) * n - 1);  // last column of this period
    const auto c0 = static_cast<std::uint32_t>(k - wraps * n);
    const auto c1 = static_cast<std::uint32_t>(stop - wraps * n);
    const std::uint32_t begin = cell_start[row_cell + c0];
    const std::uint32_t end = cell_start[row_cell + c1 + 1];
    if (end > begin) {
      out[count++] = {begin, end, shift_x + static_cast<double>(wraps) * side_, shift_y, shift_z};
    }
    k = stop + 1;
  }
  return count;
}

}  // namespace shearbench::cells_coloured
