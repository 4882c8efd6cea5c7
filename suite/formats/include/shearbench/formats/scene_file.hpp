#pragma once
// Scene files: a small TOML file naming everything one run needs (the particles,
// the contact model and its parameters, the box and shear rate, the step and
// run length, what to sample and how often, the output folder and the seed).
// See scenes/README.md for the keys. Values are dimensional in the units of
// physics/units.hpp; times are in the scene's own T_n = sqrt(m/K).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <shearbench/harness/collision.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

enum class SceneKind { collision, shear };

struct Scene {
  std::string name;
  SceneKind kind = SceneKind::shear;
  ShearScene shear;                   // kind == shear
  CollisionSetup collision;           // kind == collision (reduced units: ratio, dt / T_n)
  std::string output;                 // output folder, relative to the working directory
  std::uint64_t dump_every = 0;       // sampling.dump_every: steps between configuration dumps; 0: none
  std::optional<std::string> kernel;  // requested; empty = the planner chooses
  std::optional<int> threads;         // requested; empty = the planner chooses
  // Of the pair arithmetic: "double" (the default), "float" or "auto" (the
  // planner chooses; plan.hpp states the rule).
  std::string precision = "double";
  std::string source;  // the file's text, copied into the output folder
  std::string origin;  // the file's name, for messages
};

// Throws std::invalid_argument naming the file, the key, the value and the
// allowed range or type: for unknown keys, wrong types, missing keys and the
// values the file's own form needs (those converted to others, counts before
// they are narrowed). A shear scene's values are checked by
// checked_shear_scene, once its kernel and threads are known (planned).
[[nodiscard]] Scene parse_scene(std::string_view text, const std::string& origin);
[[nodiscard]] Scene load_scene(const std::filesystem::path& path);

// A scene file that parse_scene reads back as `scene` (every field of
// scene_fields.hpp that a file can hold, each in its shortest round-trip
// form), named `name`, with sampling.dump_every = `dump_every` when it is not 0
// (a file's key, not a field of the scene). Throws std::invalid_argument
// naming a count that TOML's 64-bit signed integers cannot hold.
[[nodiscard]] std::string shear_scene_file(const ShearScene& scene, std::string_view name,
                                           std::uint64_t dump_every = 0);

// The shear scene of a parsed file (with the kernel and threads it holds by
// then), checked once by validate(); its errors name the file.
[[nodiscard]] CheckedShearScene checked_shear_scene(const Scene& scene);

}  // namespace shearbench
