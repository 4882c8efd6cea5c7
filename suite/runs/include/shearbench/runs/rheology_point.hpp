#pragma once
// One point of a rheology study, run to its strain budget in its own folder and
// resumable at any step, then analysed: the steady state cut from the data, the
// mean stresses with standard errors and autocorrelation times, C2, the velocity
// profile per window and the shear band it may show, and the crystal order
// (reference/PHYSICS.md sections 7, 10 and 11).
//
// The folder holds, while the point runs:
//   checkpoint.bin                  the run (ShearRun::write_checkpoint)
//   windows.json, windows.prev.json the profile/order windows so far, tagged with
//                                   the step they belong to (the one matching
//                                   the checkpoint is used on resume)
// and, once it is done:
//   stress_series.csv, velocity_profile.csv  the run's (formats/run_files.hpp)
//   profiles.csv  per window and z bin: v_x mean, standard error, particle samples
//   order.csv     per window: Q6 and the fcc (111) translational order
//   summary.json  the analysis (its presence marks the point done), with its
//                 provenance: the version and git revision of the build that
//                 finished it and of every build that ran part of it, in order,
//                 and under "run" the run's own summary (run_files.hpp)
// Units: the scene's (a, m, T_n); stresses tension positive unless named P.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include <shearbench/runs/rheology_study.hpp>

namespace shearbench {

// Whether a point's folder holds its results (suite/studies/README.md, "When
// a point is done"): done when its summary.json parses, is this point's, has
// the keys the study's tables read, and records this point's scene. A summary
// that is missing is "to do"; one that is damaged (not a file, not JSON, not
// this point's, keys missing or of another type) is "to do" with `damage`
// saying what is wrong with which file, and is recomputed from the point's
// checkpoint. A summary that records another value of a scene field than the
// study now gives (N, phi, dt, scheme, kernel, strain, ...; not the thread
// count, which changes no result) throws std::invalid_argument naming the
// point, the key and both values: its results are of another point.
struct PointStatus {
  bool done = false;
  std::string damage;      // empty unless a present summary.json does not count
  nlohmann::json summary;  // the parsed summary.json when done (what the tables read)
};
[[nodiscard]] PointStatus rheology_point_status(const std::filesystem::path& folder, const RheologyPoint& point);

// The parameters a point's summary records: every scene field
// (scene_parameters_json) and the point's own (restitution, T_n/T_r,
// gamma T_n, strain, box side).
[[nodiscard]] nlohmann::json point_parameters_json(const RheologyPoint& point);

struct PointRunInfo {
  std::uint64_t steps_taken = 0;  // by this call
  double wall_seconds = 0.0;      // of this call
  bool finished = false;          // false: stopped by *stop, checkpoint written
};

// Runs (or resumes, when checkpoint.bin is there) the point into `folder`,
// creating it, through the one run driver (run_driver.hpp) with the point's
// windows as its observer. Calls `progress` with the fraction done after each
// window. Checks *stop at every step; on a stop writes the
// checkpoint and returns unfinished. Throws std::runtime_error (nothing
// overwritten) when the run goes unstable, std::invalid_argument for a folder
// that holds another point's checkpoint.
PointRunInfo run_rheology_point(const RheologyPoint& point, const std::filesystem::path& folder,
                                const std::atomic<bool>* stop = nullptr,
                                const std::function<void(double)>& progress = {});

}  // namespace shearbench
