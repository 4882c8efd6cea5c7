#pragma once
// The step of a kernel whose threads own ranges of particles (owner_ranges.hpp):
// `aos` and the list kernels. On one thread: kick, drift and wrap, a rebuild if
// the list may be stale, the pair loop, the samples. On T threads the same in
// one parallel region of exactly T threads (exact_team.hpp): each thread kicks its range, every thread reaches the
// same staleness decision from the same numbers, a rebuild runs as the
// chassis's parts (list_chassis.hpp) on every thread with a barrier after
// each, each thread runs the pair loop of its range, and after a barrier adds
// the forces deferred to it; its particles are then final and it samples them.
//
// With `phases` (KernelSetup::time_phases) each thread laps a PhaseClock at
// every phase boundary and after every barrier, and adds one more barrier at
// the end of the region so that its wait for the slowest thread is counted
// too; the mean over threads is added to *phases. A rebuild's parts count as
// rebuild and the barriers between them as barrier. Clock reads per step and
// thread: 3 on one thread and 7 on T threads, plus 1 on a sampled step and
// 1 (one thread) or 2 per rebuild part (T threads) on a rebuild step.
//
// On more than one thread each range's kick and pair loop are timed into
// RangeResults::busy_seconds, from which the chassis splits the next ranges
// (range_split.hpp).
//
// The kernel's part is a Step object (a local class of its step):
//   double kick_range(int thread);           // squared non-affine displacement, the largest
//   bool list_may_be_stale(double largest);  // the same answer on every thread
//   void rebuild_serially();
//   void rebuild_part(int part, int thread);  // part < kRebuildParts (list_chassis.hpp)
//   std::uint64_t evaluate_range(int thread);  // pair loop and net forces; the contacts
//   void apply_deferred(int thread);
//   void sample_particles(int thread);       // when Sample

#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include <shearbench/kernels/kernel.hpp>

#include "common/exact_team.hpp"
#include "common/phase_clock.hpp"

namespace shearbench::common {

// The parts of a rebuild, with a barrier after each (list_chassis.hpp says
// what each part does).
inline constexpr int kRebuildParts = 7;

// What each thread hands the others through memory during a step.
struct RangeResults {
  explicit RangeResults(int threads)
      : max_displacement(static_cast<std::size_t>(threads), 0.0),
        contacts(static_cast<std::size_t>(threads), 0),
        phase_times(static_cast<std::size_t>(threads)),
        busy_seconds(static_cast<std::size_t>(threads), 0.0) {}
  std::vector<double> max_displacement;  // squared
  std::vector<std::uint64_t> contacts;
  std::vector<KernelPhaseTimes> phase_times;  // of one step, when timed
  // Of one step on more than one thread: each range's kick and pair loop, for
  // the next split by work (range_split.hpp).
  std::vector<double> busy_seconds;
};

// A whole step; returns the contacts. Adds the step's phase times to *phases
// unless it is null.
// With `serial` (or one thread), each part runs for every thread's range in
// turn on the calling thread, the parts in the region's order: every range's
// kick before the staleness decision, every pair loop before any deferred
// forces are added, a range's deferred forces before its samples. Each part
// reads only what the parts before its barrier wrote, so the step is the
// T-thread step bit for bit (team_policy.hpp).
template <bool Sample, class Step>
std::uint64_t step_owner_ranges(int threads, bool serial, RangeResults& results, Step& s, KernelPhaseTimes* phases) {
  using P = KernelPhaseTimes;
  std::uint64_t contacts = 0;
  if (threads == 1 || serial) {
    PhaseClock clock(phases != nullptr);
    double largest = 0.0;
    for (int t = 0; t < threads; ++t) {
      const double start = threads > 1 ? omp_get_wtime() : 0.0;
      largest = std::max(largest, s.kick_range(t));
      if (threads > 1) results.busy_seconds[static_cast<std::size_t>(t)] = omp_get_wtime() - start;
    }
    const bool stale = s.list_may_be_stale(largest);
    clock.lap(&P::integration);
    if (stale) {
      s.rebuild_serially();
      clock.lap(&P::rebuild);
    }
    for (int t = 0; t < threads; ++t) {
      const double start = threads > 1 ? omp_get_wtime() : 0.0;
      contacts += s.evaluate_range(t);
      if (threads > 1) results.busy_seconds[static_cast<std::size_t>(t)] += omp_get_wtime() - start;
    }
    clock.lap(&P::pair_loop);
    if (threads > 1) {
      for (int t = 0; t < threads; ++t) s.apply_deferred(t);
      clock.lap(&P::net_forces);
    }
    if constexpr (Sample) {
      for (int t = 0; t < threads; ++t) s.sample_particles(t);
      clock.lap(&P::sampling);
    }
    if (phases != nullptr) *phases += clock.times();
    return contacts;
  }
  ExactTeam team(threads);
#pragma omp parallel num_threads(threads)
  if (!team.short_team()) {
    const int thread = omp_get_thread_num();
    PhaseClock clock(phases != nullptr);
    const double kick_start = omp_get_wtime();
    results.max_displacement[static_cast<std::size_t>(thread)] = s.kick_range(thread);
    double busy = omp_get_wtime() - kick_start;
    clock.lap(&P::integration);
#pragma omp barrier
    clock.lap(&P::barrier);
    double max_squared = 0.0;
    for (const double d : results.max_displacement) max_squared = std::max(max_squared, d);
    if (s.list_may_be_stale(max_squared)) {
      for (int part = 0; part < kRebuildParts; ++part) {
        s.rebuild_part(part, thread);
        clock.lap(&P::rebuild);
#pragma omp barrier
        clock.lap(&P::barrier);
      }
    }
    const double pair_start = omp_get_wtime();
    results.contacts[static_cast<std::size_t>(thread)] = s.evaluate_range(thread);
    busy += omp_get_wtime() - pair_start;
    results.busy_seconds[static_cast<std::size_t>(thread)] = busy;
    clock.lap(&P::pair_loop);
#pragma omp barrier
    clock.lap(&P::barrier);
    s.apply_deferred(thread);
    clock.lap(&P::net_forces);
    // A thread's own particles are final once its deferred forces are in.
    if constexpr (Sample) {
      s.sample_particles(thread);
      clock.lap(&P::sampling);
    }
    if (clock.enabled()) {
      // The wait for the slowest thread, which the region's end would hide.
#pragma omp barrier
      clock.lap(&P::barrier);
      results.phase_times[static_cast<std::size_t>(thread)] = clock.times();
    }
  }
  team.rethrow_if_short();
  if (phases != nullptr) *phases += mean_over_threads(results.phase_times.data(), threads);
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
  ExactTeam team(threads);
#pragma omp parallel num_threads(threads)
  if (!team.short_team()) {
    const int thread = omp_get_thread_num();
    results.contacts[static_cast<std::size_t>(thread)] = s.evaluate_range(thread);
#pragma omp barrier
    s.apply_deferred(thread);
  }
  team.rethrow_if_short();
  for (const std::uint64_t c : results.contacts) contacts += c;
  return contacts;
}

}  // namespace shearbench::common
