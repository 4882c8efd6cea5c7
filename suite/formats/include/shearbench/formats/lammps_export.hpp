#pragma once
// One scene, two engines: a shear scene written as a LAMMPS data file (the same
// packing, particle for particle: atom ID = particle id + 1) and an input deck
// with the same parameters, for shearbench-lammps (suite/lammps).
//
// Units: LAMMPS "lj" with the scene's own values (the command line's a = m = K = 1
// make T_n = sqrt(m/K) = 1). Lees-Edwards: a triclinic box whose tilt xz is driven
// by fix deform ... xz erate gamma remap v, with comm_modify vel yes. LAMMPS
// changes the box at the end of each step, so the forces at step n see the tilt
// set at the end of step n-1; the data file therefore starts with tilt
// gamma L dt, which makes the forces at step n see gamma L n dt, the suite's
// offset (a deck starting from tilt 0 lags the images by one step, an error of
// gamma L dt in their x position).

#include <filesystem>
#include <string>

#include <shearbench/physics/system_state.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

inline constexpr const char* lammps_data_name = "scene.data";
inline constexpr const char* lammps_deck_name = "scene.in";

// The data file of a state at step 0 without contacts (initial_shear_state's).
// Throws std::invalid_argument for any other state or a mismatched size.
[[nodiscard]] std::string lammps_data_file(const ShearScene& scene, const SystemState& state);

// The deck. It reads `data_name` (relative to the directory LAMMPS runs in
// unless the deck is run with -var data_file PATH) and takes -var overrides,
// listed at its top (steps, pair = series|parallel|hooke, output files, ...).
[[nodiscard]] std::string lammps_deck(const ShearScene& scene, const std::string& data_name = lammps_data_name);

// Packs the (validated) scene and writes scene.data and scene.in into `dir`
// (created if needed; each file written atomically). Throws
// std::invalid_argument, before anything is written, for sample_every = 0
// (LAMMPS needs an interval) or a scene that cannot be packed.
void export_lammps(const CheckedShearScene& scene, const std::filesystem::path& dir);

}  // namespace shearbench
