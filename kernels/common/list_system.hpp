#pragma once
// The struct-of-arrays particle store, neighbour list and step driver shared by
// the `soa` and `simd` kernels; they differ only in the pair loop (the Pairs
// policy of ListEngine, soa_engine.hpp). Units: physics/units.hpp.
//
// Particles. One array per component of position, velocity, net force and
// non-affine displacement, plus the build height and the particle's id. At every
// list rebuild the particles are re-sorted by cell (cells numbered z-major, so
// storage ranges are z slabs); ids travel with them and save() returns the state
// indexed by id.
//
// List. A Verlet half list with a skin, built in O(N) from the aos kernel's
// Lees-Edwards cell grid (aos/lees_edwards_cells.hpp): one entry per pair within
// r0 + skin under its lower storage index, as flat arrays (CSR row starts, and
// per entry the row, the partner and the history) so that the pair loop runs
// over entries, not rows. Rebuilt only when list_staleness.hpp says a contact
// may have been missed, with the non-affine displacement measured as the oracle
// measures it.
//
// History. One double per list entry, parallel to the list: the pair's force f
// at the last evaluation, or NaN when the pair was not in contact (a new contact
// starts from f = 0 and counts only the approach after first touch:
// pair::contact_step). A rebuild looks every new pair up by particle ids in the old
// list (old_contacts.hpp), so neither the re-sort nor a change of which
// particle owns the entry can lose or alter f.
//
// Threads and races: the aos kernel's scheme (aos/aos_kernel.hpp), which makes
// the result bitwise identical for any thread count. Each thread owns a
// contiguous range of rows (whole blocks of kBlock) and walks its sweeps of
// kSweep rows from the top down; a particle's net force is summed in the order
// of that walk over the whole list (its own entries last first, then the rows
// below it from the nearest down). A pair whose partner lies in a higher
// thread's range is deferred as (partner, f n) and added by the owner after a
// barrier, lower ranges' in walk order. No two threads write one particle; a
// pair's history is written only by the owner of its row.

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include <shearbench/kernels/kernel.hpp>

#include "common/lees_edwards_cells.hpp"
#include "common/list_chassis.hpp"
#include "common/aligned_vector.hpp"
#include "common/block_samples.hpp"
#include "common/owner_ranges.hpp"
#include "common/range_step.hpp"

namespace shearbench::common {

static_assert(BlockSamples::kBlock == OwnerRanges::kBlock, "a sampling block has one owner");

// Everything the pair loop needs that is fixed for one step: all but the
// offset are fixed for the run (ListSystem::run_constants).
struct PairConstants {
  double side = 0.0;
  double inverse_side = 0.0;
  double offset = 0.0;          // Lees-Edwards x offset of the image above
  double image_velocity = 0.0;  // shear_rate * L
  double dt = 0.0;
  // Pairs with r^2 at or above this cannot have r < r0 after rounding of the
  // sqrt; pairs below contact_squared_sure certainly have.
  double contact_squared_bound = 0.0;
  double contact_squared_sure = 0.0;
  pair::StepLaw<double> law{};  // r0 and both contact laws' coefficients (pair::contact_step)
};

// Read-only particle arrays in storage order.
struct ParticleView {
  std::uint32_t size;
  const double* x;
  const double* y;
  const double* z;
  const double* vx;
  const double* vy;
  const double* vz;
};

// The list: entry e pairs row[e] with partner[e] > row[e]; history[e] is f or NaN.
struct ListView {
  const std::uint32_t* row;
  const std::uint32_t* partner;
  double* history;
};

// Per-thread scratch of one sweep of list entries [begin, end). A pair loop
// lists the entries that may be in contact (r^2 < contact_squared_bound), in
// ascending order: for the k-th of them, kept[k] = e - begin, row[k] and
// partner[k] its particles, pair_force_*[k] the force on the partner, f n
// (exactly 0 when the pair is not in contact), and, when sampling,
// separation_*[k]. It writes history[e] for every entry of the sweep (the new
// f, or NaN) and the number of pairs in contact into `contacts`. The other
// arrays are the pair loop's own workspace (per entry or per kept entry, as it
// chooses). Every array has kPadding spare elements for whole-vector stores
// past the end.
struct SweepScratch {
  static constexpr std::size_t kPadding = 64;
  AlignedVector<std::uint32_t> kept, row, partner;
  AlignedVector<double> pair_force_x, pair_force_y, pair_force_z;
  AlignedVector<double> separation_x, separation_y, separation_z;  // x_j(image) - x_i
  std::uint32_t contacts = 0;
  // Workspace.
  AlignedVector<double> dx, dy, dz, r_squared, image_z;

  void reserve(std::size_t entries);
};

class ListSystem : public ListChassis<ListSystem> {
 public:
  // Throws std::invalid_argument for a thread count outside [1, max_threads], a
  // negative skin, or a box not wider than 2 (r0 + skin).
  ListSystem(const KernelSetup& setup, std::string_view kernel_name, int max_threads);

  void load(const SystemState& state);
  void save(SystemState& state) const;

 protected:
  // The run's constants with this step's Lees-Edwards offset.
  [[nodiscard]] PairConstants pair_constants(double offset) const noexcept {
    PairConstants k = run_constants_;
    k.offset = offset;
    return k;
  }
  [[nodiscard]] ParticleView particle_view() const noexcept {
    return {static_cast<std::uint32_t>(size()), x_.data(), y_.data(), z_.data(), vx_.data(), vy_.data(), vz_.data()};
  }
  [[nodiscard]] ListView list_view() noexcept { return {entry_row_.data(), partner_.data(), history_.data()}; }

  // Kick with the net forces, drift, wrap, for storage indices [first, last);
  // returns the largest squared non-affine displacement since the build.
  double kick_drift_wrap(std::size_t first, std::size_t last, double offset);

 public:
  // The layout's parts of a rebuild (ChassisLayout, list_chassis.hpp; the sort
  // is always on): public for the concept's check; only the chassis calls
  // them. ListChassis has the rest, list_may_be_stale and rebuild_serially.
  [[nodiscard]] std::size_t size() const noexcept { return x_.size(); }
  [[nodiscard]] Vec3 position_of(std::size_t k) const noexcept { return Vec3(x_[k], y_[k], z_[k]); }
  [[nodiscard]] std::uint32_t id_of(std::size_t k) const noexcept { return id_[k]; }
  void swap_spares();
  void move_particles(int thread);
  [[nodiscard]] std::uint32_t old_partner(std::uint32_t entry) const noexcept { return partner_[entry]; }
  [[nodiscard]] const double* old_force(std::uint32_t entry) const noexcept {
    return std::isnan(history_[entry]) ? nullptr : &history_[entry];  // NaN: not in contact
  }
  void resize_entries(std::size_t entries);
  void join_entries(int thread, std::size_t first_entry);
  void finish_rebuild();

 protected:
  // load() of a state this kernel saved: the storage order, list and build
  // reference of the run, so that it continues bit for bit.
  void load_continuation(const SystemState& state);

  // Net forces of one sweep from its kept entries (pair loop output), in the
  // fixed order; returns the contacts. Partners in a higher thread's range are
  // deferred.
  template <bool Sample>
  std::uint64_t accumulate_sweep(int thread, std::size_t sweep_begin, std::size_t sweep_end,
                                 const SweepScratch& scratch, std::uint32_t kept);
  void clear_deferred(int thread);
  void apply_deferred(int thread);
  void sample_particles(int thread);

  // Pairs in contact with their force, by particle id; sorted by (i, j) if asked.
  [[nodiscard]] std::vector<ContactRecord> current_contacts(bool sorted) const;

  std::string_view kernel_name_;  // of the kernel built on this system (a static name)
  PairConstants run_constants_;   // offset 0

  // Particles, storage order.
  AlignedVector<double> x_, y_, z_;
  AlignedVector<double> vx_, vy_, vz_;  // at step - 1/2
  AlignedVector<double> fx_, fy_, fz_;  // net contact force at step
  AlignedVector<double> dx_, dy_, dz_;  // non-affine displacement since the build
  AlignedVector<double> build_height_;  // z at the last build, moved with z-wraps
  std::vector<std::uint32_t> id_;       // index in SystemState
  std::vector<Vec3> build_position_;    // at the last build (for save(): a resume rebuilds from it)

  // List, flat, by the chassis's row starts and entry rows: per entry the
  // partner and the history.
  AlignedVector<std::uint32_t> partner_;
  AlignedVector<double> history_;

  std::vector<SweepScratch> sweep_scratch_;  // per thread

 private:
  [[nodiscard]] static PairConstants run_constants(const KernelSetup& setup);

  // Rebuild scratch, reused: the particles' arrays before the move into cell
  // order (x, y, z, vx, vy, vz).
  std::array<AlignedVector<double>, 6> spare_;
  std::vector<std::uint32_t> spare_id_;
};

static_assert(ChassisLayout<ListSystem>);

}  // namespace shearbench::common
