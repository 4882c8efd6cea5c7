#pragma once
// The command-line options that describe a scene, declared once for every
// subcommand that takes them (shear, export-lammps, crosscheck, accuracy
// --shear; --model and --scheme also for collide and curves): each option has
// one name, one help text and one parse check here, and the values are checked
// once, by validate() (shear_scene.hpp), when the command builds its scene.

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <shearbench/physics/contact_law.hpp>
#include <shearbench/physics/contact_scheme.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/shear_scene.hpp>

#include "integer_option.hpp"

namespace shearbench::cli {

inline CLI::Option* add_model_option(CLI::App& command, ContactModel& model) {
  return command
      .add_option_function<std::string>(
          "--model",
          [&model](const std::string& name) {
            model = name == "parallel" ? ContactModel::parallel : ContactModel::series;
          },
          "Contact model: series (Maxwell, the paper's) or parallel (Kelvin-Voigt)")
      ->check(CLI::IsMember({"series", "parallel"}))
      ->default_str("series");
}

inline CLI::Option* add_scheme_option(CLI::App& command, ContactScheme& scheme) {
  std::string help = "Integration of the series contact law:";
  std::vector<std::string> names;
  for (const NamedScheme& s : kContactSchemes) {
    help += "\n  " + std::string(s.name) + ": " + std::string(s.summary);
    names.emplace_back(s.name);
  }
  return command
      .add_option_function<std::string>(
          "--scheme", [&scheme](const std::string& name) { scheme = parse_contact_scheme(name); }, help)
      ->check(CLI::IsMember(names))
      ->default_str(std::string(to_string(kPlainScheme)));
}

inline CLI::Option* add_precision_option(CLI::App& command, std::string& precision) {
  return command
      .add_option("--precision", precision,
                  "Precision of the pair arithmetic: double, or float (the kernel's float twin, e.g. simd -> "
                  "simd-float)")
      ->check(CLI::IsMember({"double", "float"}))
      ->capture_default_str();
}

// --dump-every N: particle configurations every N steps as extended XYZ
// (kConfigurationDumpFile in the output folder; shearbench/formats/configuration_dump.hpp).
inline CLI::Option* add_dump_option(CLI::App& command, std::uint64_t& every) {
  return command
      .add_option("--dump-every", every,
                  "Write the particles (id, radius, position, velocity, force, contacts) and the Lees-Edwards box "
                  "every N steps and at step 0 to configurations.xyz in the output folder (extended XYZ, for OVITO "
                  "or ASE); 0: none")
      ->transform(integer_in("dump interval", 0))
      ->capture_default_str();
}

// A sheared box as the command line gives it: a = m = K = 1, so the dashpot
// comes as --ratio = T_n/T_r (the contact law is made from it by law()).
struct ShearSceneOptions {
  ShearScene scene;
  double ratio = 0.3;  // T_n/T_r

  // The scene with its contact law from --ratio (ContactLaw::from_ratio), not
  // yet validated. The ratio is checked here because a negative one would
  // otherwise reach validate() as a negative dashpot, a value the user never
  // typed.
  [[nodiscard]] ShearScene with_law() const {
    require_range("ratio T_n/T_r", ratio, 0.0, 1e12);
    ShearScene s = scene;
    s.law = ContactLaw::from_ratio(1.0, ratio, s.mass, s.law.contact_distance);
    return s;
  }
};

// Which of the scene options a subcommand takes.
enum SceneOption : unsigned {
  kBoxOptions = 1u << 0,       // --n, --phi, --ratio
  kModelOption = 1u << 1,      // --model
  kSchemeOption = 1u << 2,     // --scheme
  kShearRateOption = 1u << 3,  // --shear-rate
  kTimeStepOption = 1u << 4,   // --dt
  kLengthOptions = 1u << 5,    // --steps, --sample-every
  kPackingOptions = 1u << 6,   // --contact-distance, --seed, --skin, --packing-sweeps
};

// Adds the chosen options, writing into `options`; `help_prefix` starts every
// help text (accuracy's "--shear: ").
inline void add_shear_scene_options(CLI::App& command, ShearSceneOptions& options, unsigned which,
                                    const std::string& help_prefix = {}) {
  ShearScene& scene = options.scene;
  const auto help = [&](const std::string& text) { return help_prefix + text; };
  if (which & kBoxOptions) {
    command.add_option("--n", scene.particles, help("Number of particles N"))
        ->transform(integer_in("particles N", 2, kMaxParticles))
        ->capture_default_str();
    command
        .add_option("--phi", scene.volume_fraction,
                    help("Volume fraction, in (0, 0.74048] (the fcc close packing pi/sqrt(18) = 0.7404805)"))
        ->capture_default_str();
    command.add_option("--ratio", options.ratio, help("T_n/T_r, >= 0 (0: no relaxation)"))->capture_default_str();
  }
  if (which & kModelOption) add_model_option(command, scene.model);
  if (which & kSchemeOption) add_scheme_option(command, scene.scheme);
  if (which & kShearRateOption) {
    command
        .add_option("--shear-rate", scene.shear_rate,
                    help("Shear rate gamma T_n, |gamma T_n| <= 2 (a warning above 0.1, or at gamma T_r >= 1)"))
        ->capture_default_str();
  }
  if (which & kTimeStepOption) command.add_option("--dt", scene.dt, help("Time step dt/T_n"))->capture_default_str();
  if (which & kLengthOptions) {
    command.add_option("--steps", scene.steps, help("Number of steps"))
        ->transform(integer_in("steps", 1))
        ->capture_default_str();
    command
        .add_option("--sample-every", scene.sample_every,
                    help("Steps between stress samples, in [1, steps - warmup] (a sample must fall after the "
                         "warm-up)"))
        ->transform(integer_in("sample interval", 1))
        ->capture_default_str();
  }
  if (which & kPackingOptions) {
    command
        .add_option("--contact-distance", scene.law.contact_distance, help("r0/a, in [2, 4] (2 + 2h for a coating h)"))
        ->capture_default_str();
    command.add_option("--seed", scene.seed, help("Seed of the initial packing"))
        ->transform(integer_in("seed", 0))
        ->capture_default_str();
    command.add_option("--skin", scene.skin, help("Neighbour-list skin / a"))->capture_default_str();
    command.add_option("--packing-sweeps", scene.packing_sweeps, help("Random trial moves per particle when packing"))
        ->transform(int_in("packing sweeps", 0))
        ->capture_default_str();
  }
}

}  // namespace shearbench::cli
