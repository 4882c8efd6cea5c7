// The rebuild's parallel counting sort by cell (kernels/common/cell_sort.hpp)
// against the serial stable counting sort it replaces, slot for slot, on 1 to
// 5 slices, run part by part on one thread and by the threads of a parallel
// region with a barrier between the parts. Units: a (physics/units.hpp).

#include <omp.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/cell_sort.hpp"
#include "common/lees_edwards_cells.hpp"

namespace shearbench {
namespace {

struct Sorted {
  std::vector<std::uint32_t> cell_of;     // per slot
  std::vector<std::uint32_t> cell_start;  // CSR over cells
  std::vector<std::uint32_t> order;       // order[place] = slot
};

// The serial stable counting sort: the members of a cell in ascending slot order.
Sorted serial_sort(const common::LeesEdwardsCells& cells, const std::vector<Vec3>& position) {
  const std::size_t n = position.size();
  Sorted s;
  s.cell_of.resize(n);
  for (std::size_t k = 0; k < n; ++k) s.cell_of[k] = cells.cell_of(position[k]);
  s.cell_start.assign(cells.cell_count() + 1, 0);
  for (const std::uint32_t c : s.cell_of) ++s.cell_start[c + 1];
  for (std::uint32_t c = 0; c < cells.cell_count(); ++c) s.cell_start[c + 1] += s.cell_start[c];
  std::vector<std::uint32_t> next(s.cell_start.begin(), s.cell_start.end() - 1);
  s.order.resize(n);
  for (std::size_t k = 0; k < n; ++k) s.order[next[s.cell_of[k]]++] = static_cast<std::uint32_t>(k);
  return s;
}

// CellSort's three parts for `slices` slices, on that many threads of a
// parallel region or (in_region false) each part for every slice in turn.
Sorted parallel_sort(const common::LeesEdwardsCells& cells, const std::vector<Vec3>& position, int slices,
                     bool in_region) {
  const std::size_t n = position.size();
  common::CellSort sort;
  sort.resize(slices, n, cells.cell_count());
  Sorted s;
  s.cell_of.assign(n, 0);
  s.cell_start.assign(cells.cell_count() + 1, 0);
  // Out of range, so that a slot the scatter misses shows.
  s.order.assign(n, static_cast<std::uint32_t>(n));
  const auto position_of = [&](std::size_t k) { return position[k]; };
  const auto move = [&](std::size_t k, std::uint32_t place, std::uint32_t cell) {
    EXPECT_EQ(cell, s.cell_of[k]);
    s.order[place] = static_cast<std::uint32_t>(k);
  };
  if (!in_region) {
    for (int t = 0; t < slices; ++t) sort.count(t, cells, position_of, s.cell_of.data());
    for (int t = 0; t < slices; ++t) sort.place(t, s.cell_start.data());
    for (int t = 0; t < slices; ++t) sort.scatter(t, s.cell_of.data(), move);
    return s;
  }
  std::vector<std::vector<std::uint32_t>> order_of(static_cast<std::size_t>(slices));
#pragma omp parallel num_threads(slices)
  {
    const int t = omp_get_thread_num();
    if (omp_get_num_threads() == slices) {
      sort.count(t, cells, position_of, s.cell_of.data());
#pragma omp barrier
      sort.place(t, s.cell_start.data());
#pragma omp barrier
      // Distinct places from each slice (no assertion inside the region).
      sort.scatter(t, s.cell_of.data(), [&](std::size_t k, std::uint32_t place, std::uint32_t /*cell*/) {
        s.order[place] = static_cast<std::uint32_t>(k);
      });
    }
  }
  return s;
}

TEST(CellSort, EverySliceCountGivesTheSerialStableCountingSortSlotForSlot) {
  std::mt19937_64 random(20261217);
  // A dense box (several slots per cell) and a sparse one (empty cells, fewer
  // slots than some slices' share of the cells), and a handful of slots.
  const struct {
    std::size_t particles;
    double side;
  } boxes[] = {{3000, 16.0}, {200, 40.0}, {3, 12.0}};
  for (const auto& b : boxes) {
    const LeesEdwardsBox box{b.side, 0.01};
    const common::LeesEdwardsCells cells(box, 2.3, b.particles);
    std::uniform_real_distribution<double> uniform(0.0, b.side);
    std::vector<Vec3> position(b.particles);
    for (Vec3& x : position) x = Vec3(uniform(random), uniform(random), uniform(random));
    // Clustered in part, so that some cells hold many slots from every slice.
    for (std::size_t k = 0; k < b.particles / 4; ++k) position[k] = Vec3(0.5, 0.5, 0.5 + 1e-3 * double(k % 7));
    const Sorted expected = serial_sort(cells, position);
    for (int slices = 1; slices <= 5; ++slices) {
      for (const bool in_region : {false, true}) {
        SCOPED_TRACE("N = " + std::to_string(b.particles) + ", " + std::to_string(slices) + " slices" +
                     (in_region ? ", parallel region" : ", one thread"));
        const Sorted got = parallel_sort(cells, position, slices, in_region);
        EXPECT_EQ(got.cell_of, expected.cell_of);
        EXPECT_EQ(got.cell_start, expected.cell_start);
        EXPECT_EQ(got.order, expected.order);
      }
    }
  }
}

}  // namespace
}  // namespace shearbench
