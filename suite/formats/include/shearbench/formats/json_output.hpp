#pragma once
// JSON pieces shared by the subcommands.

#include <optional>

#include <nlohmann/json.hpp>

#include <shearbench/physics/units.hpp>
#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

// {"xx": ..., "yy": ..., "zz": ..., "xy": ..., "xz": ..., "yz": ...}
[[nodiscard]] nlohmann::json tensor_json(const Mat3& tensor);

// A shear scene's parameters, every field of scene_fields.hpp under its
// summary key (the parameters of a run's summary.json).
[[nodiscard]] nlohmann::json scene_parameters_json(const ShearScene& scene);

// A value or null.
[[nodiscard]] nlohmann::json optional_json(const std::optional<double>& value);

// {"contact_time": T_c or null, "restitution": e, "sticks": bool}
[[nodiscard]] nlohmann::json outcome_json(const std::optional<double>& contact_time, double restitution);

// A collision's setup: ratio, dt, model, kernel, phase, scheme and the measured
// approach speed (collide --json, run of a collision scene).
[[nodiscard]] nlohmann::json collision_parameters_json(const CollisionSetup& setup, double approach_speed);

// Git revision, compiler and flags of this build.
[[nodiscard]] nlohmann::json build_json();

// The OpenMP settings this process runs with (openmp_defaults.hpp):
// {"settings": {VARIABLE: {"value": text or null, "source": "user" | "default" | "unset"}, ...},
//  "re_executed": bool, "note": text or null}.
[[nodiscard]] nlohmann::json openmp_json();

}  // namespace shearbench
