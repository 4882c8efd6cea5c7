// The random (disordered) initial packing: an ideal gas quenched to the
// nearest minimum of a soft-sphere energy at the target volume fraction
// (packing.hpp states what it guarantees). Lengths in a; the relaxation runs in
// its own units (stiffness 1, mass 1), which only set its step.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include <shearbench/io/progress.hpp>
#include <shearbench/harness/packing.hpp>

#include "packing_random.hpp"

namespace shearbench {
namespace {

using packing_detail::periodic_delta;
using packing_detail::uniform01;
using packing_detail::wrap_into_box;

// A cell list rebuilt from scratch (a counting sort by cell) before every
// force evaluation, so particles may move any distance between builds. Cells
// are at least `reach` wide and at most about one per particle; below 3 per
// side the 27-cell stencil would meet a cell twice, so the grid is then one
// cell and every pair is visited.
class PairCells {
 public:
  PairCells(double side, double reach, std::size_t particles) : side_(side) {
    const double by_width = std::floor(side / reach);
    const double by_count = std::ceil(std::cbrt(static_cast<double>(particles)));
    per_side_ = static_cast<int>(std::max(1.0, std::min(by_width, by_count)));
    if (per_side_ < 3) per_side_ = 1;
    const auto cells = static_cast<std::size_t>(per_side_) * per_side_ * per_side_;
    start_.assign(cells + 1, 0);
    members_.resize(particles);
    cell_of_.resize(particles);
  }

  void build(const std::vector<Vec3>& position) {
    std::fill(start_.begin(), start_.end(), 0);
    for (std::size_t p = 0; p < position.size(); ++p) {
      cell_of_[p] = cell_index(position[p]);
      ++start_[cell_of_[p] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    std::vector<std::size_t> next(start_.begin(), start_.end() - 1);
    for (std::size_t p = 0; p < position.size(); ++p) members_[next[cell_of_[p]]++] = static_cast<std::uint32_t>(p);
  }

  // Calls pair(i, j) once for every unordered pair in the same or adjacent
  // cells: a cell with itself (j after i) and with its 13 forward neighbours.
  template <class Pair>
  void for_each_pair(Pair&& pair) const {
    const int n = per_side_;
    for (int cz = 0; cz < n; ++cz) {
      for (int cy = 0; cy < n; ++cy) {
        for (int cx = 0; cx < n; ++cx) {
          const std::size_t c = index_of(cx, cy, cz);
          for (std::size_t a = start_[c]; a < start_[c + 1]; ++a) {
            for (std::size_t b = a + 1; b < start_[c + 1]; ++b) pair(members_[a], members_[b]);
          }
          if (n == 1) continue;
          for (const auto& offset : kForward) {
            const std::size_t d =
                index_of((cx + offset[0] + n) % n, (cy + offset[1] + n) % n, (cz + offset[2] + n) % n);
            for (std::size_t a = start_[c]; a < start_[c + 1]; ++a) {
              for (std::size_t b = start_[d]; b < start_[d + 1]; ++b) pair(members_[a], members_[b]);
            }
          }
        }
      }
    }
  }

 private:
  // Half of the 26 neighbour offsets, one of each pair +d, -d. With 3 or more
  // cells per side, +d and -d name different cells, so each adjacent pair of
  // cells is met once.
  static constexpr int kForward[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0}, {-1, -1, 1},
                                          {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1}, {1, 0, 1},
                                          {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};

  [[nodiscard]] std::size_t index_of(int cx, int cy, int cz) const {
    return (static_cast<std::size_t>(cz) * per_side_ + static_cast<std::size_t>(cy)) * per_side_ +
           static_cast<std::size_t>(cx);
  }
  [[nodiscard]] std::size_t cell_index(const Vec3& x) const {
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>(x[k] / side_ * per_side_), 0, per_side_ - 1);
    return index_of(c[0], c[1], c[2]);
  }

  double side_;
  int per_side_ = 1;
  std::vector<std::size_t> start_;  // members_[start_[c], start_[c + 1]) are in cell c
  std::vector<std::uint32_t> members_;
  std::vector<std::size_t> cell_of_;
};

struct Forces {
  std::size_t overlapping_pairs = 0;
  double overlap_sum = 0.0;      // of sigma - r over the overlapping pairs
  double largest_overlap = 0.0;  // of sigma - r
  double largest_force = 0.0;    // of one particle's net force
};

// Harmonic repulsion of stiffness 1 between pairs closer than sigma: the net
// force on each particle into `force`.
Forces soft_sphere_forces(const std::vector<Vec3>& position, double side, double sigma, const PairCells& cells,
                          std::vector<Vec3>& force) {
  std::fill(force.begin(), force.end(), Vec3::Zero());
  Forces result;
  const double sigma_squared = sigma * sigma;
  cells.for_each_pair([&](std::uint32_t i, std::uint32_t j) {
    const Vec3 d = periodic_delta(position[j] - position[i], side);
    const double r_squared = d.squaredNorm();
    // Coincident centres (probability zero for random doubles) have no
    // direction; their neighbours push them apart.
    if (r_squared >= sigma_squared || r_squared == 0.0) return;
    const double r = std::sqrt(r_squared);
    const Vec3 push = ((sigma - r) / r) * d;
    force[i] -= push;
    force[j] += push;
    ++result.overlapping_pairs;
    result.overlap_sum += sigma - r;
    result.largest_overlap = std::max(result.largest_overlap, sigma - r);
  });
  for (const Vec3& f : force) result.largest_force = std::max(result.largest_force, f.norm());
  return result;
}

double largest_overlap(const std::vector<Vec3>& position, double side, double r0) {
  PairCells cells(side, r0, position.size());
  cells.build(position);
  double smallest_squared = r0 * r0;
  cells.for_each_pair([&](std::uint32_t i, std::uint32_t j) {
    smallest_squared = std::min(smallest_squared, periodic_delta(position[j] - position[i], side).squaredNorm());
  });
  return r0 - std::sqrt(smallest_squared);
}

}  // namespace

Packing disordered_packing(const PackingRequest& request) {
  const std::size_t n = request.particles;
  const double side = request.side;
  const double r0 = request.contact_distance;
  if (n == 0) throw std::invalid_argument("particles N = 0 is out of range: it must be at least 1");
  const double sphere_volume = std::numbers::pi / 6.0 * r0 * r0 * r0;
  const double contact_fraction = static_cast<double>(n) * sphere_volume / (side * side * side);
  const double fcc_limit = std::numbers::pi / (3.0 * std::numbers::sqrt2);
  if (contact_fraction > fcc_limit) {
    throw std::invalid_argument(fmt::format(
        "volume fraction cannot be packed: N = {} spheres of contact diameter r0 = {} fill {:.6g} of the box, above "
        "the close-packing limit {:.6g}",
        n, r0, contact_fraction, fcc_limit));
  }

  std::mt19937_64 rng(request.seed);
  Packing packing;
  packing.acceptance = std::numeric_limits<double>::quiet_NaN();
  packing.position.resize(n);
  for (Vec3& x : packing.position) {
    for (int k = 0; k < 3; ++k) x[k] = uniform01(rng) * side;
  }

  // FIRE (Bitzek et al., PRL 97, 170201, 2006) with its published growth,
  // cut and mixing parameters. Time in units of sqrt(mass / stiffness) = 1: a
  // sphere with 12 contacts oscillates at omega = sqrt(12), so the largest step
  // 0.3 keeps omega dt near 1 (explicit steps are stable below 2), and 0.05
  // resolves the first, strongly overlapped steps.
  constexpr double initial_step = 0.05, largest_step = 0.3;
  constexpr double step_growth = 1.1, step_cut = 0.5, mixing_start = 0.1, mixing_decay = 0.99;
  constexpr int delay_steps = 5;
  // A jammed minimum is reached when no particle's net force exceeds this
  // fraction of the mean pair force (stiffness x the mean overlap). Below
  // jamming no overlapping cluster is in balance (its outermost sphere in any
  // direction is pushed outward), so the relaxation goes on to zero energy.
  constexpr double force_balance = 1e-2;
  const double sigma = r0 * (1.0 + kRandomPackingMargin);
  // At most this far per step, so that a particle cannot cross a neighbour in
  // one step of the huge forces of the first steps.
  const double largest_move = 0.1 * sigma;

  PairCells cells(side, sigma, n);
  std::vector<Vec3> velocity(n, Vec3::Zero()), force(n);
  double step = initial_step, mixing = mixing_start;
  int since_uphill = 0;
  Progress progress("packing (relaxation steps, at most)", kRandomPackingMaxSteps,
                    request.progress && Progress::terminal());
  std::uint64_t done = 0;
  for (; done < kRandomPackingMaxSteps; ++done) {
    progress.update(done);
    if (request.stop && request.stop->load(std::memory_order_relaxed)) {
      progress.finish();
      throw PackingInterrupted(fmt::format("stopped during the packing, at relaxation step {}", done));
    }
    cells.build(packing.position);
    const Forces f = soft_sphere_forces(packing.position, side, sigma, cells, force);
    // Every pair beyond r0: the fcc packing's guarantee, met.
    if (f.overlapping_pairs == 0 || f.largest_overlap < sigma - r0) break;
    const double mean_pair_force = f.overlap_sum / static_cast<double>(f.overlapping_pairs);
    if (f.largest_force < force_balance * mean_pair_force) break;
    double power = 0.0, speed_squared = 0.0, force_squared = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
      power += force[p].dot(velocity[p]);
      speed_squared += velocity[p].squaredNorm();
      force_squared += force[p].squaredNorm();
    }
    if (power > 0.0) {
      const double scale = mixing * std::sqrt(speed_squared / force_squared);
      for (std::size_t p = 0; p < n; ++p) velocity[p] = (1.0 - mixing) * velocity[p] + scale * force[p];
      if (++since_uphill > delay_steps) {
        step = std::min(step * step_growth, largest_step);
        mixing *= mixing_decay;
      }
    } else {
      for (Vec3& v : velocity) v.setZero();
      step *= step_cut;
      mixing = mixing_start;
      since_uphill = 0;
    }
    for (std::size_t p = 0; p < n; ++p) {
      velocity[p] += step * force[p];
      Vec3 move = step * velocity[p];
      const double length = move.norm();
      if (length > largest_move) move *= largest_move / length;
      for (int k = 0; k < 3; ++k) packing.position[p][k] = wrap_into_box(packing.position[p][k] + move[k], side);
    }
  }
  progress.finish();
  packing.relaxation_steps = done;
  packing.largest_overlap = std::max(0.0, largest_overlap(packing.position, side, r0));
  if (packing.largest_overlap > kRandomPackingOverlapTolerance * r0) {
    throw std::invalid_argument(fmt::format(
        "the random packing of N = {} spheres at volume fraction {:.6g} (of the contact diameter r0 = {}) keeps an "
        "overlap of {:.4g} r0 after {} relaxation steps, above the tolerance {} r0: phi must be lower for the random "
        "start, or use the fcc start",
        n, contact_fraction, r0, packing.largest_overlap / r0, done, kRandomPackingOverlapTolerance));
  }
  return packing;
}

}  // namespace shearbench
