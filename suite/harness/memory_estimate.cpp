#include <shearbench/harness/memory_estimate.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/harness/shear_run.hpp>

namespace shearbench {
namespace {

// Per particle: position, velocity and force in the canonical state (72 B), the
// kernel's own copies (sorted and unsorted, displacement since the last build,
// cell index: about 4 x 72 B), the packing's positions and cell index, and the
// checkpoint's save() copy: 512 B in all.
constexpr double kBytesPerParticle = 512.0;
// Per neighbour-list entry (a partner within r0 + skin): the 32-bit index, its
// contact force history and the history's index, in the list and in the
// rebuild's copy.
constexpr double kBytesPerNeighbour = 32.0;
// Per cell of side r0 + skin: start and count indices, in the kernel and in the
// packing's grid.
constexpr double kBytesPerCell = 48.0;

// In the largest binary unit that keeps the number at 1 or more.
std::string gib(double bytes) {
  constexpr double kKiB = 1024.0, kMiB = kKiB * 1024.0, kGiB = kMiB * 1024.0;
  if (bytes >= kGiB) return fmt::format("{:.3g} GiB", bytes / kGiB);
  if (bytes >= kMiB) return fmt::format("{:.3g} MiB", bytes / kMiB);
  return fmt::format("{:.3g} KiB", bytes / kKiB);
}

}  // namespace

std::string MemoryEstimate::describe() const {
  return fmt::format("{} (particles {}, neighbour lists {}, cells {}, samples {})", gib(total()), gib(particles),
                     gib(neighbours), gib(cells), gib(samples));
}

MemoryEstimate estimate_memory(const ShearScene& scene) {
  MemoryEstimate estimate;
  const auto n = static_cast<double>(scene.particles);
  const double side = scene.box_side();
  const double reach = scene.law.contact_distance + scene.skin;
  // Partners within r0 + skin: the number density times the sphere of that radius.
  const double density = n / (side * side * side);
  const double partners = density * 4.0 / 3.0 * std::numbers::pi * reach * reach * reach;
  estimate.particles = kBytesPerParticle * n;
  estimate.neighbours = kBytesPerNeighbour * n * partners;
  const double cells_per_side = std::max(1.0, std::floor(side / reach));
  estimate.cells = kBytesPerCell * cells_per_side * cells_per_side * cells_per_side;
  if (scene.sample_every != 0) {
    estimate.samples = static_cast<double>(sizeof(StressSample)) *
                       std::floor(static_cast<double>(scene.steps) / static_cast<double>(scene.sample_every));
  }
  return estimate;
}

double machine_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 0.0;
  return static_cast<double>(pages) * static_cast<double>(page_size);
}

void require_memory_fits(const ShearScene& scene) {
  const MemoryEstimate estimate = estimate_memory(scene);
  const double machine = machine_memory();
  if (machine > 0.0 && !(estimate.total() <= machine)) {
    throw std::invalid_argument(fmt::format(
        "the run needs an estimated {}, more than this machine's {} of memory (N = {}, phi = {}, box side L = {:.4g}, "
        "{} steps sampled every {}): reduce N, raise phi or sample less often",
        estimate.describe(), gib(machine), scene.particles, scene.volume_fraction, scene.box_side(), scene.steps,
        scene.sample_every));
  }
}

}  // namespace shearbench
