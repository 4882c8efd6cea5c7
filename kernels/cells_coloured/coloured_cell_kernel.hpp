#pragma once
// The `cells-coloured` kernel: cell lists traversed by OpenMP threads in
// colours, so that no two threads ever write the same particle at once, with no
// atomics and no per-thread force copies. Units: physics/units.hpp.
//
// Cells and rebuilds. Cells at least r0 + skin wide (coloured_grid.hpp). The
// particles are re-sorted into cell order (x fastest, then y, then z) at every
// rebuild and stay in their storage slots in between. A rebuild comes when
// neighbour_list_may_be_stale_after (physics/list_staleness.hpp) says so, with
// displacements measured relative to the mean flow, as the list kernels do:
// then a pair within r0 now was within r0 + skin at the rebuild, in the image
// it has now. Between rebuilds positions are not wrapped into the box (a z
// crossing would move a particle out of its slot's cell); minimum_image and
// image_relative_velocity are exact for any image, and save() and sampling
// wrap copies. With skin 0 the cells are rebuilt every step and positions are
// wrapped every step, as the oracle does.
//
// Candidate pairs. At each rebuild every unit (below) lists its pairs within
// r0 + skin, found through the cells at the rebuild's positions and offset,
// and every step until the next rebuild evaluates that list: the cells only
// build the lists. That is what lets the staleness be measured in the mean
// flow: particles at the top of a large box then travel several cell widths
// between rebuilds, and the Lees-Edwards image above with them, so the cell
// adjacency across the z boundary changes with the offset long before a
// rebuild is due; a list fixed at the rebuild, evaluated with minimum_image at
// the current offset, does not depend on it. Since the list is fixed, so is
// each particle's order of summation between rebuilds.
//
// Work units and colouring (AutoPas LCC08, with x collapsed into rows). A base
// row (y, z) owns the 2 x 2 block of rows A = (y, z), B = (y + 1, z),
// C = (y, z + 1), D = (y + 1, z + 1) (mod n) and handles every pair between
// particles of its block whose rows are related by A-A (with, along x, the cell
// itself and the next cell), A-B, A-C, A-D or B-C. Those five relations are the
// half stencil of the row lattice in (y, z): each pair of neighbouring rows,
// with the image that the pair sees, belongs to exactly one base. A base writes
// forces and history only of particles in its block. Bases are coloured by the
// parity of y and of z (coloured_grid.hpp), so two bases of one colour own
// disjoint blocks and run concurrently without a race; colours run one after
// another with a barrier in between. Odd n: the last row and the last layer,
// whose blocks wrap onto index 0, get a colour of their own (9 colours instead
// of 4). Tiny grids (n = 2, 3) need no special path: each colour then holds
// one base per layer or a single base, which is correct, only less parallel.
//
// Lees-Edwards. The image of the layer above is shifted along x, the direction
// of the rows. A unit owns whole rows, so the shifted stencil (3 or 4 x cells
// at a fractional offset, computed from the shifted interval) never reaches
// outside its block, and x needs no colouring. Every candidate pair carries the
// exact image shift of its cell pair; candidates within r0 are then evaluated
// with the shared minimum_image, image_relative_velocity, approach_increment
// and pair::contact_step, as in the oracle, whichever particle of the pair comes
// first (each of those steps is exact under negation of the separation).
//
// Scheduling (owner computes). At every rebuild each colour's bases, which
// run along z, are cut into one contiguous run per thread holding an equal
// share of the particles (split_colours); the storage is sorted along z too,
// so a thread traverses about the particles it kicks, which stay in its own
// cache, and two threads never work on neighbouring bases (whose blocks share
// force cache lines at their edges). Measured on two cores, N = 10976,
// phi = 0.6, the 2000-step run from the packing: 1.77x over one core,
// against 1.61x with dynamic chunks of one z layer and about 1.3x with an
// equal count of bases per thread (the scene's barely randomised fcc lattice
// makes alternate cell layers denser). Dealt out one by one (dynamic, 1),
// neighbouring bases ran on the two cores at once and the cache lines at
// their block edges ping-ponged: 1.55x instead of 1.98x on a sheared state.
//
// Determinism. Colours run in a fixed order, bases of a colour write disjoint
// particles, and a base processes its pairs in a fixed order; a particle gets
// contributions from at most one base per colour. So every particle's force is
// summed in the same order for any thread count and any schedule, and results
// are bitwise identical for any thread count. Sampled sums are accumulated per
// base (contact virial) and per block of 256 slots (kinetic, profile) and added
// in index order.
//
// The team (common/team_policy.hpp). Because of that, a step of a T-thread
// kernel can run on one member that does the T threads' work in turn: their
// kick ranges, the rebuild's parts, each colour's runs in thread order, the
// sample blocks. The split stays the T threads' one, so the two modes
// alternate freely, and the adaptive team takes whichever it measures faster
// (one thread, when another process holds a core and a T-thread step would
// wait at every colour's barrier for a thread taken off its core).
//
// History (pair_history.hpp): the f of each contact lives in the row of the
// pair's lower storage slot, keyed by the higher slot, in one of two tables
// (last step's, read; this step's, written). A re-sort moves every entry to
// the row of the pair's lower new slot (each thread writes the rows of its own
// slot range). The row is one of the pair's two particles, both in the block
// of the base that handles the pair, so history writes are race-free too.
//
// Traversal of a unit. At a rebuild, for each cell of rows A and B the
// candidate cells' positions are gathered once, with their image shifts
// applied, into one contiguous array; each particle scans it with AVX-512
// (scalar otherwise) and keeps the pairs within r0 + skin (plus a rounding
// margin) without branching: the unit's list. Every step evaluates the list in
// one batch (evaluate_pairs), keeping the pairs within r0.

#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include <shearbench/kernels/kernel.hpp>

#include "cells_coloured/coloured_grid.hpp"
#include "cells_coloured/pair_history.hpp"
#include "common/block_samples.hpp"
#include "common/phase_clock.hpp"
#include "common/team_policy.hpp"

namespace shearbench {

class ColouredCellKernel {
 public:
  static constexpr std::string_view name = "cells-coloured";
  static constexpr std::string_view description =
      "particles sorted by cell, per-unit pair lists with skin built from the cells, rows of cells coloured in "
      "(y, z) parity with the Lees-Edwards shift inside each unit, no atomics, per-slot pair history (bitwise "
      "identical for any thread count)";
  static constexpr int max_threads = kMaxKernelThreads;
  static constexpr unsigned contact_events = kAllContactEvents;

  explicit ColouredCellKernel(const KernelSetup& setup);

  void load(const SystemState& state);
  void save(SystemState& state) const;
  StepSample step(bool sample);
  // Contacts at the current positions (contact law, history advanced, net
  // forces) without kick, drift, wrap or rebuild: the cells are valid there,
  // because the last step or load() checked them at these positions.
  void evaluate_forces();
  [[nodiscard]] KernelCounters counters() const { return counters_; }
  [[nodiscard]] KernelPhaseTimes phase_times() const { return phase_times_; }
  [[nodiscard]] std::size_t grid_cells() const noexcept { return grid_.cell_count(); }

 private:
  struct Particles {
    std::vector<double> x, y, z;     // position [a], unwrapped since the last rebuild
    std::vector<double> vx, vy, vz;  // velocity at step - 1/2, consistent with the position's image
    std::vector<std::uint32_t> id;   // index in SystemState
    void resize(std::size_t n);
  };

  // What one base accumulates, padded so that two bases never share a line.
  struct alignas(64) UnitScratch {
    // Candidate pairs (first[k], second[k]) of the unit's relations, storage
    // slots within r0 + skin at the last rebuild, in traversal order.
    std::vector<std::uint32_t> first, second;
    std::uint64_t contacts = 0;
    StepSample sample;  // contact virial only
    std::vector<cells_coloured::HistoryEntry> overflow;
  };

  // A candidate pair's minimum-image separation x_j - x_i and the relative
  // velocity of that image.
  struct PairGeometry {
    Vec3 separation;
    Vec3 relative_velocity;
    int image_z;
  };

  struct alignas(64) ThreadScratch {
    std::vector<PairGeometry> geometry;
    std::vector<std::uint32_t> first, second;                // candidate pairs of the unit being built
    std::vector<std::uint32_t> kept;                         // candidates that may be within r0
    std::vector<double> gathered_x, gathered_y, gathered_z;  // candidates of one cell, shifted
    std::vector<std::uint32_t> gathered_slot;
    std::vector<std::uint32_t> cell_counts;
    std::vector<cells_coloured::HistoryEntry> overflow;  // of the history re-keying
    double max_displacement_squared = 0.0;
    KernelPhaseTimes phase_times;  // of one step, when timed
  };

  static constexpr std::size_t kBlock = common::BlockSamples::kBlock;  // slots per sampling block

  // F is a StepFeatures<Model, Events, Sheared, Sampled>, chosen once per step
  // (step_features.hpp): an unsheared box's pair loop has no Lees-Edwards
  // image work.
  template <class F>
  StepSample step_with();
  template <class F>
  void forces_with();
  template <class F>
  void evaluate_colours(int member, int members, double offset, ThreadScratch& scratch, common::PhaseClock& clock);
  std::uint64_t finish_evaluation();
  void renumber_stamps_if_needed();
  [[nodiscard]] bool cells_may_be_stale(double max_displacement_squared) const;
  double kick_drift(std::size_t first, std::size_t last);
  void rebuild(int thread, int threads, double offset);
  void build_pairs(int member, int members, ThreadScratch& scratch);
  void build_unit_pairs(std::uint32_t base, double build_offset, ThreadScratch& scratch);
  template <class F>
  void process_unit(std::uint32_t base, double offset, ThreadScratch& scratch);
  template <class F>
  void evaluate_pairs(const std::uint32_t* first, const std::uint32_t* second, std::uint32_t count, double offset,
                      UnitScratch& unit, ThreadScratch& scratch);
  void sample_block(std::size_t block);
  void grow_history(const std::vector<cells_coloured::HistoryEntry>& overflow);
  void split_colours(int threads);

  // The bases of colour c that member `member` of a team of `members` runs:
  // its thread's run (members = setup_.threads), or all the threads' runs in
  // their order (one member).
  [[nodiscard]] std::pair<std::uint32_t, std::uint32_t> bases_of(std::size_t c, int member,
                                                                 int members) const noexcept {
    const auto threads = static_cast<std::size_t>(setup_.threads);
    const std::uint32_t* split = &colour_split_[c * (threads + 1)];
    const auto m = static_cast<std::size_t>(member), all = static_cast<std::size_t>(members);
    return {split[m * threads / all], split[(m + 1) * threads / all]};
  }

  [[nodiscard]] std::size_t range_begin(int thread, int threads) const noexcept {
    return particles_.id.size() * static_cast<std::size_t>(thread) / static_cast<std::size_t>(threads);
  }

  KernelSetup setup_;
  pair::StepLaw<double> law_;  // r0 and the contact laws' coefficients for dt (pair::contact_step)
  cells_coloured::ColouredGrid grid_;
  std::uint64_t step_ = 0;
  std::uint64_t build_step_ = 0;  // step of the last rebuild

  Particles particles_;                              // storage (cell) order
  Particles sorted_;                                 // re-sort target
  std::vector<double> fx_, fy_, fz_;                 // net contact force at step
  std::vector<double> build_x_, build_y_, build_z_;  // positions at the last rebuild
  std::vector<std::uint32_t> cell_start_;            // slots of cell c: [cell_start_[c], cell_start_[c + 1])

  // Re-sort scratch.
  std::vector<std::uint32_t> cell_of_;
  std::vector<std::uint32_t> source_slot_;  // new slot -> old slot
  std::vector<std::uint32_t> new_slot_;     // old slot -> new slot

  cells_coloured::PairHistoryTable history_[2];
  int current_ = 0;          // the table written last (read by the next step)
  std::uint32_t stamp_ = 1;  // stamp of table current_

  std::vector<UnitScratch> units_;
  std::vector<std::uint32_t> colour_split_;  // per colour, threads + 1 bounds into its bases
  std::vector<ThreadScratch> threads_;
  common::BlockSamples block_samples_;
  bool stale_ = false;
  common::TeamPolicy team_policy_;  // of setup_.team; measures the machine, so it outlives loads

  KernelCounters counters_;
  KernelPhaseTimes phase_times_;  // of the steps, when setup_.time_phases
};

static_assert(ContactKernel<ColouredCellKernel>);
static_assert(ForceOnlyKernel<ColouredCellKernel>);

}  // namespace shearbench
