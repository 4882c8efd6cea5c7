#pragma once
// The step of ListKernel (list_kernel.hpp) around its pair-loop policy.
// Included only by the .cpp file of each list kernel, which instantiates it
// explicitly (template class ListKernel<Pairs, Traits>;), so that the pair loop
// and the step around it are compiled there, with that file's options.

#include <omp.h>

#include <algorithm>
#include <cstdint>

#include "common/list_kernel.hpp"
#include "common/phase_clock.hpp"
#include "common/range_step.hpp"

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

// The kernel's part of step_owner_ranges (range_step.hpp) at one step's
// offset.
template <class Pairs, class Traits>
template <class F>
struct ListKernel<Pairs, Traits>::RangeStep {
  ListKernel& kernel;
  double offset;
  std::uint64_t next_step;
  PairConstants constants;

  double kick_range(int thread) {
    if (kernel.setup_.threads == 1) return kernel.kick_drift_wrap(0, kernel.size(), offset);
    return kernel.kick_drift_wrap(kernel.range_begin(thread), kernel.range_end(thread), offset);
  }
  bool list_may_be_stale(double largest) { return kernel.list_may_be_stale(largest, next_step); }
  void rebuild_serially() { kernel.rebuild_serially(offset, next_step); }
  void rebuild_part(int part, int thread) { kernel.rebuild_part(part, thread, offset, next_step); }
  std::uint64_t evaluate_range(int thread) { return kernel.template evaluate_range<F>(thread, constants); }
  void apply_deferred(int thread) { kernel.apply_deferred(thread); }
  void sample_particles(int thread) { kernel.sample_particles(thread); }
};

template <class Pairs, class Traits>
template <class F>
StepSample ListKernel<Pairs, Traits>::step_with() {
  const std::uint64_t next_step = step_ + 1;
  const double offset = setup_.box.offset(next_step, setup_.dt);
  RangeStep<F> range_step{*this, offset, next_step, pair_constants(offset)};
  return this->template step_ranges<F::sampled>(range_step, next_step);
}

template <class Pairs, class Traits>
template <class F>
void ListKernel<Pairs, Traits>::forces_with() {
  const double offset = setup_.box.offset(step_, setup_.dt);
  RangeStep<F> range_step{*this, offset, step_, pair_constants(offset)};
  counters_.contact_updates += forces_owner_ranges(setup_.threads, range_results_, range_step);
}

}  // namespace shearbench::common
