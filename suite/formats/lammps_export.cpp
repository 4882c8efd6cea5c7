#include <shearbench/formats/lammps_export.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/harness/shear_run.hpp>

namespace shearbench {
namespace {

// Shortest text that reads back as the same double (fmt's default; LAMMPS parses
// it with strtod).
std::string exact(double value) { return fmt::format("{}", value); }

double ratio_of(const ShearScene& scene) {
  return scene.law.ratio(scene.mass);  // T_n / T_r
}

}  // namespace

std::string lammps_data_file(const ShearScene& scene, const SystemState& state) {
  if (state.step != 0 || !state.contacts.empty()) {
    throw std::invalid_argument(fmt::format(
        "only an initial state can be exported to LAMMPS (step 0, no contacts); this one is at step {} with {} "
        "contacts, whose force history LAMMPS could not be given",
        state.step, state.contacts.size()));
  }
  if (state.size() != scene.particles || state.velocity.size() != scene.particles) {
    throw std::invalid_argument(
        fmt::format("state has {} particles but the scene has N = {}", state.size(), scene.particles));
  }
  const double side = scene.box_side();
  const double initial_tilt = scene.shear_rate * side * scene.dt;  // see the header
  const double density = scene.mass / (4.0 / 3.0 * std::numbers::pi * std::pow(scene.radius, 3));
  std::string text = fmt::format(
      "LAMMPS data file from shearbench export-lammps: N = {}, phi = {}, seed = {}, packing sweeps = {}\n\n"
      "{} atoms\n1 atom types\n\n"
      "0 {} xlo xhi\n0 {} ylo yhi\n0 {} zlo zhi\n0 {} 0 xy xz yz\n\n"
      "Atoms # sphere\n\n",
      scene.particles, scene.volume_fraction, scene.seed, scene.packing_sweeps, scene.particles, exact(side),
      exact(side), exact(side), exact(initial_tilt));
  text.reserve(text.size() + scene.particles * 160);
  const std::string diameter = exact(2.0 * scene.radius), rho = exact(density);
  for (std::size_t i = 0; i < state.size(); ++i) {
    const Vec3& x = state.position[i];
    text += fmt::format("{} 1 {} {} {} {} {}\n", i + 1, diameter, rho, exact(x.x()), exact(x.y()), exact(x.z()));
  }
  text += "\nVelocities\n\n";
  for (std::size_t i = 0; i < state.size(); ++i) {
    const Vec3& v = state.velocity[i];
    text += fmt::format("{} {} {} {} 0 0 0\n", i + 1, exact(v.x()), exact(v.y()), exact(v.z()));
  }
  return text;
}

std::string lammps_deck(const ShearScene& scene, const std::string& data_name) {
  const double side = scene.box_side();
  const double ratio = ratio_of(scene);
  const double coating = (scene.law.contact_distance - 2.0 * scene.radius) / 2.0;
  const std::string dashpot = std::isfinite(scene.law.dashpot) ? exact(scene.law.dashpot) : "inf";
  // gran/hooke's normal damping is m_eff gamma_n v_n: gamma_n = R / m_eff, m_eff = m / 2.
  const double hooke_gamma_n = scene.law.dashpot / (0.5 * scene.mass);
  const std::string default_pair = scene.model == ContactModel::series ? "series" : "parallel";
  std::string hooke_command;
  if (coating > 0.0) {
    hooke_command = "\"print 'pair hooke: gran/hooke has no coating (r0 = r_i + r_j); this scene has r0 = " +
                    exact(scene.law.contact_distance) + "'\" \"quit 2\"";
  } else if (!std::isfinite(scene.law.dashpot)) {
    hooke_command = "\"print 'pair hooke needs a finite dashpot; this scene has T_n/T_r = 0'\" \"quit 2\"";
  } else {
    hooke_command =
        fmt::format("\"pair_style gran/hooke {} 0 {} 0 0 0\"", exact(scene.law.stiffness), exact(hooke_gamma_n));
  }
  return fmt::format(
      R"(# LAMMPS input deck written by `shearbench export-lammps`; run it in this folder with
#   shearbench-lammps -in {deck} [-var NAME VALUE ...]
#   mpirun -np 2 shearbench-lammps -in {deck} [-var px 2 -var py 1 -var pz 1]
# Scene: N = {n}, phi = {phi}, {model} model, T_n/T_r = {ratio}, gamma T_n = {gamma}, dt/T_n = {dt},
#        r0 = {r0}, packing seed {seed} ({sweeps} sweeps), box side L = {side}, skin {skin}.
# Units: LAMMPS lj with a = {a}, m = {m}, K = {k} (T_n = sqrt(m/K)); R = {dashpot}.
# Scheme: LAMMPS's velocity Verlet is the suite's leapfrog with velocities stored at full
# steps: the same positions, the half-step velocities in the contact law, the same forces.
# Lees-Edwards: fix deform xz erate + remap v. LAMMPS changes the box at the end of a step,
# so the data file starts at tilt gamma L dt: the forces at step n then see the image offset
# gamma L n dt, as in the suite. fix deform/step-ahead undoes that lead during the setup of
# each run (LAMMPS remaps atoms there with the box of the next step).
# Stress: c_pvir (contacts) and c_pkin (velocities relative to gamma z e_x) are momentum
# fluxes, compression positive; the suite's sigma (tension positive) is -(c_pvir + c_pkin).

# Overrides (-var NAME VALUE):
variable steps          index {steps}
variable pair           index {pair}       # series | parallel (gran/series) | hooke (LAMMPS gran/hooke)
variable data_file      index {data}
variable sample_every   index {sample}
variable stress_file    index stress.txt   # every sample_every steps: step, pvir[6], pkin[6]
variable thermo_every   index 1000
variable dump_every     index 0            # > 0: dump id proc radius x y z vx vy vz fx fy fz every dump_every steps
variable dump_file      index dump.txt
variable contacts_file  index none         # gran/series only: step, i, j, f of every stored record
variable contacts_every index 1
variable sort_every     index 1000         # atom sorting interval (0: off)
variable history_exchange index keep       # keep | drop (control runs only: migration loses history)
variable px             index *
variable py             index *
variable pz             index *

units           lj
dimension       3
boundary        p p p
atom_style      sphere
newton          off
comm_modify     vel yes
processors      ${{px}} ${{py}} ${{pz}}
atom_modify     sort ${{sort_every}} 0.0
read_data       ${{data_file}}
set             type 1 mass {m}
neighbor        {skin} bin
neigh_modify    delay 0 every 1 check yes
timestep        {dt}

if "${{pair}} == series" then &
  "pair_style gran/series {k} {dashpot} model series coating {coating} history_exchange ${{history_exchange}} contacts ${{contacts_file}} contacts_every ${{contacts_every}}" &
elif "${{pair}} == parallel" &
  "pair_style gran/series {k} {dashpot} model parallel coating {coating} history_exchange ${{history_exchange}} contacts ${{contacts_file}} contacts_every ${{contacts_every}}" &
elif "${{pair}} == hooke" &
  {hooke} &
else &
  "print 'pair = ${{pair}} is not one of series, parallel, hooke'" "quit 2"
pair_coeff      * *

fix             integrate all nve
fix             shear all deform 1 xz erate {gamma} remap v flip yes units box
fix             step_ahead all deform/step-ahead   # keeps a second `run` consistent (shearbench-lammps)
compute         stream all temp/deform
compute         pvir all pressure NULL virial
compute         pkin all pressure stream ke
fix             stress all ave/time ${{sample_every}} 1 ${{sample_every}} c_pvir[*] c_pkin[*] file ${{stress_file}} format " %.17g"
# With gran/series, f_SHEARBENCH_CONTACT_HISTORY[1..3]: history records carried by migrating
# atoms (all ranks, cumulative), records moved by sorting and hole filling, records stored now.
if "${{pair}} == hooke" then &
  "thermo_style custom step time xz c_pvir[1] c_pvir[2] c_pvir[3] c_pvir[5] c_pkin[5]" &
else &
  "thermo_style custom step time xz c_pvir[1] c_pvir[2] c_pvir[3] c_pvir[5] c_pkin[5] f_SHEARBENCH_CONTACT_HISTORY[1] f_SHEARBENCH_CONTACT_HISTORY[2] f_SHEARBENCH_CONTACT_HISTORY[3]"
thermo_modify   format float %.10g
thermo          ${{thermo_every}}
if "${{dump_every}} > 0" then &
  "dump trajectory all custom ${{dump_every}} ${{dump_file}} id proc radius x y z vx vy vz fx fy fz" &
  "dump_modify trajectory sort id format float %.17g"
run             ${{steps}}
)",
      fmt::arg("deck", lammps_deck_name), fmt::arg("n", scene.particles), fmt::arg("phi", scene.volume_fraction),
      fmt::arg("model", to_string(scene.model)), fmt::arg("ratio", ratio), fmt::arg("gamma", exact(scene.shear_rate)),
      fmt::arg("dt", exact(scene.dt)), fmt::arg("r0", exact(scene.law.contact_distance)), fmt::arg("seed", scene.seed),
      fmt::arg("sweeps", scene.packing_sweeps), fmt::arg("side", exact(side)), fmt::arg("skin", exact(scene.skin)),
      fmt::arg("a", exact(scene.radius)), fmt::arg("m", exact(scene.mass)), fmt::arg("k", exact(scene.law.stiffness)),
      fmt::arg("dashpot", dashpot), fmt::arg("steps", scene.steps), fmt::arg("pair", default_pair),
      fmt::arg("data", data_name), fmt::arg("sample", scene.sample_every), fmt::arg("coating", exact(coating)),
      fmt::arg("hooke", hooke_command));
}

void export_lammps(const CheckedShearScene& checked, const std::filesystem::path& dir) {
  const ShearScene& scene = *checked;
  // The deck's fix ave/time samples every sample_every steps; LAMMPS rejects 0.
  if (scene.sample_every == 0) {
    throw std::invalid_argument("sample interval = 0 is out of range for a LAMMPS deck: it must be at least 1");
  }
  // (validate() already refused an infinite dashpot for the parallel model.)
  const SystemState state = initial_shear_state(checked);
  const std::string data = lammps_data_file(scene, state);
  const std::string deck = lammps_deck(scene);
  std::filesystem::create_directories(dir);
  write_file_atomically(dir / lammps_data_name, data);
  write_file_atomically(dir / lammps_deck_name, deck);
}

}  // namespace shearbench
