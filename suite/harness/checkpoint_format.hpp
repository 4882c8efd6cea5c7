#pragma once
// What a shear checkpoint holds, and its binary file format (private to the
// harness). The format is native-endian doubles and integers behind a magic
// string and a format version, followed by a 64-bit checksum of all that
// precedes it: a checkpoint is for resuming on the same kind of machine, not
// for archiving, and a damaged one is refused rather than resumed.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <shearbench/physics/system_state.hpp>
#include <shearbench/harness/shear_run.hpp>

namespace shearbench {

// The running sums of a shear run.
struct ShearProgress {
  std::uint64_t step = 0;
  std::vector<StressSample> samples;
  Mat3 sum_collisional = Mat3::Zero();
  Mat3 sum_streaming = Mat3::Zero();
  double sum_contacts_per_particle = 0.0;
  std::uint64_t averaged_samples = 0;
  std::vector<double> profile_velocity_sum;
  std::vector<double> profile_count;
  // Per bin, over the averaged samples in which the bin held a particle: the
  // sum of the sample's bin mean v_x, of its square, and the number of them
  // (for the standard error of the profile).
  std::vector<double> profile_mean_sum;
  std::vector<double> profile_mean_square_sum;
  std::vector<double> profile_mean_samples;
  std::vector<RunSegment> segments;  // kernel and threads of each stretch of steps
  std::uint64_t rebuilds = 0;
  std::uint64_t contact_updates = 0;
  double wall_seconds = 0.0;      // stepping time over all sessions of the run
  std::uint64_t timed_steps = 0;  // steps taken in that time
};

struct ShearCheckpoint {
  std::string scene;  // scene_fingerprint of the run (scene_fields.hpp)
  SystemState state;
  ShearProgress progress;
};

void write_checkpoint(const std::filesystem::path& path, const ShearCheckpoint& checkpoint);
// Throws std::invalid_argument naming the file and what is wrong when it is
// missing, truncated, damaged (its checksum does not match) or not a checkpoint
// of this format version.
[[nodiscard]] ShearCheckpoint read_checkpoint(const std::filesystem::path& path);

}  // namespace shearbench
