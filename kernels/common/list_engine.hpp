#pragma once
// The step of ListKernel (list_kernel.hpp) around its pair-loop policy.
// Included only by the .cpp file of each list kernel, which instantiates it
// explicitly (template class ListKernel<Pairs, Traits>;), so that the pair loop
// and the step around it are compiled there, with that file's options.

#include <omp.h>

#include <algorithm>
#include <cstdint>

#include "common/list_kernel.hpp"

namespace shearbench::common {

template <class Pairs, class Traits>
ListKernel<Pairs, Traits>::ListKernel(const KernelSetup& setup) : ListSystem(setup, Traits::name, max_threads) {}

template <class Pairs, class Traits>
StepSample ListKernel<Pairs, Traits>::step(bool sample) {
  return with_step_features(setup_, sample, [&]<class F>() { return step_with<F>(); });
}

template <class Pairs, class Traits>
void ListKernel<Pairs, Traits>::evaluate_forces() {
  with_step_features(setup_, false, [&]<class F>() { forces_with<F>(); });
}

template <class Pairs, class Traits>
template <class F>
std::uint64_t ListKernel<Pairs, Traits>::evaluate_range(int thread, const PairConstants& constants) {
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
    const std::uint32_t kept = Pairs::template evaluate<F::model, F::events, F::sheared, F::sampled>(
        constants, particles, list, row_start_[sweep_begin], row_start_[sweep_end], scratch);
    contacts += accumulate_sweep<F::sampled>(thread, sweep_begin, sweep_end, scratch, kept);
    sweep_end = sweep_begin;
  }
  return contacts;
}

template <class Pairs, class Traits>
template <class F>
StepSample ListKernel<Pairs, Traits>::step_with() {
  constexpr bool Sample = F::sampled;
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
    contacts = evaluate_range<F>(0, constants);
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
      thread_contacts_[static_cast<std::size_t>(thread)] = evaluate_range<F>(thread, constants);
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

template <class Pairs, class Traits>
template <class F>
void ListKernel<Pairs, Traits>::forces_with() {
  const PairConstants constants = pair_constants(setup_.box.offset(step_, setup_.dt));
  std::uint64_t contacts = 0;
  if (setup_.threads == 1) {
    contacts = evaluate_range<F>(0, constants);
  } else {
#pragma omp parallel num_threads(setup_.threads)
    {
      const int thread = omp_get_thread_num();
      thread_contacts_[static_cast<std::size_t>(thread)] = evaluate_range<F>(thread, constants);
#pragma omp barrier
      apply_deferred(thread);
    }
    for (const std::uint64_t c : thread_contacts_) contacts += c;
  }
  counters_.contact_updates += contacts;
}

}  // namespace shearbench::common
