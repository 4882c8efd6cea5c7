#pragma once
// Executes a shear scene for the command line: progress on a terminal,
// checkpoints (resumed from when present, written periodically, at the end and
// on SIGINT/SIGTERM), and the output folder, written only once the input is
// known to be good. Shared by `shear` and `run`.
//
// A run holds an advisory lock on its output folder (the lock file
// output_lock.hpp's kFolderLockName in it) and, when the checkpoint is
// elsewhere, on the checkpoint (`.NAME.lock` beside it), for its whole life:
// a second run into the same output is refused (exit 2) and writes nothing. A
// folder the run created and left empty (bad input found late, a failure, an
// interruption without a checkpoint) is removed.

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

struct ShearExecution {
  std::filesystem::path out;         // empty: no files
  std::filesystem::path checkpoint;  // empty: no checkpoints
  std::uint64_t checkpoint_every = 10000;
  std::uint64_t dump_every = 0;  // steps between configuration dumps; 0: none
  bool progress = true;
  // Added to the summary under "provenance" (scene file, plan, ...).
  nlohmann::json provenance = nlohmann::json::object();
  // Files copied verbatim into the output folder, name -> contents.
  std::vector<std::pair<std::string, std::string>> extra_files;
};

// Returns the summary (also written as summary.json). On interruption (SIGINT,
// SIGTERM, when there is an output or a checkpoint) writes the checkpoint if one
// was asked for, releases the output, and exits the process with status 130.
// The scene is the validated one (validate(), shear_scene.hpp): nothing in it
// is checked again.
nlohmann::json execute_shear(const CheckedShearScene& scene, const ShearExecution& execution);

}  // namespace shearbench
