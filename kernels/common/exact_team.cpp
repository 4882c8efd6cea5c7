#include "common/exact_team.hpp"

#include <stdexcept>
#include <string>

namespace shearbench::common {

ExactTeam::ExactTeam(int threads) : threads_(threads), team_(threads), caller_dynamic_(omp_get_dynamic()) {
  const int limit = omp_get_thread_limit();
  if (limit < threads) {
    throw std::runtime_error("the OpenMP thread limit (OMP_THREAD_LIMIT) is " + std::to_string(limit) +
                             ", below threads = " + std::to_string(threads) +
                             ": run with threads <= " + std::to_string(limit) + " or raise the limit");
  }
  // A team of one is what a nested region gets anyway.
  if (threads > 1 && omp_get_active_level() >= omp_get_max_active_levels()) {
    throw std::runtime_error("threads = " + std::to_string(threads) +
                             " asked for inside an active OpenMP parallel region at level " +
                             std::to_string(omp_get_active_level()) +
                             ", where max-active-levels = " + std::to_string(omp_get_max_active_levels()) +
                             " allows no nested team: run the kernel with threads = 1 there, or raise "
                             "OMP_MAX_ACTIVE_LEVELS");
  }
  if (caller_dynamic_ != 0) omp_set_dynamic(0);
}

ExactTeam::~ExactTeam() {
  if (caller_dynamic_ != 0) omp_set_dynamic(caller_dynamic_);
}

void ExactTeam::rethrow_if_short() const {
  if (team_ == threads_) return;
  throw std::runtime_error("the OpenMP runtime started " + std::to_string(team_) +
                           " of threads = " + std::to_string(threads_) +
                           " for a kernel's step, which needs all of them: the step was not run");
}

}  // namespace shearbench::common
