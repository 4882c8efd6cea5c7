#pragma once
// The `aos` kernel: array-of-structs particles, a Verlet half list with a skin
// built in O(N) from a Lees-Edwards cell grid, the force history stored in the
// list entries, OpenMP on any number of threads. Units: physics/units.hpp. Design
// notes and measurements: kernels/aos/README.md.
//
// List. Pairs within r0 + skin, one entry per pair under its lower storage
// index. Rebuilt only when list_staleness.hpp says a contact may have been
// missed, with the non-affine displacement measured as the oracle measures it.
// At a rebuild the particles are re-sorted by cell (z slabs) for locality; their
// ids travel with them, so save() returns the state indexed by the original ids.
//
// History. Each entry carries the pair's force and an in-contact flag. A rebuild
// looks every new pair up by its particle ids in the old list
// (common/old_contacts.hpp), so neither the re-sort nor a change of which particle
// owns the entry can lose or alter f.
//
// Threads and races. The contributions to a particle's net force are summed in
// one fixed order: its own list entries, last first, then the rows below it,
// from the nearest down. That is the order of a walk over the list from its last
// entry to its first. With T threads each thread owns a contiguous range of
// particles (whole blocks of kBlock) and walks its rows that way; a pair whose
// partner lies in a higher thread's range is not written but deferred
// (partner, f n), and after a barrier the owner adds the deferred contributions
// of the lower threads, the nearest range first. No two threads write one
// particle, a pair's history is written only by the owner of its row, and every
// sum has the same order for any thread count: results are bitwise identical for
// any thread count. Sampled sums are accumulated per block and added in block
// order for the same reason.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include <shearbench/kernels/kernel.hpp>

#include "common/block_samples.hpp"
#include "common/lees_edwards_cells.hpp"
#include "common/list_chassis.hpp"
#include "common/owner_ranges.hpp"
#include "common/range_step.hpp"

namespace shearbench {

class AosKernel : public common::ListChassis<AosKernel> {
 public:
  static constexpr std::string_view name = "aos";
  static constexpr std::string_view description =
      "array-of-structs, cell-built Verlet half list with skin, history in the list entries, "
      "OpenMP with deferred cross-range forces (bitwise identical for any thread count)";
  static constexpr int max_threads = kMaxKernelThreads;
  static constexpr unsigned contact_events = kAllContactEvents;

  // Throws std::invalid_argument for a thread count outside [1, max_threads], a
  // negative skin, or a box not wider than 2 (r0 + skin).
  explicit AosKernel(const KernelSetup& setup);

  void load(const SystemState& state);
  void save(SystemState& state) const;
  StepSample step(bool sample);
  // Contacts at the current positions (contact law, history advanced, net
  // forces) without kick, drift, wrap or list rebuild: the list is valid there,
  // because the last step or load() checked it at these positions.
  void evaluate_forces();

 private:
  // One cache line: what the pair loop reads of a partner, plus what the kick
  // needs, so that a partner costs one line.
  struct alignas(64) Particle {
    Vec3 position;
    Vec3 velocity;        // at step - 1/2
    double build_height;  // z at the last list build, moved with z-wraps
    std::uint32_t id;     // index in SystemState
  };

  struct Neighbour {
    std::uint32_t partner;     // storage index, above the row's
    std::uint32_t in_contact;  // 1 if the pair was within r0 at the last evaluation
    double force;              // f at the last evaluation (valid when in_contact)
  };

  // Pass 1 of the pair loop writes one of these per list entry of a sweep;
  // passes 2 and 3 read back the pairs that may be in contact.
  struct Candidate {
    Vec3 separation;         // x_j(image) - x_i
    Vec3 relative_velocity;  // of j's image
    double r_squared;        // then r, when sampling
    double force;            // new f (pass 2)
    double force_over_distance;
    std::uint32_t row;  // storage index i of the pair (i, partner)
    std::uint32_t partner;
    std::uint32_t in_contact;  // before the step in, after it out
    int image_z;               // from minimum_image
  };

  struct Scratch {
    std::vector<Candidate> candidates;      // one slot per list entry of a sweep
    std::vector<std::uint32_t> kept_slots;  // the slots that may be in contact, in order
  };

  // F is a StepFeatures<Model, Events, Sheared, Sampled>, chosen once per step
  // (step_features.hpp): an unsheared box's pair loop has no Lees-Edwards
  // image work.
  template <class F>
  struct RangeStep;  // the kernel's part of the step (aos_kernel.cpp)
  template <class F>
  StepSample step_with();
  // The pair loop and the deferred forces of step_with, at the current offset:
  // the same sums in the same order, so the net forces equal a step's bitwise.
  template <class F>
  void forces_with();
  double kick_drift_wrap(std::size_t first, std::size_t last, double offset);
  template <class F>
  std::uint64_t evaluate_range(int thread, double offset);
  void apply_deferred(int thread);
  void sample_particles(int thread);

 public:
  // The layout's parts of a rebuild (common::ChassisLayout, list_chassis.hpp):
  // public for the concept's check; only the chassis calls them. ListChassis
  // has the rest, list_may_be_stale and rebuild_serially.
  [[nodiscard]] std::size_t size() const noexcept { return particles_.size(); }
  [[nodiscard]] const Vec3& position_of(std::size_t k) const noexcept { return particles_[k].position; }
  [[nodiscard]] std::uint32_t id_of(std::size_t k) const noexcept { return particles_[k].id; }
  void swap_spares();
  void move_particles(int thread);
  [[nodiscard]] std::uint32_t old_partner(std::uint32_t entry) const noexcept { return neighbours_[entry].partner; }
  [[nodiscard]] const double* old_force(std::uint32_t entry) const noexcept {
    return neighbours_[entry].in_contact ? &neighbours_[entry].force : nullptr;
  }
  void resize_entries(std::size_t entries) { neighbours_.resize(entries); }
  void join_entries(int thread, std::size_t first_entry);
  void finish_rebuild();

 private:
  // load() of a state this kernel saved: the storage order, list and build
  // reference of the run, so that it continues bit for bit.
  void load_continuation(const SystemState& state);

  // Pairs in contact with their force, by particle id; sorted by (i, j) if asked.
  [[nodiscard]] std::vector<ContactRecord> current_contacts(bool sorted) const;

  pair::StepLaw<double> law_;  // r0 and the contact laws' coefficients for dt (pair::contact_step)

  std::vector<Particle> particles_;           // storage order
  std::vector<Vec3> force_;                   // net contact force at step
  std::vector<Vec3> nonaffine_displacement_;  // since the last build
  std::vector<Vec3> build_position_;          // at the last build (for save(): a resume rebuilds from it)

  std::vector<Neighbour> neighbours_;  // the list's entries, by the chassis's row starts

  // Scratch reused between rebuilds and steps.
  std::vector<Particle> sorted_;  // the particles before the move into cell order
  std::vector<Scratch> scratch_;  // per thread
};

static_assert(ContactKernel<AosKernel>);
static_assert(ForceOnlyKernel<AosKernel>);

static_assert(common::ChassisLayout<AosKernel>);

}  // namespace shearbench
