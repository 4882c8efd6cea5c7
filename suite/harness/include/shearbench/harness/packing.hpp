#pragma once
// Initial packings (reference/PHYSICS.md section 6.2). Lengths in units of a.
// - fcc (after Sangani et al. 1991): particles on a face-centred cubic lattice
//   in the cubic cell, then random trial moves, each accepted only if it
//   leaves every pair at least r0 apart, so the run starts with no contacts.
//   Above phi = 0.545 this stays the crystal (hard spheres are crystalline at
//   equilibrium there).
// - random: a disordered packing (disordered_packing below).

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <shearbench/physics/units.hpp>
#include <shearbench/harness/initial_state.hpp>

namespace shearbench {

struct PackingRequest {
  std::size_t particles = 108;
  double side = 1.0;              // L
  double contact_distance = 2.0;  // r0: the minimum centre distance allowed
  std::uint64_t seed = 1;
  int sweeps = 1000;  // trial moves per particle
  // Sweeps done and time left on standard error when it is a terminal
  // (shearbench/io/progress.hpp): N = 10^5 with 1000 sweeps takes tens of seconds.
  bool progress = false;
  InitialState initial = InitialState::fcc;
  // Checked once per sweep (fcc) or relaxation step (random): when it is set,
  // the packing stops and throws PackingInterrupted, so that a signal during
  // a long packing ends the run within a fraction of a second.
  const std::atomic<bool>* stop = nullptr;
};

// A packing stopped by PackingRequest::stop; what() says where.
class PackingInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Packing {
  std::vector<Vec3> position;  // inside [0, L)^3
  double acceptance = 0.0;     // fraction of trial moves accepted (fcc; NaN for random)
  double step_size = 0.0;      // half-width of the uniform trial move: the mean free path (fcc)
  // r0 minus the smallest pair distance when positive, else 0: 0 for every fcc
  // packing; for a random one above its jamming fraction, the residual overlap.
  double largest_overlap = 0.0;
  std::uint64_t relaxation_steps = 0;  // FIRE steps of a random packing (0 for fcc)
};

// The packing request.initial names.
[[nodiscard]] Packing initial_packing(const PackingRequest& request);

// The fcc lattice has n^3 cells of 4 sites with n = ceil((N/4)^(1/3)); when N is
// not 4 n^3 the vacancies are chosen at random. Throws std::invalid_argument with
// the reason when the lattice spacing would put neighbours closer than r0 (the
// volume fraction cannot be packed for this N), naming the largest packable phi.
[[nodiscard]] Packing random_packing(const PackingRequest& request);

// The cost is sweeps x N trial moves, each checked against the particles of
// the 27 cells around it (cells at least r0 wide, at most about one per
// particle, so a dilute box does not allocate for its empty volume).

// A disordered packing at exactly the requested L (so exactly the requested
// phi), deterministic from the seed: N points uniform in the box (an ideal
// gas), then the harmonic soft-sphere energy sum (sigma - r)^2 / 2 over pairs
// closer than sigma = r0 (1 + kRandomPackingMargin) is minimised with FIRE
// (Bitzek et al. 2006) in that fixed box: the quench of O'Hern et al. (2003).
// Below its jamming fraction (about 0.64) it stops once every pair is at least
// r0 apart, the fcc packing's guarantee: the run starts with no contacts.
// Above it no disordered packing of equal spheres is free of contacts; the
// minimum (force balance within 1e-2 of the mean pair force) keeps overlaps,
// Packing::largest_overlap the largest (0.056 to 0.074 r0 at phi = 0.695
// for N = 108 to 10^4). request.sweeps is not used. Throws std::invalid_argument
// naming phi when the largest overlap exceeds kRandomPackingOverlapTolerance r0.
// Cost: at most kRandomPackingMaxSteps steps of O(N) each (a cell list rebuilt
// every step): at phi = 0.695, 2400 to 4600 steps for N = 1000 and 5800 for 10^4;
// at 0.58 about 250. Progress on standard error as for fcc.
[[nodiscard]] Packing disordered_packing(const PackingRequest& request);

// sigma / r0 - 1: the quench's spheres are this much wider than r0, so that
// it can stop with every pair beyond r0 before its energy is exactly zero.
inline constexpr double kRandomPackingMargin = 1e-4;
// The largest overlap, as a fraction of r0, a random packing may keep above
// jamming: below what the model's own sheared steady state holds at the
// densest point of the paper's grid (phi = 0.695, where that state's largest
// overlap is 0.2 to 0.5 r0; reference/PHYSICS.md section 6.2).
inline constexpr double kRandomPackingOverlapTolerance = 0.2;
inline constexpr std::uint64_t kRandomPackingMaxSteps = 200000;

// Smallest periodic centre distance over all pairs (all-pairs; for checks).
[[nodiscard]] double smallest_pair_distance(const std::vector<Vec3>& position, double side);

}  // namespace shearbench
