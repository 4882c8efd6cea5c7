#pragma once
// Every field of a ShearScene once, with its name in each place a scene is
// written: the parameters of a run's summary, the checkpoint's fingerprint
// (what a resumed run must share with the run that wrote it) and a scene file
// (suite/scenes/README.md). The three writers iterate this table, so a field
// is in all of them or, by a choice made here, deliberately left out of one;
// SceneFields.CoverEveryMemberOfShearScene fails when ShearScene gains a
// member that has no row. Units: those of the scene (a, m, T_n), as in
// shear_scene.hpp; a scene file gives run.skin in radii.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

// A field's value: a number, a count, a name or a switch.
using SceneValue = std::variant<double, std::uint64_t, std::string, bool>;

// A field's key and value in a scene file ([table] key = value).
struct SceneFileEntry {
  std::string_view table;
  std::string_view key;
  SceneValue value;
};

struct SceneField {
  std::string_view member;  // the ShearScene member it reads ("law" for the contact law's three)
  std::string_view summary_key;
  // Empty: not part of the fingerprint (steps, kernel, threads: a run can be
  // extended or moved to another kernel; the stability check changes nothing
  // of a trajectory it allows).
  std::string_view fingerprint_key;
  // True: in the fingerprint only where it differs from ShearScene's default,
  // so that checkpoints written before the field existed still match.
  bool fingerprint_only_if_not_default = false;
  SceneValue (*value)(const ShearScene&) = nullptr;
  // Its key in a scene file; an empty table: not written to one (no key takes it).
  std::string_view file_table;
  std::string_view file_key;
  // Where the file's entry is not `value` under file_key (run.skin is in
  // radii; an undamped contact is written as contact.ratio = 0).
  SceneFileEntry (*file_entry_override)(const ShearScene&) = nullptr;
};

// In the fingerprint's order.
[[nodiscard]] std::span<const SceneField> scene_fields();

// The field's entry in a scene file, or none where it has no key there.
[[nodiscard]] std::optional<SceneFileEntry> scene_file_entry(const SceneField& field, const ShearScene& scene);

// "N=108 phi=0.5 ...": every fingerprint field, shortest round-trip text (equal
// text means equal values).
[[nodiscard]] std::string scene_fingerprint(const ShearScene& scene);

}  // namespace shearbench
