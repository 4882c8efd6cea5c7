#pragma once
// Fix style "deform/step-ahead": keeps a deck whose box tilt runs one step ahead
// of its atoms (the exported decks, see lammps_export.hpp) consistent at the start
// of every `run`.
//
// fix deform changes the box at the end of a step, so an exported deck starts at
// tilt gamma L dt and the forces at step n see the Lees-Edwards offset of step n.
// Within a run that is consistent: atoms are remapped across the sheared boundary
// after the drift to step n, with the box of step n. At the setup of a run,
// though, LAMMPS remaps the atoms of step n with the box already set for step
// n + 1, which moves every atom that crosses the boundary there by gamma L dt.
// This fix sets the tilt back by one step's change (h_rate dt) for the setup (its
// remap, ghost atoms, neighbour list and forces) and forward again at the end of
// the setup. Without it, splitting a run in two changes the trajectory.
//
//   fix ID all deform/step-ahead        (after the fix deform it accompanies)

#include "fix.h"

namespace shearbench::lammps {

class StepAheadFix : public LAMMPS_NS::Fix {
 public:
  static constexpr const char* style_name = "deform/step-ahead";

  StepAheadFix(LAMMPS_NS::LAMMPS* instance, int narg, char** arg);

  int setmask() override;
  void init() override;
  void setup_pre_exchange() override;
  void setup(int vflag) override;

 private:
  void shift_tilt(double steps);
  bool shifted_ = false;
};

}  // namespace shearbench::lammps
