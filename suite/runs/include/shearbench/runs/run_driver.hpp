#pragma once
// The one driver of a shear run into a folder, for `shear`, `run` and every
// rheology point: resume from the checkpoint when there is one, checkpoints
// every so often, at the end and on a stop (SIGINT/SIGTERM, or a study's stop
// flag), configuration dumps, progress on a terminal, and the run's files
// (formats/run_files.hpp), written only once the run is done. It returns how
// the run ended; it never ends the process.
//
// A run holds an advisory lock on its output folder (io/output_lock.hpp's
// kFolderLockName in it; a study's points run under the study's) and, when the
// checkpoint is elsewhere, on the checkpoint (`.NAME.lock` beside it), for its
// whole life: a second run into the same output is refused (std::invalid_argument)
// and writes nothing. A folder the run created and left empty (bad input found
// late, a failure, an interruption without a checkpoint) is removed.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <shearbench/harness/shear_run.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

struct RunRequest {
  std::filesystem::path out;         // empty: no files
  std::filesystem::path checkpoint;  // empty: no checkpoints
  // Steps between periodic checkpoints; 0: none (only where the observer
  // asks, at the end and on a stop).
  std::uint64_t checkpoint_every = 10000;
  std::uint64_t dump_every = 0;   // steps between configuration dumps; 0: none
  bool progress = true;           // the packing's and the run's, on a terminal
  std::string command = "shear";  // the summary's "command"
  // A stop flag the caller owns (a study's, shared by its points); null: the
  // driver turns SIGINT and SIGTERM into one while it runs, when it has an
  // output or a checkpoint (without either they end the process as usual).
  const std::atomic<bool>* stop = nullptr;
  bool lock_output = true;    // false: the caller holds a lock over the folder
  bool write_summary = true;  // false: the caller writes its own summary.json
  // Added to the summary under "provenance" (scene file, plan, ...).
  nlohmann::json provenance = nlohmann::json::object();
  // Files copied verbatim into the output folder, name -> contents.
  std::vector<std::pair<std::string, std::string>> extra_files;
};

// What a caller adds to a run (a rheology point: its profile and order
// windows). Every hook is optional.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // The run starts from `initial` (not from a checkpoint).
  virtual void started(const SystemState& /*initial*/, double /*initial_overlap*/) {}
  // The run was resumed from its checkpoint, at run.step().
  virtual void resumed(const ShearRun& /*run*/) {}
  // The next step after `step` at which the run must pause for paused(): the
  // driver never steps past it. The default: no pauses.
  [[nodiscard]] virtual std::uint64_t next_pause(std::uint64_t /*step*/) const {
    return std::numeric_limits<std::uint64_t>::max();
  }
  // At a pause; true: write a checkpoint now.
  virtual bool paused(const ShearRun& /*run*/) { return false; }
  // Just before each checkpoint is written: what must be kept with it.
  virtual void checkpointing(const ShearRun& /*run*/) {}
  // The run is done and its files are written; `summary` is the run's.
  virtual void finished(const ShearRun& /*run*/, const nlohmann::json& /*summary*/) {}
};

enum class RunStatus { finished, interrupted };

struct RunOutcome {
  RunStatus status = RunStatus::finished;
  nlohmann::json summary;         // the run's (finished only)
  std::uint64_t step = 0;         // where the run stands
  std::uint64_t steps_taken = 0;  // by this call
  double wall_seconds = 0.0;      // of this call, the packing included
  // Interrupted: what was kept, for the user ("checkpoint F written: rerun the
  // same command to resume", or that nothing was).
  std::string note;
};

// The scene is the validated one (validate(), shear_scene.hpp): nothing in it
// is checked again. Throws std::invalid_argument for bad requests (a checkpoint
// that is a folder, an output another run holds, a checkpoint of another
// scene) and std::runtime_error when the run goes unstable (the message names
// the last good checkpoint; nothing else is written).
[[nodiscard]] RunOutcome run_into_folder(const CheckedShearScene& scene, const RunRequest& request,
                                         RunObserver* observer = nullptr);

}  // namespace shearbench
