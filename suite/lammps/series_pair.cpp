#include "series_pair.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <numbers>
#include <string>
#include <vector>

#include <mpi.h>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <shearbench/physics/contact_law.hpp>
#include <shearbench/physics/contact_scheme.hpp>
#include <shearbench/physics/pair_geometry.hpp>

#include "contact_history_fix.hpp"

namespace shearbench::lammps {
namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

}  // namespace

SeriesGranularPair::SeriesGranularPair(LAMMPS_NS::LAMMPS* instance) : Pair(instance) {
  single_enable = 0;
  restartinfo = 0;
  one_coeff = 1;
  no_virial_fdotr_compute = 1;  // newton off: the virial is tallied pair by pair
  finitecutflag = 1;
}

SeriesGranularPair::~SeriesGranularPair() {
  if (copymode) return;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
  // The history belongs to this pair style: a new pair_style starts without it.
  if (contacts_) std::fclose(contacts_);
  if (modify && modify->find_fix(ContactHistoryFix::instance_id) >= 0) {
    modify->delete_fix(ContactHistoryFix::instance_id);
  }
}

void SeriesGranularPair::allocate() {
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) setflag[i][j] = 0;
}

void SeriesGranularPair::settings(int narg, char** arg) {
  const std::string usage =
      "usage: pair_style gran/series K R [model series|parallel] [scheme NAME] [coating h] "
      "[history_exchange keep|drop] [contacts FILE|none] [contacts_every N]";
  if (narg < 2) error->all(FLERR, "pair style gran/series needs K and R; " + usage);
  auto parse = [&](const char* text, const std::string& what) {
    char* end = nullptr;
    const double value = std::strtod(text, &end);
    if (end == text || *end != '\0') {
      error->all(FLERR, "pair style gran/series: " + what + " = '" + text + "' is not a number; " + usage);
    }
    return value;
  };
  stiffness_ = parse(arg[0], "K");
  const bool infinite_dashpot = std::strcmp(arg[1], "inf") == 0;
  dashpot_ = infinite_dashpot ? std::numeric_limits<double>::infinity() : parse(arg[1], "R");
  series_ = true;
  scheme_ = kPlainScheme;
  coating_ = 0.0;
  drop_on_exchange_ = false;
  std::string contacts_path = "none";
  contacts_every_ = 1;
  for (int k = 2; k < narg; k += 2) {
    if (k + 1 >= narg)
      error->all(FLERR, std::string("pair style gran/series: keyword '") + arg[k] + "' needs a value; " + usage);
    const std::string key = arg[k], value = arg[k + 1];
    if (key == "model" && (value == "series" || value == "parallel")) {
      series_ = value == "series";
    } else if (key == "scheme") {
      try {
        scheme_ = parse_contact_scheme(value);
      } catch (const std::invalid_argument& e) {
        error->all(FLERR, std::string("pair style gran/series: ") + e.what());
      }
    } else if (key == "coating") {
      coating_ = parse(arg[k + 1], "coating h");
    } else if (key == "history_exchange" && (value == "keep" || value == "drop")) {
      drop_on_exchange_ = value == "drop";
    } else if (key == "contacts") {
      contacts_path = value;
    } else if (key == "contacts_every") {
      const double every = parse(arg[k + 1], "contacts_every");
      if (!(every >= 1.0 && every < 2e9) || every != std::floor(every)) {
        error->all(FLERR, "pair style gran/series: contacts_every = " + value +
                              " is out of range: it must be an integer >= 1");
      }
      contacts_every_ = static_cast<int>(every);
    } else {
      error->all(FLERR, "pair style gran/series: '" + key + " " + value + "' is not understood; " + usage);
    }
  }
  if (!(stiffness_ > 0.0) || !std::isfinite(stiffness_)) {
    error->all(FLERR,
               "pair style gran/series: K = " + number(stiffness_) + " is out of range: it must be > 0 and finite");
  }
  if (!(dashpot_ > 0.0) || (!series_ && !std::isfinite(dashpot_))) {
    error->all(FLERR, "pair style gran/series: R = " + std::string(arg[1]) + " is out of range: it must be > 0 (" +
                          (series_ ? "inf allowed for the series model" : "and finite for the parallel model") + ")");
  }
  if (!series_ && !(scheme_ == kPlainScheme)) {
    error->all(FLERR, "pair style gran/series: scheme = '" + std::string(to_string(scheme_)) +
                          "' applies to the series model only: the parallel model takes '" +
                          std::string(to_string(kPlainScheme)) + "'");
  }
  if (!(coating_ >= 0.0) || !std::isfinite(coating_)) {
    error->all(FLERR, "pair style gran/series: coating h = " + number(coating_) + " is out of range: it must be >= 0");
  }
  // Created here rather than at the first run so that thermo_style can name it.
  attach_history();
  if (contacts_path != contacts_path_) {
    if (contacts_) std::fclose(contacts_);
    contacts_ = nullptr;
    contacts_path_ = contacts_path;
    if (comm->me == 0 && contacts_path_ != "none") {
      contacts_ = std::fopen(contacts_path_.c_str(), "w");
      if (!contacts_) error->one(FLERR, "pair style gran/series: cannot write contacts file " + contacts_path_);
      std::fprintf(contacts_, "# step i j f   (atom IDs; f on the rank of atom i, > 0 repulsive)\n");
    }
  }
}

void SeriesGranularPair::coeff(int narg, char** arg) {
  if (narg != 2 || std::strcmp(arg[0], "*") != 0 || std::strcmp(arg[1], "*") != 0) {
    error->all(FLERR, std::string("pair style gran/series takes exactly 'pair_coeff * *' (its parameters are "
                                  "global, given in pair_style)"));
  }
  if (!allocated) allocate();
  for (int i = 1; i <= atom->ntypes; ++i)
    for (int j = i; j <= atom->ntypes; ++j) setflag[i][j] = 1;
}

void SeriesGranularPair::attach_history() {
  int index = modify->find_fix(ContactHistoryFix::instance_id);
  if (index < 0) {
    modify->add_fix(std::string(ContactHistoryFix::instance_id) + " all " + ContactHistoryFix::style_name);
    index = modify->find_fix(ContactHistoryFix::instance_id);
  }
  history_ = index >= 0 ? dynamic_cast<ContactHistoryFix*>(modify->fix[index]) : nullptr;
  if (!history_) {
    error->all(FLERR, std::string("pair style gran/series: fix ID ") + ContactHistoryFix::instance_id +
                          " exists but is not a fix " + ContactHistoryFix::style_name);
  }
  history_->set_drop_on_exchange(drop_on_exchange_);
}

void SeriesGranularPair::init_style() {
  if (!atom->radius_flag || !atom->rmass_flag) {
    error->all(FLERR, std::string("pair style gran/series needs per-atom radius and mass: use atom_style sphere"));
  }
  if (!comm->ghost_velocity) {
    error->all(FLERR, std::string("pair style gran/series needs ghost-atom velocities: add 'comm_modify vel yes'"));
  }
  if (force->newton_pair) {
    error->all(FLERR, std::string("pair style gran/series needs 'newton off' (each rank keeps the history of the "
                                  "contacts of its own atoms)"));
  }
  neighbor->request(this, instance_me);
  attach_history();
  // Explicit Euler's bound dt <= 2 T_r needs the time step, known only now.
  try {
    check_contact_scheme(series_ ? ContactModel::series : ContactModel::parallel, ContactLaw{stiffness_, dashpot_, 0.0},
                         update->dt, scheme_);
  } catch (const std::invalid_argument& e) {
    error->all(FLERR, std::string("pair style gran/series: ") + e.what());
  }

  double local[2] = {0.0, -std::numeric_limits<double>::infinity()};  // largest radius, -(smallest mass)
  for (int i = 0; i < atom->nlocal; ++i) {
    local[0] = std::fmax(local[0], atom->radius[i]);
    local[1] = std::fmax(local[1], -atom->rmass[i]);
  }
  double global[2];
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, world);
  largest_radius_ = global[0];

  if (comm->me == 0) {
    // Resolution of a binary contact of the lightest pair (reference/PHYSICS.md section 3),
    // elastic limit: pi sqrt(m_eff / K) with m_eff = m / 2.
    const double lightest = -global[1];
    const double contact_time = std::numbers::pi * std::sqrt(0.5 * lightest / stiffness_);
    const double steps = contact_time / update->dt;
    std::string message = std::string("gran/series: ") + (series_ ? "series" : "parallel") + " model, scheme " +
                          std::string(to_string(scheme_)) + ", K = " + number(stiffness_) +
                          ", R = " + number(dashpot_) + ", coating h = " + number(coating_) +
                          "; dt = " + number(update->dt) + " resolves an elastic binary contact (" +
                          number(contact_time) + ") in " + number(steps) + " steps" +
                          (drop_on_exchange_ ? "; CONTROL RUN: history dropped when atoms migrate" : "") + "\n";
    if (std::isfinite(steps) && steps < 20.0) {
      message +=
          "WARNING: gran/series: fewer than 20 steps per contact; the contact time and restitution will "
          "be off by more than a few percent\n";
    }
    LAMMPS_NS::utils::logmesg(lmp, message);
  }
}

double SeriesGranularPair::init_one(int /*i*/, int /*j*/) { return 2.0 * largest_radius_ + 2.0 * coating_; }

void SeriesGranularPair::write_restart(FILE* /*fp*/) {
  error->one(FLERR, std::string("pair style gran/series does not support restart files (its contact history would "
                                "be lost)"));
}

void SeriesGranularPair::read_restart(FILE* /*fp*/) {
  error->all(FLERR, std::string("pair style gran/series cannot be read from a restart file"));
}

void SeriesGranularPair::compute(int eflag, int vflag) {
  ev_init(eflag, vflag);
  // setup() recomputes forces at a step already taken (start of each run): the
  // forces then follow from the stored history, as in the suite's load().
  const bool advance_history = update->setupflag == 0;
  if (!series_) {
    evaluate<false, ContactEvents::touch>(advance_history);
  } else if (scheme_.events == ContactEvents::step) {
    evaluate<true, ContactEvents::step>(advance_history);
  } else if (scheme_.events == ContactEvents::corrected) {
    evaluate<true, ContactEvents::corrected>(advance_history);
  } else {
    evaluate<true, ContactEvents::touch>(advance_history);
  }
  if (advance_history && contacts_path_ != "none" && update->ntimestep % contacts_every_ == 0) write_contacts();
}

void SeriesGranularPair::write_contacts() {
  std::vector<double> local;  // i, j, f per record
  for (int i = 0; i < atom->nlocal; ++i) {
    for (int k = 0; k < history_->records(i); ++k) {
      local.push_back(static_cast<double>(atom->tag[i]));
      local.push_back(static_cast<double>(history_->partner(i, k)));
      local.push_back(history_->force(i, k));
    }
  }
  const int size = static_cast<int>(local.size());
  std::vector<int> sizes(static_cast<std::size_t>(comm->nprocs)), offsets(sizes.size(), 0);
  MPI_Gather(&size, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, world);
  std::vector<double> all;
  if (comm->me == 0) {
    for (std::size_t p = 1; p < sizes.size(); ++p) offsets[p] = offsets[p - 1] + sizes[p - 1];
    all.resize(static_cast<std::size_t>(offsets.back() + sizes.back()));
  }
  MPI_Gatherv(local.data(), size, MPI_DOUBLE, all.data(), sizes.data(), offsets.data(), MPI_DOUBLE, 0, world);
  if (comm->me == 0 && contacts_) {
    const auto step = static_cast<long long>(update->ntimestep);
    for (std::size_t r = 0; r + 2 < all.size(); r += 3) {
      std::fprintf(contacts_, "%lld %.0f %.0f %.17g\n", step, all[r], all[r + 1], all[r + 2]);
    }
    std::fflush(contacts_);
  }
}

template <bool Series, ContactEvents Events>
void SeriesGranularPair::evaluate(bool advance_history) {
  constexpr ContactModel model = Series ? ContactModel::series : ContactModel::parallel;
  const double dt = update->dt;
  // r0 differs between pairs (radii and coating): set per pair below.
  pair::StepLaw<double> law = step_law(ContactLaw{stiffness_, dashpot_, 0.0}, dt, scheme_.update);
  // With corrected events a pair in contact last step is evaluated beyond r0
  // too: it was released during this step, and its release correction acts.
  constexpr bool kReleases = Events == ContactEvents::corrected;
  double** x = atom->x;
  double** v = atom->v;
  double** f = atom->f;
  const double* radius = atom->radius;
  const LAMMPS_NS::tagint* tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double extra = 2.0 * coating_;

  history_->begin(nlocal);
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    const int* neighbours = list->firstneigh[i];
    const int count = list->numneigh[i];
    for (int jj = 0; jj < count; ++jj) {
      const int j = neighbours[jj] & NEIGHMASK;
      const Vec3 d(x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]);  // x_j - x_i
      const double r0 = radius[i] + radius[j] + extra;
      const double rsq = d.squaredNorm();
      double previous = 0.0;
      bool known = false;
      if constexpr (kReleases) known = history_->find(i, tag[j], previous);
      if (rsq >= 1.000001 * r0 * r0 && !(kReleases && known)) continue;
      const double r = std::sqrt(rsq);
      if (r >= r0 && !(kReleases && known && advance_history)) continue;
      if constexpr (!kReleases) known = history_->find(i, tag[j], previous);
      // applied: the force of this kick, the contact law's plus the corrections
      // of the corrected events, which never enter the history.
      double contact_force = 0.0, applied = 0.0;
      if (advance_history) {
        const Vec3 dv(v[j][0] - v[i][0], v[j][1] - v[i][1], v[j][2] - v[i][2]);
        const double approach = approach_increment(d, r, dv, dt);
        law.contact_distance = r0;
        const pair::PairStep<double> step = pair::contact_step<model, Events, pair::Branching::branches>(
            previous, known, r < r0, approach, r0 - r, r, law);
        contact_force = step.history;
        applied = step.applied;
      } else {
        if (!known) continue;
        contact_force = previous;
        applied = previous;
      }
      if (r < r0) {
        history_->append(i, tag[j], contact_force);
        if (j < nlocal) history_->append(j, tag[i], contact_force);
      }
      // Same arithmetic as the suite: force on j is +f n, on i is -f n.
      const double n[3] = {d.x() / r, d.y() / r, d.z() / r};
      for (int k = 0; k < 3; ++k) f[i][k] -= applied * n[k];
      if (j < nlocal) {
        for (int k = 0; k < 3; ++k) f[j][k] += applied * n[k];
      }
      // ev_tally wants the force on i as fpair (x_i - x_j): the contact virial f r n (x) n.
      if (evflag) ev_tally(i, j, nlocal, 0, 0.0, 0.0, applied / r, -d.x(), -d.y(), -d.z());
    }
  }
  history_->commit();
}

}  // namespace shearbench::lammps
