#pragma once
// The shear-box half of the speed-versus-accuracy study: the mean
// shear stress sigma_xz and pressure p = -tr(sigma)/3 of a sheared box for
// each contact scheme and time step, against a converged reference run (the
// smallest dt, corrected events, double). Every run starts from the same
// packing and samples at the same physical times, so that the runs differ only
// in the integration. The means carry a block-averaging standard error: runs of
// a chaotic flow decorrelate, so a difference from the reference is resolved
// only where it exceeds the combined statistical error.
// Units: stress m / (a T_n^2), tension positive (shear_run.hpp); time T_n.

#include <string>
#include <vector>

#include <shearbench/physics/contact_scheme.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

struct MeanWithError {
  double mean = 0.0;
  double standard_error = 0.0;  // from block means (blocks of the averaged samples)
};

struct ShearAccuracyPoint {
  std::string scheme;
  double dt = 0.0;             // [T_n]
  bool reference = false;      // the converged reference run
  MeanWithError shear_stress;  // sigma_xz
  MeanWithError pressure;      // -tr(sigma) / 3
  double wall_seconds = 0.0;
};

struct ShearAccuracyStudy {
  ShearScene scene;              // everything but scheme, dt, steps and sampling
  double strain = 20.0;          // gamma t of each run
  double warmup_strain = 2.0;    // left out of the averages
  double sample_interval = 0.1;  // [T_n] between stress samples, the same for every dt
  int blocks = 10;               // for the standard errors
  std::vector<std::string> schemes{"exp-touch", "exp-event", "exp-step", "euler-touch"};
  std::vector<double> steps{0.1, 0.05, 0.02, 0.01};
  ContactScheme reference_scheme = parse_contact_scheme("exp-event");
  double reference_dt = 0.0025;
};

// The mean of `values` and the standard error of that mean from `blocks`
// contiguous block means (the samples are correlated in time; blocks much
// longer than the correlation time are not). Throws std::invalid_argument for
// fewer samples than blocks or fewer than two blocks.
[[nodiscard]] MeanWithError block_mean(const std::vector<double>& values, int blocks);

// The reference first, then every scheme at every step. Throws
// std::invalid_argument for a bad scene, scheme or step (validate()).
[[nodiscard]] std::vector<ShearAccuracyPoint> run_shear_accuracy(const ShearAccuracyStudy& study);

}  // namespace shearbench
