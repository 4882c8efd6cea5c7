#include <shearbench/harness/packing.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/io/progress.hpp>

#include "packing_random.hpp"

namespace shearbench {
namespace {

using packing_detail::periodic_delta;
using packing_detail::uniform01;
using packing_detail::uniform_index;

// Uniform grid of cells at least r0 wide for the overlap test of a trial move.
class CellGrid {
 public:
  CellGrid(double side, double reach, std::size_t particles)
      : side_(side), cells_per_side_(cells_per_side(side, reach, particles)) {
    // Below 3 cells per side the 27-cell stencil would visit cells twice.
    if (cells_per_side_ < 3) cells_per_side_ = 1;
    members_.resize(static_cast<std::size_t>(cells_per_side_) * cells_per_side_ * cells_per_side_);
    cell_of_.assign(particles, 0);
  }

  // At least r0 wide (so the 27 cells around a point hold every partner within
  // r0), and no more cells than about one per particle: wider cells only add
  // candidates to test, while a dilute box's cells of width r0 would number
  // (L/r0)^3, far more than particles (10^8 at phi = 1e-6 for N = 256).
  static int cells_per_side(double side, double reach, std::size_t particles) {
    const double by_width = std::floor(side / reach);
    const double by_count = std::ceil(std::cbrt(static_cast<double>(particles)));
    return static_cast<int>(std::max(1.0, std::min(by_width, by_count)));
  }

  [[nodiscard]] std::size_t cell_index(const Vec3& x) const {
    std::size_t index = 0;
    for (int k = 2; k >= 0; --k) {
      int c = static_cast<int>(x[k] / side_ * cells_per_side_);
      c = std::clamp(c, 0, cells_per_side_ - 1);
      index = index * static_cast<std::size_t>(cells_per_side_) + static_cast<std::size_t>(c);
    }
    return index;
  }

  void insert(std::uint32_t particle, const Vec3& x) {
    const std::size_t c = cell_index(x);
    cell_of_[particle] = c;
    members_[c].push_back(particle);
  }

  void move(std::uint32_t particle, const Vec3& x) {
    auto& old = members_[cell_of_[particle]];
    old.erase(std::find(old.begin(), old.end(), particle));
    insert(particle, x);
  }

  // Visits every particle in the cells around x until visit returns false.
  template <class Visit>
  bool all_neighbours(const Vec3& x, Visit&& visit) const {
    if (cells_per_side_ == 1) {
      for (std::uint32_t p : members_[0]) {
        if (!visit(p)) return false;
      }
      return true;
    }
    const int n = cells_per_side_;
    int centre[3];
    for (int k = 0; k < 3; ++k) centre[k] = std::clamp(static_cast<int>(x[k] / side_ * n), 0, n - 1);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int cx = (centre[0] + dx + n) % n, cy = (centre[1] + dy + n) % n, cz = (centre[2] + dz + n) % n;
          const std::size_t c = (static_cast<std::size_t>(cz) * n + cy) * n + cx;
          for (std::uint32_t p : members_[c]) {
            if (!visit(p)) return false;
          }
        }
      }
    }
    return true;
  }

 private:
  double side_;
  int cells_per_side_;
  std::vector<std::vector<std::uint32_t>> members_;
  std::vector<std::size_t> cell_of_;
};

}  // namespace

std::string to_string(InitialState initial) { return initial == InitialState::random ? "random" : "fcc"; }

std::optional<InitialState> initial_state_from_name(std::string_view name) {
  if (name == "fcc") return InitialState::fcc;
  if (name == "random") return InitialState::random;
  return std::nullopt;
}

Packing initial_packing(const PackingRequest& request) {
  return request.initial == InitialState::random ? disordered_packing(request) : random_packing(request);
}

Packing random_packing(const PackingRequest& request) {
  const std::size_t n = request.particles;
  const double side = request.side;
  const double r0 = request.contact_distance;
  if (n == 0) throw std::invalid_argument("particles N = 0 is out of range: it must be at least 1");

  auto cells = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n) / 4.0) - 1e-9));
  while (4 * cells * cells * cells < n) ++cells;
  const double spacing = side / static_cast<double>(cells);
  const double neighbour_distance = spacing / std::numbers::sqrt2;
  // Volume fraction of N spheres of diameter r0 in the box: the packing problem
  // is about the contact distance, not the bare radius.
  const double sphere_volume = std::numbers::pi / 6.0 * r0 * r0 * r0;
  const double contact_fraction = static_cast<double>(n) * sphere_volume / (side * side * side);
  if (neighbour_distance < r0) {
    const double fcc_limit = std::numbers::pi / (3.0 * std::numbers::sqrt2);
    const double sites = 4.0 * static_cast<double>(cells * cells * cells);
    const double largest = fcc_limit * static_cast<double>(n) / sites;
    throw std::invalid_argument(fmt::format(
        "volume fraction cannot be packed: N = {} spheres of contact diameter r0 = {} fill {:.6g} of the box, but an "
        "fcc lattice of {}^3 cells ({} sites) holds them apart only up to {:.6g}{}",
        n, r0, contact_fraction, cells, static_cast<std::size_t>(sites), largest,
        static_cast<double>(n) == sites
            ? " (the fcc close-packing limit)"
            : fmt::format("; N = 4 n^3 (e.g. {}) reaches {:.6g}", static_cast<std::size_t>(sites), fcc_limit)));
  }

  std::mt19937_64 rng(request.seed);
  // fcc sites, shifted by a quarter spacing so that none lies on a cell face.
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> sites;
  sites.reserve(4 * cells * cells * cells);
  for (std::size_t iz = 0; iz < cells; ++iz)
    for (std::size_t iy = 0; iy < cells; ++iy)
      for (std::size_t ix = 0; ix < cells; ++ix)
        for (const auto& b : basis)
          sites.emplace_back((static_cast<double>(ix) + b[0] + 0.25) * spacing,
                             (static_cast<double>(iy) + b[1] + 0.25) * spacing,
                             (static_cast<double>(iz) + b[2] + 0.25) * spacing);
  // Random vacancies: a partial Fisher-Yates shuffle picks the N occupied sites.
  for (std::size_t k = 0; k < n; ++k) std::swap(sites[k], sites[k + uniform_index(rng, sites.size() - k)]);
  sites.resize(n);

  Packing packing;
  packing.position = std::move(sites);
  // Mean free path of hard spheres of diameter r0: r0 / (6 sqrt 2 phi).
  packing.step_size = r0 / (6.0 * std::numbers::sqrt2 * contact_fraction);
  const double r0_squared = r0 * r0;

  CellGrid grid(side, r0, n);
  for (std::uint32_t p = 0; p < n; ++p) grid.insert(p, packing.position[p]);

  std::uint64_t accepted = 0, tried = 0;
  Progress progress("packing (sweeps)", static_cast<std::uint64_t>(std::max(request.sweeps, 0)),
                    request.progress && Progress::terminal());
  for (int sweep = 0; sweep < request.sweeps; ++sweep) {
    progress.update(static_cast<std::uint64_t>(sweep));
    if (request.stop && request.stop->load(std::memory_order_relaxed)) {
      progress.finish();
      throw PackingInterrupted(fmt::format("stopped during the packing, at sweep {} of {}", sweep, request.sweeps));
    }
    for (std::uint32_t p = 0; p < n; ++p) {
      Vec3 trial = packing.position[p];
      for (int k = 0; k < 3; ++k) {
        trial[k] = packing_detail::wrap_into_box(trial[k] + packing.step_size * (2.0 * uniform01(rng) - 1.0), side);
      }
      ++tried;
      const bool free = grid.all_neighbours(trial, [&](std::uint32_t q) {
        return q == p || periodic_delta(packing.position[q] - trial, side).squaredNorm() >= r0_squared;
      });
      if (free) {
        packing.position[p] = trial;
        grid.move(p, trial);
        ++accepted;
      }
    }
  }
  progress.finish();
  packing.acceptance = tried ? static_cast<double>(accepted) / static_cast<double>(tried) : 0.0;
  return packing;
}

double smallest_pair_distance(const std::vector<Vec3>& position, double side) {
  double smallest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < position.size(); ++i)
    for (std::size_t j = i + 1; j < position.size(); ++j)
      smallest = std::min(smallest, periodic_delta(position[j] - position[i], side).norm());
  return smallest;
}

}  // namespace shearbench
