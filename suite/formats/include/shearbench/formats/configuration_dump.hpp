#pragma once
// Particle configurations of a shear run as extended XYZ (OVITO, ASE, ...):
// one frame every N steps, with the Lees-Edwards box as a sheared cell
// (reference/PHYSICS.md sections 6.1 and 8). Units: those of the scene (a, m,
// T_n = sqrt(m/K)).
//
// A frame is
//   N
//   Lattice="L 0 0 0 L 0 offset 0 L" Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:velo:R:3:forces:R:3:contacts:I:1
//   Time=t step=n strain=gamma_t pbc="T T T"
//   X x y z id a vx vy vz fx fy fz contacts      (one line per particle, by id)
// with the third cell vector carrying the image offset of the cell above, the
// velocity at the frame's time, v(t) = v(t - dt/2) + F(t) dt/(2m) (lab frame),
// and F the net contact force, the sum of f n over the particle's contacts
// (the event corrections of the `*-event` schemes are not part of it).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <shearbench/physics/system_state.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

// The file's name in a run's output folder (`shear --dump-every`, `run`).
inline constexpr const char* kConfigurationDumpFile = "configurations.xyz";

// One frame of `state` (time state.step * scene.dt).
[[nodiscard]] std::string extended_xyz_frame(const ShearScene& scene, const SystemState& state);

// Throws std::invalid_argument naming the value when a dump is requested
// (every > 0) without an output folder, or every exceeds the run's steps.
void validate_configuration_dump(std::uint64_t every, const std::filesystem::path& out, std::uint64_t steps);

// Appends a frame every `every` steps to `path` while a run goes on. The frames
// go to path + ".partial", which becomes `path` at finish(); a run stopped
// early (SIGINT) leaves the partial file for its resume, which keeps the frames
// up to its checkpoint's step and drops later ones. A run that fails (an
// exception unwinding past the dump) removes the partial file.
class ConfigurationDump {
 public:
  // every = 0: no dump, every call does nothing. `state` is where the run
  // starts (step 0, or the checkpoint's step when resuming): its frame is
  // written when its step is a multiple of every and not already in the file.
  ConfigurationDump(std::filesystem::path path, const ShearScene& scene, std::uint64_t every, const SystemState& state,
                    bool resuming);
  ConfigurationDump(const ConfigurationDump&) = delete;
  ConfigurationDump& operator=(const ConfigurationDump&) = delete;
  ~ConfigurationDump();

  [[nodiscard]] bool due(std::uint64_t step) const noexcept { return every_ != 0 && step % every_ == 0; }
  // Appends the frame of `state`; throws std::runtime_error naming the file
  // when it cannot be written.
  void write(const SystemState& state);
  // Renames the partial file to the dump's path.
  void finish();

 private:
  std::filesystem::path path_;
  std::filesystem::path partial_;
  ShearScene scene_;
  std::uint64_t every_ = 0;
  std::optional<std::uint64_t> last_step_;  // of the last frame in the file
  bool finished_ = false;
  int uncaught_ = 0;  // std::uncaught_exceptions() at construction
};

}  // namespace shearbench
