#pragma once
// A list kernel: the struct-of-arrays particles, flat Verlet half list,
// history, threads and net-force order of ListSystem (list_system.hpp) around
// a pair-loop policy, with the kernel's name, description and precision from
// its traits. `soa`, `simd` and `simd-float` are instantiations of it that
// differ only in the pair loop and the traits:
//
//   struct Pairs {
//     template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
//     static std::uint32_t evaluate(const PairConstants&, const ParticleView&, const ListView&,
//                                   std::uint32_t begin, std::uint32_t end, SweepScratch&);
//   };
//   struct Traits {
//     static constexpr std::string_view name = ..., description = ...;
//     // optional: precision ("double" unless given) and crosscheck_tolerance,
//     // read by the registry.
//   };
//
// evaluate() handles the list entries [begin, end) of one sweep as SweepScratch
// describes and returns the number of kept entries. Sheared is false for a box
// without shear (shear_rate == 0): the pair loop then takes the plain periodic
// minimum image and the plain relative velocity, with no Lees-Edwards offset or
// image velocity (physics/features.hpp). The kernel owns everything else (kick,
// drift, wrap, rebuilds, net forces, threads, sampling).
//
// The step is defined in list_engine.hpp, which only the .cpp file of each
// kernel includes, next to its pair loop and with that file's compile options
// (kernels/CMakeLists.txt); it instantiates the kernel there explicitly.

#include <cstdint>

#include <shearbench/kernels/kernel.hpp>
#include <shearbench/kernels/step_features.hpp>

#include "common/list_system.hpp"

namespace shearbench::common {

template <class Pairs, class Traits>
class ListKernel : public Traits, public ListSystem {
 public:
  static constexpr int max_threads = kMaxKernelThreads;
  static constexpr unsigned contact_events = kAllContactEvents;

  // Throws std::invalid_argument for a thread count outside [1, max_threads], a
  // negative skin, or a box not wider than 2 (r0 + skin).
  explicit ListKernel(const KernelSetup& setup);

  // load(), save(), counters() and grid_cells() are ListSystem's.
  StepSample step(bool sample);
  // Contacts at the current positions (history advanced, net forces), without
  // kick, drift, wrap or rebuild.
  void evaluate_forces();

 private:
  // F is a StepFeatures (step_features.hpp), chosen once per step.
  template <class F>
  struct RangeStep;  // the kernel's part of the step (list_engine.hpp)
  template <class F>
  std::uint64_t evaluate_range(int thread, const PairConstants& constants);
  template <class F>
  StepSample step_with();
  template <class F>
  void forces_with();
};

}  // namespace shearbench::common
