#include <shearbench/runs/study_runner.hpp>

#include <algorithm>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include <shearbench/runs/rheology_tables.hpp>

namespace shearbench {

double particle_steps(const RheologyPoint& point) {
  return static_cast<double>(point.scene->particles) * static_cast<double>(point.scene->steps);
}

StudyRun run_study_points(const RheologyStudy& study, const std::vector<const RheologyPoint*>& pending,
                          const std::filesystem::path& out, int jobs, std::size_t already_done,
                          const std::atomic<bool>& stop, const std::function<void(const PointDone&)>& on_done,
                          const std::function<void(const RheologyPoint&, const std::string&)>& on_failure) {
  double pending_work = 0.0;
  for (const RheologyPoint* p : pending) pending_work += particle_steps(*p);
  StudyRun result;
  std::atomic<std::size_t> next{0};
  std::mutex report;
  double work_done = 0.0;
  const auto started = std::chrono::steady_clock::now();
  const auto worker = [&] {
    for (std::size_t k = next++; k < pending.size() && !stop; k = next++) {
      const RheologyPoint& point = *pending[k];
      try {
        const PointRunInfo info = run_rheology_point(point, out / point.id, &stop);
        const std::lock_guard guard(report);
        if (!info.finished) continue;
        ++result.points_done;
        work_done += particle_steps(point);
        write_tables(study, out);
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        const double rate = work_done / elapsed;
        if (on_done) {
          on_done({&point, info, already_done + result.points_done, (pending_work - work_done) / std::max(rate, 1e-9)});
        }
      } catch (const std::exception& error) {
        const std::lock_guard guard(report);
        result.failures.push_back(fmt::format("{}: {}", point.id, error.what()));
        if (on_failure) on_failure(point, error.what());
      }
    }
  };
  std::vector<std::thread> workers;
  for (int j = 1; j < jobs; ++j) workers.emplace_back(worker);
  worker();
  for (std::thread& t : workers) t.join();
  write_tables(study, out);
  result.stopped = stop;
  return result;
}

}  // namespace shearbench
