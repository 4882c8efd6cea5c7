#pragma once
// LAMMPS pair style "gran/series": the normal contact laws of shearbench
// (reference/PHYSICS.md section 2) with the same one-step update as the suite's kernels
// (physics/contact_law.hpp, physics/pair_geometry.hpp).
//
//   pair_style gran/series K R [model series|parallel] [scheme NAME] [coating h]
//                              [history_exchange keep|drop] [contacts FILE|none] [contacts_every N]
//   pair_coeff * *
//
// K: spring constant [force/distance]; R: dashpot [force time/distance], "inf"
// allowed for the series model (the elastic limit). Contact while the centre
// distance r is below r0 = r_i + r_j + 2h. Force on j is +f n, n = (x_j - x_i)/r:
//   series:   f <- f e^{-h} + K s (1 - e^{-h})/h, h = dt/T_r, T_r = R/K, with s the
//             closing distance over the step; a new contact counts only the approach
//             after first touch; the history is dropped once r >= r0.
//   parallel: f = K (r0 - r) + R s/dt (Kelvin-Voigt; no history needed).
// scheme NAME: how the series law is integrated, one of the suite's six schemes
// (physics/contact_scheme.hpp; reference/PHYSICS.md section 5): exp-touch (the
// default, as above), exp-event, exp-step, euler-touch, euler-event, euler-step.
// The event corrections of exp-event and euler-event are added to the force of
// the kick, never to the history (the release correction acts in the step after
// the last one in contact). The parallel model takes exp-touch only; euler-* are
// refused when dt > 2 T_r. At the setup of a `run` the forces come from the
// stored history alone: a run boundary at the step of a first touch or of a
// release leaves out half of that step's correction.
// s = r(t) - r(t+dt) is measured from the half-step velocities that drove the last
// drift, which LAMMPS's velocity Verlet holds when forces are computed (see the
// README's LAMMPS section for how the two schemes relate).
//
// Requires atom_style sphere (radius, rmass), comm_modify vel yes (ghost
// velocities, and Lees-Edwards image velocities with fix deform remap v) and
// newton off (each rank evaluates the pairs of its owned atoms and keeps their
// history). The history lives in fix gran/series/history (ID
// SHEARBENCH_CONTACT_HISTORY), created by the pair_style command.
// history_exchange drop makes migrating atoms forget their history: a control
// for tests only. contacts FILE appends, every N steps, one line per stored
// record "step i j f" (atom IDs, f on the atom i's rank): both records of a pair
// appear, so f_ij = f_ji can be checked.

#include <cstdio>
#include <string>

#include "pair.h"

#include <shearbench/physics/contact_scheme.hpp>

namespace shearbench::lammps {

class ContactHistoryFix;

class SeriesGranularPair : public LAMMPS_NS::Pair {
 public:
  static constexpr const char* style_name = "gran/series";

  explicit SeriesGranularPair(LAMMPS_NS::LAMMPS* lmp);
  ~SeriesGranularPair() override;

  void compute(int eflag, int vflag) override;
  void settings(int narg, char** arg) override;
  void coeff(int narg, char** arg) override;
  void init_style() override;
  double init_one(int i, int j) override;
  void write_restart(FILE* fp) override;
  void read_restart(FILE* fp) override;

 private:
  template <bool Series, ContactEvents Events>
  void evaluate(bool advance_history);
  void allocate();
  void write_contacts();
  void attach_history();

  double stiffness_ = 1.0;  // K
  double dashpot_ = 1.0;    // R
  bool series_ = true;
  ContactScheme scheme_ = kPlainScheme;
  double coating_ = 0.0;  // h: r0 = r_i + r_j + 2 h
  bool drop_on_exchange_ = false;
  double largest_radius_ = 0.0;
  ContactHistoryFix* history_ = nullptr;
  std::string contacts_path_ = "none";
  int contacts_every_ = 1;
  FILE* contacts_ = nullptr;  // open on rank 0 while contacts_path_ is not none
};

}  // namespace shearbench::lammps
