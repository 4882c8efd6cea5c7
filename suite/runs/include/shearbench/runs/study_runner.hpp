#pragma once
// A study's pending points run into their folders, `jobs` side by side (one
// thread each), under the study's lock and stop flag: each point a resumable
// run (rheology_point.hpp), the study's tables rewritten after every point
// done (rheology_tables.hpp), so that an interrupted study's tables are current.

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <shearbench/runs/rheology_point.hpp>
#include <shearbench/runs/rheology_study.hpp>

namespace shearbench {

// N steps of a point: its cost.
[[nodiscard]] double particle_steps(const RheologyPoint& point);

// One point done, for the caller's progress line.
struct PointDone {
  const RheologyPoint* point = nullptr;
  PointRunInfo run;
  std::size_t points_done = 0;     // of the study's selected points, this one included
  double remaining_seconds = 0.0;  // at this run's rate so far
};

struct StudyRun {
  std::size_t points_done = 0;        // this call's
  std::vector<std::string> failures;  // "POINT: what", a point that threw
  bool stopped = false;               // *stop was set: the running points wrote their checkpoints
};

// Runs `pending` (points of `study` not done) into `out`/POINT; `already_done`
// counts the selected points done before. Calls `on_done` (serialised) after
// each point finishes and `on_failure` (the point, what it threw) after each
// that throws; a failure does not stop the others.
[[nodiscard]] StudyRun run_study_points(
    const RheologyStudy& study, const std::vector<const RheologyPoint*>& pending, const std::filesystem::path& out,
    int jobs, std::size_t already_done, const std::atomic<bool>& stop,
    const std::function<void(const PointDone&)>& on_done,
    const std::function<void(const RheologyPoint&, const std::string&)>& on_failure);

}  // namespace shearbench
