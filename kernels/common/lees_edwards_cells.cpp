#include "common/lees_edwards_cells.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/setup_check.hpp"

namespace shearbench::common {
namespace {

std::int64_t wrap_index(std::int64_t c, std::uint32_t n) noexcept {
  const auto m = static_cast<std::int64_t>(n);
  c %= m;
  return c < 0 ? c + m : c;
}

}  // namespace

std::uint32_t grid_cells_per_side(double side, double reach, std::size_t particles, std::uint32_t minimum) {
  const double finest = std::floor(side / (reach * (1.0 + 1e-10)));
  const double cap = std::floor(std::cbrt(std::max(kMinCellCap, kCellsPerParticle * static_cast<double>(particles))));
  return static_cast<std::uint32_t>(std::max(static_cast<double>(minimum), std::min(finest, cap)));
}

LeesEdwardsCells::LeesEdwardsCells(const LeesEdwardsBox& box, double cutoff, std::size_t particles)
    : side_(box.side), cutoff_(cutoff) {
  check_reach(box, cutoff);
  const std::uint32_t n = grid_cells_per_side(side_, cutoff, particles, 1);
  cells_ = {n, n, n};
  for (int d = 0; d < 3; ++d) inverse_width_[d] = static_cast<double>(cells_[d]) / side_;
}

std::uint32_t LeesEdwardsCells::index(std::int64_t x, std::int64_t y, std::int64_t z) const noexcept {
  return static_cast<std::uint32_t>((z * cells_[1] + y) * cells_[0] + x);
}

std::uint32_t LeesEdwardsCells::cell_of(const Vec3& x) const noexcept {
  std::array<std::int64_t, 3> c{};
  for (int d = 0; d < 3; ++d) c[d] = clamped_column(x[d] * inverse_width_[d], cells_[d]);
  return index(c[0], c[1], c[2]);
}

void LeesEdwardsCells::candidate_cells(std::uint32_t cell, double offset, std::vector<std::uint32_t>& out) const {
  out.clear();
  const std::int64_t cx = cell % cells_[0];
  const std::int64_t cy = (cell / cells_[0]) % cells_[1];
  const std::int64_t cz = cell / (cells_[0] * cells_[1]);
  const double width_x = side_ / cells_[0];
  // Slack on the shifted x interval so that rounding of offset / width cannot drop
  // a cell at the edge; an extra candidate cell costs only distance checks.
  const double slack = 1e-9 * side_;
  // At least 5 cells per side keep the (at most 5-cell) ranges free of repeats.
  const bool may_repeat = *std::min_element(cells_.begin(), cells_.end()) < 5;
  auto add = [&out, may_repeat](std::uint32_t c) {
    if (!may_repeat || std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  };
  for (std::int64_t dz = -1; dz <= 1; ++dz) {
    const std::int64_t z = cz + dz;
    // image: +1 when the neighbour layer is the image above (displaced by +offset),
    // -1 below (displaced by -offset), 0 inside the cell.
    const int image = z < 0 ? -1 : (z >= static_cast<std::int64_t>(cells_[2]) ? 1 : 0);
    // A partner's image lies at x_j + image * offset within the cutoff of
    // x_i in [cx w, (cx + 1) w), so x_j is in this interval (mod L).
    const double shift = image * offset;
    const double low = static_cast<double>(cx) * width_x - cutoff_ - shift - slack;
    const double high = static_cast<double>(cx + 1) * width_x + cutoff_ - shift + slack;
    const auto x_first = static_cast<std::int64_t>(std::floor(low * inverse_width_[0]));
    const auto x_last = static_cast<std::int64_t>(std::floor(high * inverse_width_[0]));
    const std::int64_t zw = wrap_index(z, cells_[2]);
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      const std::int64_t yw = wrap_index(cy + dy, cells_[1]);
      for (std::int64_t x = x_first; x <= x_last; ++x) add(index(wrap_index(x, cells_[0]), yw, zw));
    }
  }
}

}  // namespace shearbench::common
