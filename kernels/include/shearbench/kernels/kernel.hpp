#pragma once
// The contract between the harness and a contact kernel.
//
// A kernel is a data layout plus a traversal: it owns the particles while it
// runs and advances them one whole step at a time (kick, drift, wrap, contact
// detection, contact law with history, net forces) in its own layout. The
// harness owns the physics definitions (shearbench/physics/*), the scene, the
// schedule, sampling and output, and sees the particles only through the
// canonical SystemState in load() and save(). Units: see physics/units.hpp.

#include <array>
#include <concepts>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <shearbench/physics/contact_law.hpp>
#include <shearbench/physics/lees_edwards.hpp>
#include <shearbench/physics/sampling.hpp>
#include <shearbench/physics/system_state.hpp>

namespace shearbench {

// The most OpenMP threads a threaded kernel takes: a bound against a runaway
// request, not a property of the kernels, whose owner ranges, buffers and
// colour splits are sized for the thread count at construction (threads
// beyond the cores are oversubscribed, and still give the same results).
inline constexpr int kMaxKernelThreads = 256;

// How a step of a kernel set up for more than one thread uses them
// (kernels/common/team_policy.hpp): every step on the threads (parallel), every
// step as the threads' work in turn on the calling thread (serial, the same
// step bit for bit), or whichever of the two it measures to be faster
// (adaptive: a machine where another process holds a core makes the threads
// slower than one). The kernels whose threads own ranges of particles (aos,
// soa, simd, simd-float) follow it; cells-coloured and the one-thread kernels
// ignore it.
enum class TeamMode { adaptive, parallel, serial };

struct KernelSetup {
  ContactModel model = ContactModel::series;
  ContactLaw law;
  ContactScheme scheme = kPlainScheme;  // how the series law is integrated (contact_scheme.hpp)
  bool allow_unstable_scheme = false;   // skip the Euler stability refusal (tests only)
  double mass = 1.0;                    // m [m]
  double dt = 0.02;                     // time step [T_n]
  LeesEdwardsBox box;
  double skin = 0.3;  // neighbour-list skin [a]; 0 rebuilds every step
  int threads = 1;    // OpenMP threads the kernel may use
  TeamMode team = TeamMode::adaptive;
  std::size_t profile_bins = 0;  // z bins of the sampled mean-velocity profile
  // Accumulate KernelPhaseTimes: a few clock reads per step (common/phase_clock.hpp);
  // off, each phase boundary costs one predictable branch. Never changes the physics.
  bool time_phases = false;
};

struct KernelCounters {
  std::uint64_t steps = 0;
  std::uint64_t rebuilds = 0;         // neighbour-structure rebuilds
  std::uint64_t contact_updates = 0;  // contact-law evaluations
  std::uint64_t serial_steps = 0;     // steps of a T-thread kernel run on one thread (TeamMode)
};

// Where a kernel's steps spent their wall-clock time, in seconds, summed over
// the steps since the kernel was constructed (as KernelCounters), all zero
// unless KernelSetup::time_phases. Each phase is the mean over the kernel's
// threads of the time each thread spent in it, so the phases partition a
// step's time on every thread and their sum is at most the steps' wall time
// (the rest is the step's untimed set-up: choosing the step's features and
// starting the parallel region).
struct KernelPhaseTimes {
  double rebuild = 0.0;      // staleness-triggered rebuilds: binning, sort, list build, history carry-over
  double pair_loop = 0.0;    // contact law and history (and the net-force sums a pair loop makes as it goes)
  double net_forces = 0.0;   // the forces deferred across thread ranges, and serial end-of-step reductions
  double integration = 0.0;  // kick, drift, wrap, and the displacement check of the list
  double sampling = 0.0;     // stress and profile samples (sampled steps only)
  double barrier = 0.0;      // waiting at the step's barriers (on one thread 0, or cells-coloured's colour barriers)

  [[nodiscard]] double total() const noexcept {
    return rebuild + pair_loop + net_forces + integration + sampling + barrier;
  }
  KernelPhaseTimes& operator+=(const KernelPhaseTimes& other) noexcept {
    rebuild += other.rebuild;
    pair_loop += other.pair_loop;
    net_forces += other.net_forces;
    integration += other.integration;
    sampling += other.sampling;
    barrier += other.barrier;
    return *this;
  }
};

// The phases by name, in the order reports list them.
struct KernelPhase {
  std::string_view name;
  double KernelPhaseTimes::*seconds;
};
inline constexpr std::array<KernelPhase, 6> kKernelPhases{{{"rebuild", &KernelPhaseTimes::rebuild},
                                                           {"pair_loop", &KernelPhaseTimes::pair_loop},
                                                           {"net_forces", &KernelPhaseTimes::net_forces},
                                                           {"integration", &KernelPhaseTimes::integration},
                                                           {"sampling", &KernelPhaseTimes::sampling},
                                                           {"barrier", &KernelPhaseTimes::barrier}}};

// What every kernel type provides. Kernels are plain classes (no virtual calls
// inside a step); the registry wraps them for run-time selection.
template <class K>
concept ContactKernel = std::constructible_from<K, const KernelSetup&> &&
    requires(K& kernel, const K& const_kernel, const SystemState& in, SystemState& out, bool sample) {
  { K::name } -> std::convertible_to<std::string_view>;
  { K::description } -> std::convertible_to<std::string_view>;
  { K::max_threads } -> std::convertible_to<int>;
  kernel.load(in);                                      // take the state; forces follow from its contacts
  const_kernel.save(out);                               // give it back, contacts sorted by (i, j)
  { kernel.step(sample) } -> std::same_as<StepSample>;  // sample fields filled only if asked
  { const_kernel.counters() } -> std::same_as<KernelCounters>;
  { const_kernel.phase_times() } -> std::same_as<KernelPhaseTimes>;
};

// Whether kernel `name` can continue from `c` for a state of n particles: it
// saved it (for n particles), `id` is a permutation of 0 .. n - 1, and the
// per-slot position, velocity, force and build position are there. A kernel
// then restores its storage order and neighbour structure from it (bitwise
// the run that saved it); otherwise it rebuilds from the physical state.
[[nodiscard]] inline bool continues_from(const KernelContinuation& c, std::string_view name, std::size_t n) {
  if (c.kernel != name || c.id.size() != n || c.position.size() != n || c.velocity.size() != n || c.force.size() != n ||
      c.build_position.size() != n) {
    return false;
  }
  std::vector<bool> seen(n, false);
  for (const std::uint32_t id : c.id) {
    if (id >= n || seen[id]) return false;
    seen[id] = true;
  }
  return true;
}

// Which ContactEvents a kernel implements, as a bit set of 1 << events. A
// kernel without K::contact_events implements `touch` only; every kernel takes
// both force updates (they differ in coefficients, not in work).
template <class K>
[[nodiscard]] constexpr unsigned contact_events_of() {
  if constexpr (requires { K::contact_events; }) {
    return K::contact_events;
  } else {
    return 1u << static_cast<unsigned>(ContactEvents::touch);
  }
}

inline constexpr unsigned kAllContactEvents = (1u << static_cast<unsigned>(ContactEvents::step)) |
                                              (1u << static_cast<unsigned>(ContactEvents::touch)) |
                                              (1u << static_cast<unsigned>(ContactEvents::corrected));

// Optional, for the force-only benchmark: evaluate the contacts at the current
// positions (contact law, history update, net forces) without kick, drift, wrap
// or list rebuild. It advances the contact histories as a step would.
template <class K>
concept ForceOnlyKernel = requires(K& kernel) {
  kernel.evaluate_forces();
};

// Run-time handle on any registered kernel.
class Kernel {
 public:
  virtual ~Kernel() = default;
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
  virtual void load(const SystemState& state) = 0;
  virtual void save(SystemState& state) const = 0;
  virtual StepSample step(bool sample) = 0;
  [[nodiscard]] virtual KernelCounters counters() const = 0;
  // All zero unless the kernel was set up with time_phases.
  [[nodiscard]] virtual KernelPhaseTimes phase_times() const = 0;
  // Cells of the kernel's neighbour grid (0 for a kernel without one), as
  // sized by the last load(): bounded by a few per particle however dilute.
  [[nodiscard]] virtual std::size_t grid_cells() const noexcept = 0;
  [[nodiscard]] virtual bool supports_force_only() const noexcept = 0;
  // Throws std::logic_error when !supports_force_only().
  virtual void evaluate_forces() = 0;
};

template <ContactKernel K>
class KernelAdapter final : public Kernel {
 public:
  explicit KernelAdapter(const KernelSetup& setup) : kernel_(setup) {}
  [[nodiscard]] std::string_view name() const noexcept override { return K::name; }
  void load(const SystemState& state) override { kernel_.load(state); }
  void save(SystemState& state) const override { kernel_.save(state); }
  StepSample step(bool sample) override { return kernel_.step(sample); }
  [[nodiscard]] KernelCounters counters() const override { return kernel_.counters(); }
  [[nodiscard]] KernelPhaseTimes phase_times() const override { return kernel_.phase_times(); }
  [[nodiscard]] std::size_t grid_cells() const noexcept override {
    if constexpr (requires { kernel_.grid_cells(); }) {
      return kernel_.grid_cells();
    } else {
      return 0;
    }
  }
  [[nodiscard]] bool supports_force_only() const noexcept override { return ForceOnlyKernel<K>; }
  void evaluate_forces() override {
    if constexpr (ForceOnlyKernel<K>) {
      kernel_.evaluate_forces();
    } else {
      throw std::logic_error(std::string("kernel '") + std::string(K::name) + "' has no force-only evaluation");
    }
  }

 private:
  K kernel_;
};

}  // namespace shearbench
