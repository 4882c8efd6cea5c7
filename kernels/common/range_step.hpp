#pragma once
// The step of a kernel whose threads own ranges of particles (owner_ranges.hpp):
// `aos` and the list kernels. On one thread: kick, drift and wrap, a rebuild if
// the list may be stale, the pair loop, the samples. On T threads the same in
// one parallel region: each thread kicks its range, every thread reaches the
// same staleness decision from the same numbers (a rebuild's serial parts run
// on one thread, the rows of each range on their owner), each thread runs the
// pair loop of its range, and after a barrier adds the forces deferred to it;
// its particles are then final and it samples them.
//
// The kernel's part is a Step object (a local class of its step):
//   double kick_range(int thread);           // squared non-affine displacement, the largest
//   bool list_may_be_stale(double largest);  // the same answer on every thread
//   void rebuild_serially();
//   void begin_rebuild();                    // serial: sort, old contacts
//   void build_rows(int thread);
//   void finish_rebuild();                   // serial: join the rows
//   std::uint64_t evaluate_range(int thread);  // pair loop and net forces; the contacts
//   void apply_deferred(int thread);
//   void sample_particles(int thread);       // when Sample

#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace shearbench::common {

// What each thread hands the others through memory during a step.
struct RangeResults {
  explicit RangeResults(int threads)
      : max_displacement(static_cast<std::size_t>(threads), 0.0), contacts(static_cast<std::size_t>(threads), 0) {}
  std::vector<double> max_displacement;  // squared
  std::vector<std::uint64_t> contacts;
};

// A whole step; returns the contacts.
template <bool Sample, class Step>
std::uint64_t step_owner_ranges(int threads, RangeResults& results, Step& s) {
  std::uint64_t contacts = 0;
  if (threads == 1) {
    if (s.list_may_be_stale(s.kick_range(0))) s.rebuild_serially();
    contacts = s.evaluate_range(0);
    if constexpr (Sample) s.sample_particles(0);
    return contacts;
  }
#pragma omp parallel num_threads(threads)
  {
    const int thread = omp_get_thread_num();
    results.max_displacement[static_cast<std::size_t>(thread)] = s.kick_range(thread);
#pragma omp barrier
    double max_squared = 0.0;
    for (const double d : results.max_displacement) max_squared = std::max(max_squared, d);
    if (s.list_may_be_stale(max_squared)) {
#pragma omp single
      s.begin_rebuild();  // implicit barrier
      s.build_rows(thread);
#pragma omp barrier
#pragma omp single
      s.finish_rebuild();
    }
    results.contacts[static_cast<std::size_t>(thread)] = s.evaluate_range(thread);
#pragma omp barrier
    s.apply_deferred(thread);
    // A thread's own particles are final once its deferred forces are in.
    if constexpr (Sample) s.sample_particles(thread);
  }
  for (const std::uint64_t c : results.contacts) contacts += c;
  return contacts;
}

// The pair loop and the deferred forces of a step, at the current positions
// (evaluate_forces): the same sums in the same order, so the net forces equal
// a step's bitwise. Returns the contacts.
template <class Step>
std::uint64_t forces_owner_ranges(int threads, RangeResults& results, Step& s) {
  if (threads == 1) return s.evaluate_range(0);
  std::uint64_t contacts = 0;
#pragma omp parallel num_threads(threads)
  {
    const int thread = omp_get_thread_num();
    results.contacts[static_cast<std::size_t>(thread)] = s.evaluate_range(thread);
#pragma omp barrier
    s.apply_deferred(thread);
  }
  for (const std::uint64_t c : results.contacts) contacts += c;
  return contacts;
}

}  // namespace shearbench::common
