#include <shearbench/harness/scene_fields.hpp>

#include <cmath>

#include <fmt/format.h>

namespace shearbench {
namespace {

SceneValue particles(const ShearScene& s) { return static_cast<std::uint64_t>(s.particles); }
SceneValue volume_fraction(const ShearScene& s) { return s.volume_fraction; }
SceneValue radius(const ShearScene& s) { return s.radius; }
SceneValue mass(const ShearScene& s) { return s.mass; }
SceneValue model(const ShearScene& s) { return std::string(to_string(s.model)); }
SceneValue stiffness(const ShearScene& s) { return s.law.stiffness; }
SceneValue dashpot(const ShearScene& s) { return s.law.dashpot; }
SceneValue contact_distance(const ShearScene& s) { return s.law.contact_distance; }
SceneValue shear_rate(const ShearScene& s) { return s.shear_rate; }
SceneValue dt(const ShearScene& s) { return s.dt; }
SceneValue warmup_steps(const ShearScene& s) { return s.warmup_steps; }
SceneValue sample_every(const ShearScene& s) { return s.sample_every; }
SceneValue profile_bins(const ShearScene& s) { return static_cast<std::uint64_t>(s.profile_bins); }
SceneValue seed(const ShearScene& s) { return s.seed; }
SceneValue packing_sweeps(const ShearScene& s) { return static_cast<std::uint64_t>(s.packing_sweeps); }
SceneValue skin(const ShearScene& s) { return s.skin; }
SceneValue scheme(const ShearScene& s) { return std::string(to_string(s.scheme)); }
SceneValue initial(const ShearScene& s) { return std::string(to_string(s.initial)); }
SceneValue steps(const ShearScene& s) { return s.steps; }
SceneValue kernel(const ShearScene& s) { return s.kernel; }
SceneValue threads(const ShearScene& s) { return static_cast<std::uint64_t>(s.threads); }
SceneValue stability_check(const ShearScene& s) { return s.stability_check; }

// contact.dashpot, or contact.ratio = 0 for an undamped series contact
// (R infinite), which a scene file cannot write as a dashpot.
SceneFileEntry dashpot_entry(const ShearScene& s) {
  if (std::isinf(s.law.dashpot)) return SceneFileEntry{"contact", "ratio", 0.0};
  return SceneFileEntry{"contact", "dashpot", s.law.dashpot};
}
// run.skin is in radii.
SceneFileEntry skin_entry(const ShearScene& s) { return {"run", "skin", s.skin / s.radius}; }

const SceneField kFields[] = {
    {"particles", "n", "N", false, particles, "particles", "count"},
    {"volume_fraction", "phi", "phi", false, volume_fraction, "particles", "volume_fraction"},
    {"radius", "radius", "a", false, radius, "particles", "radius"},
    {"mass", "mass", "m", false, mass, "particles", "mass"},
    {"model", "model", "model", false, model, "contact", "model"},
    {"law", "stiffness", "K", false, stiffness, "contact", "stiffness"},
    {"law", "dashpot", "R", false, dashpot, "contact", "dashpot", dashpot_entry},
    {"law", "contact_distance", "r0", false, contact_distance, "contact", "contact_distance"},
    {"shear_rate", "shear_rate", "gamma", false, shear_rate, "flow", "shear_rate"},
    {"dt", "dt", "dt", false, dt, "time", "dt"},
    {"warmup_steps", "warmup", "warmup", false, warmup_steps, "time", "warmup_steps"},
    {"sample_every", "sample_every", "sample_every", false, sample_every, "sampling", "stress_every"},
    {"profile_bins", "profile_bins", "bins", false, profile_bins, "sampling", "profile_bins"},
    {"seed", "seed", "seed", false, seed, "run", "seed"},
    {"packing_sweeps", "packing_sweeps", "sweeps", false, packing_sweeps, "particles", "packing_sweeps"},
    {"skin", "skin", "skin", false, skin, "run", "skin", skin_entry},
    {"scheme", "scheme", "scheme", false, scheme, "contact", "scheme"},
    {"initial", "initial", "initial", true, initial, "particles", "initial"},
    {"steps", "steps", "", false, steps, "time", "steps"},
    {"kernel", "kernel", "", false, kernel, "run", "kernel"},
    {"threads", "threads", "", false, threads, "run", "threads"},
    {"stability_check", "stability_check", "", false, stability_check, "", ""},
};

std::string text_of(const SceneValue& value) {
  return std::visit(
      [](const auto& v) {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, bool>)
          return std::string(v ? "true" : "false");
        else
          return fmt::format("{}", v);  // shortest round-trip for doubles
      },
      value);
}

}  // namespace

std::span<const SceneField> scene_fields() { return kFields; }

std::optional<SceneFileEntry> scene_file_entry(const SceneField& field, const ShearScene& scene) {
  if (field.file_table.empty()) return std::nullopt;
  if (field.file_entry_override) return field.file_entry_override(scene);
  return SceneFileEntry{field.file_table, field.file_key, field.value(scene)};
}

std::string scene_fingerprint(const ShearScene& s) {
  static const ShearScene defaults{};
  std::string fingerprint;
  for (const SceneField& field : kFields) {
    if (field.fingerprint_key.empty()) continue;
    if (field.fingerprint_only_if_not_default && field.value(s) == field.value(defaults)) continue;
    if (!fingerprint.empty()) fingerprint += ' ';
    fingerprint += fmt::format("{}={}", field.fingerprint_key, text_of(field.value(s)));
  }
  return fingerprint;
}

}  // namespace shearbench
