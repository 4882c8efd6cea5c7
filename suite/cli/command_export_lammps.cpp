// `shearbench export-lammps`: a shear scene as a LAMMPS data file and deck for
// shearbench-lammps (same packing, same parameters; see lammps_export.hpp).

#include <memory>

#include <fmt/format.h>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/formats/lammps_export.hpp>

#include "commands.hpp"
#include "scene_options.hpp"

namespace shearbench::cli {

void add_export_lammps_command(CLI::App& app) {
  struct Options {
    ShearSceneOptions box;
    std::string out;
  };
  auto options = std::make_shared<Options>();
  auto* command =
      app.add_subcommand("export-lammps",
                         "Write a shear scene as a LAMMPS data file and input deck (scene.data, scene.in) for "
                         "shearbench-lammps");
  // --steps is the deck's default (-var steps overrides); LAMMPS's fix
  // ave/time and dump need a sample interval of at least 1.
  add_shear_scene_options(
      *command, options->box,
      kBoxOptions | kModelOption | kShearRateOption | kTimeStepOption | kLengthOptions | kPackingOptions);
  command->add_option("--out", options->out, "Folder to write scene.data and scene.in into")->required();
  command->callback([options] {
    const CheckedShearScene scene = validate(options->box.with_law());
    require_output_path("--out", options->out);
    export_lammps(scene, options->out);
    fmt::print("wrote {0}/{1} and {0}/{2}; run: cd {0} && shearbench-lammps -in {2}\n", options->out, lammps_data_name,
               lammps_deck_name);
  });
}

}  // namespace shearbench::cli
