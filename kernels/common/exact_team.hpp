#pragma once
// A kernel's parallel region must run on exactly the threads it was set up
// for: each thread owns a range of particles (owner_ranges.hpp) or of cells
// and colours, so a team one thread short leaves a range without forces, and
// the run goes on with wrong ones (or crashes). OpenMP gives a region fewer
// threads than num_threads asks for when dynamic adjustment is on
// (OMP_DYNAMIC=true or omp_set_dynamic: libgomp then sizes each team by the
// load average, so a busy machine gets 1 thread), when the thread limit is
// lower (OMP_THREAD_LIMIT), when the region is nested in an active one beyond
// max-active-levels, and when the runtime cannot start a thread.
//
// ExactTeam, made before a region of `threads` threads, turns dynamic
// adjustment off for the calling thread (the kernels cannot honour it: their
// split of the work is fixed between rebuilds) and gives the caller's setting
// back when it goes; it throws std::runtime_error, before the step has changed
// anything, where the thread limit or the nesting allows fewer threads.
// Inside the region, short_team() tells every thread of a short team (they
// all see the same team size) to do nothing, and rethrow_if_short() after the
// region reports it: a short team for any other reason is an error, never a
// silent wrong step.

#include <omp.h>

namespace shearbench::common {

class ExactTeam {
 public:
  explicit ExactTeam(int threads);
  ~ExactTeam();
  ExactTeam(const ExactTeam&) = delete;
  ExactTeam& operator=(const ExactTeam&) = delete;

  // In the region: true on every thread of a team of another size, which
  // then must return without touching the kernel's state.
  [[nodiscard]] bool short_team() noexcept {
    const int team = omp_get_num_threads();
    if (team == threads_) return false;
    if (omp_get_thread_num() == 0) team_ = team;
    return true;
  }

  // After the region: throws std::runtime_error if its team was short.
  void rethrow_if_short() const;

 private:
  int threads_;
  int team_;
  int caller_dynamic_;
};

}  // namespace shearbench::common
