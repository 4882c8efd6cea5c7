#pragma once
// The memory a shear run will need, estimated up front from the scene, so that
// a run that cannot fit is refused before it allocates (and fails minutes later
// with std::bad_alloc). An estimate, not a measurement: it is meant to be right
// within a factor of about two, which is what a refusal needs (N = 10^5 at
// phi = 0.6, 20 steps: estimated 74 MiB; peak resident 50 MB with soa, 45 MB
// with cells-coloured, 31 MB with the oracle). The cells term follows the
// kernels' cells of side r0 + skin over the whole box.

#include <cstdint>
#include <string>

#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

struct MemoryEstimate {
  double particles = 0.0;   // bytes: per-particle arrays of the state, the kernel and the packing
  double neighbours = 0.0;  // bytes: neighbour lists and contact histories
  double cells = 0.0;       // bytes: cell lists, which grow with the box volume
  double samples = 0.0;     // bytes: the stress time series kept for the output
  [[nodiscard]] double total() const { return particles + neighbours + cells + samples; }
  // "1.2 GiB (particles 0.8 GiB, neighbours ..., cells ..., samples ...)"
  [[nodiscard]] std::string describe() const;
};

[[nodiscard]] MemoryEstimate estimate_memory(const ShearScene& scene);

// Physical memory of this machine in bytes (sysconf), 0 when unknown.
[[nodiscard]] double machine_memory();

// Throws std::invalid_argument, with the estimate and the machine's memory,
// when the scene's estimated memory exceeds the machine's physical memory.
void require_memory_fits(const ShearScene& scene);

}  // namespace shearbench
