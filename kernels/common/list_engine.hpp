#pragma once
// The whole step of a struct-of-arrays kernel around a pair-loop policy:
//
//   struct Pairs {
//     template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
//     static std::uint32_t evaluate(const PairConstants&, const ParticleView&, const ListView&,
//                                   std::uint32_t begin, std::uint32_t end, SweepScratch&);
//   };
//
// evaluate() handles the list entries [begin, end) of one sweep as SweepScratch
// (soa_system.hpp) describes and returns the number of kept entries. Sheared is
// false for a box without shear (shear_rate == 0): the pair loop then takes the
// plain periodic minimum image and the plain relative velocity, with no
// Lees-Edwards offset or image velocity (physics/features.hpp). The engine
// owns everything else (kick, drift, wrap, rebuilds, net forces, threads,
// sampling). Included only by the .cpp file of each kernel, which instantiates it.

#include <omp.h>

#include <cstdint>
#include <utility>
#include <vector>

#include <shearbench/kernels/law_dispatch.hpp>

#include "common/list_system.hpp"

namespace shearbench::common {

template <class Pairs>
class ListEngine : public ListSystem {
 public:
  using ListSystem::ListSystem;

  StepSample step(bool sample) {
    return with_law([&]<ContactModel Model, ContactEvents Events, bool Sheared>() {
      return sample ? step_with<Model, Events, Sheared, true>() : step_with<Model, Events, Sheared, false>();
    });
  }

  // Contacts at the current positions (history advanced, net forces), without
  // kick, drift, wrap or rebuild.
  void evaluate_forces() {
    with_law([&]<ContactModel Model, ContactEvents Events, bool Sheared>() { forces_with<Model, Events, Sheared>(); });
  }

 private:
  // The run-time model, contact events and shear as template arguments, once
  // per step (law_dispatch.hpp).
  template <class F>
  decltype(auto) with_law(F&& f) {
    return with_contact_law_and_shear(setup_, std::forward<F>(f));
  }

  template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
  std::uint64_t evaluate_range(int thread, const PairConstants& constants) {
    clear_deferred(thread);
    SweepScratch& scratch = sweep_scratch_[static_cast<std::size_t>(thread)];
    const ParticleView particles = particle_view();
    const ListView list = list_view();
    const std::size_t first = range_begin(thread), last = range_end(thread);
    std::uint64_t contacts = 0;
    // Sweeps of kSweep rows from the top of the range down (the fixed order of
    // the net-force sums); a sweep's scratch stays in L1.
    for (std::size_t sweep_end = last; sweep_end > first;) {
      const std::size_t sweep_begin = std::max(first, (sweep_end - 1) / kSweep * kSweep);
      const std::uint32_t kept = Pairs::template evaluate<Model, Events, Sheared, Sample>(
          constants, particles, list, row_start_[sweep_begin], row_start_[sweep_end], scratch);
      contacts += accumulate_sweep<Sample>(thread, sweep_begin, sweep_end, scratch, kept);
      sweep_end = sweep_begin;
    }
    return contacts;
  }

  template <ContactModel Model, ContactEvents Events, bool Sheared, bool Sample>
  StepSample step_with() {
    const std::size_t n = size();
    const std::uint64_t next_step = step_ + 1;
    const double offset = setup_.box.offset(next_step, setup_.dt);
    const PairConstants constants = pair_constants(offset);
    if constexpr (Sample) reset_block_samples();

    std::uint64_t contacts = 0;
    if (setup_.threads == 1) {
      if (list_may_be_stale(kick_drift_wrap(0, n, offset), next_step)) {
        rebuild_serially(offset, contacts_for_rebuild(), next_step);
      }
      contacts = evaluate_range<Model, Events, Sheared, Sample>(0, constants);
      if constexpr (Sample) sample_particles(0);
    } else {
#pragma omp parallel num_threads(setup_.threads)
      {
        const int thread = omp_get_thread_num();
        const double kick_start = omp_get_wtime();
        thread_max_displacement_[static_cast<std::size_t>(thread)] =
            kick_drift_wrap(range_begin(thread), range_end(thread), offset);
        thread_busy_seconds_[static_cast<std::size_t>(thread)] += omp_get_wtime() - kick_start;
#pragma omp barrier
        double max_squared = 0.0;
        for (const double d : thread_max_displacement_) max_squared = std::max(max_squared, d);
        // Every thread reaches the same decision from the same numbers.
        if (list_may_be_stale(max_squared, next_step)) {
#pragma omp single
          begin_rebuild(contacts_for_rebuild());  // implicit barrier
          build_rows(thread, offset);
#pragma omp barrier
#pragma omp single
          finish_rebuild(next_step);
        }
        const double pairs_start = omp_get_wtime();
        thread_contacts_[static_cast<std::size_t>(thread)] =
            evaluate_range<Model, Events, Sheared, Sample>(thread, constants);
        thread_busy_seconds_[static_cast<std::size_t>(thread)] += omp_get_wtime() - pairs_start;
#pragma omp barrier
        apply_deferred(thread);
        // A thread's own particles are final once its deferred forces are in.
        if constexpr (Sample) sample_particles(thread);
      }
      for (const std::uint64_t c : thread_contacts_) contacts += c;
    }
    step_ = next_step;
    ++counters_.steps;
    counters_.contact_updates += contacts;
    if constexpr (Sample) return collect_samples(contacts);
    StepSample result;
    result.contacts = contacts;
    return result;
  }

  template <ContactModel Model, ContactEvents Events, bool Sheared>
  void forces_with() {
    const PairConstants constants = pair_constants(setup_.box.offset(step_, setup_.dt));
    std::uint64_t contacts = 0;
    if (setup_.threads == 1) {
      contacts = evaluate_range<Model, Events, Sheared, false>(0, constants);
    } else {
#pragma omp parallel num_threads(setup_.threads)
      {
        const int thread = omp_get_thread_num();
        thread_contacts_[static_cast<std::size_t>(thread)] =
            evaluate_range<Model, Events, Sheared, false>(thread, constants);
#pragma omp barrier
        apply_deferred(thread);
      }
      for (const std::uint64_t c : thread_contacts_) contacts += c;
    }
    counters_.contact_updates += contacts;
  }
};

}  // namespace shearbench::common
