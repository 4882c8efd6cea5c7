#include "step_ahead_fix.hpp"

#include <cstring>
#include <string>

#include "domain.h"
#include "error.h"
#include "modify.h"
#include "update.h"

namespace shearbench::lammps {

StepAheadFix::StepAheadFix(LAMMPS_NS::LAMMPS* instance, int narg, char** arg) : Fix(instance, narg, arg) {
  if (narg != 3) error->all(FLERR, std::string("fix ") + style_name + " takes no arguments");
}

int StepAheadFix::setmask() { return LAMMPS_NS::FixConst::PRE_EXCHANGE; }

void StepAheadFix::init() {
  if (!domain->triclinic) {
    error->all(FLERR, std::string("fix ") + style_name + " needs a triclinic box driven by fix deform");
  }
  int deform = -1;
  for (int i = 0; i < modify->nfix; ++i) {
    if (std::strcmp(modify->fix[i]->style, "deform") == 0) deform = i;
    if (modify->fix[i] == this && deform < 0) {
      error->all(FLERR, std::string("fix ") + style_name + " must come after the fix deform it accompanies");
    }
  }
}

// h_rate is in Voigt order xx yy zz yz xz xy.
void StepAheadFix::shift_tilt(double steps) {
  const double dt = update->dt * steps;
  domain->yz += domain->h_rate[3] * dt;
  domain->xz += domain->h_rate[4] * dt;
  domain->xy += domain->h_rate[5] * dt;
  domain->set_global_box();
  domain->set_local_box();
}

void StepAheadFix::setup_pre_exchange() {
  if (shifted_) return;
  shift_tilt(-1.0);  // the box of the current step, for the remap, ghosts and setup forces
  shifted_ = true;
}

void StepAheadFix::setup(int /*vflag*/) {
  if (!shifted_) return;
  shift_tilt(1.0);  // one step ahead again, for the forces of the next step
  shifted_ = false;
}

}  // namespace shearbench::lammps
