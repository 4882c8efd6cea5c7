#pragma once
// A rheology study: a grid of sheared-box points (volume fraction, restitution,
// shear rate, seed) that share everything else, each run to a strain budget as
// its own resumable run (rheology_point.hpp).
//
// A study file is a shear scene file (suite/scenes/README.md) with one more
// table, [study], whose keys span the grid (suite/studies/README.md) and replace the scene's own values:
//
//   volume_fractions = [0.232, 0.347]   particles.volume_fraction of each point
//   restitutions     = [0.8, 0.6]       binary e, through the analytic curve (default: the scene's contact)
//   shear_rates      = [1.25e-3]        flow.shear_rate of each point [1 / time unit], non-zero
//   seeds            = [1, 2]           run.seed of each point (default: the scene's)
//   time_steps       = [0.04, 0.02]     time.dt of each point [time unit] (default: the scene's)
//   schemes          = ["exp-touch"]    contact scheme of each point (contact_scheme.hpp; default: exp-touch)
//   kernels          = ["soa"]          registered kernel of each point (default: run.kernel)
//   strain           = 20.0             strain budget gamma t of every point (> 0)
//   sample_strain    = 0.01             strain between stress samples (default 0.01)
//   window_strain    = 0.5              strain per velocity-profile and order window (default 0.5)
//   snapshots        = 10               states sampled per window (default 10)
//
// time.steps, time.warmup_steps and sampling.stress_every of the scene are set
// per point from these (the transient is cut from the data, not assumed), and
// run.kernel (or study.kernels) must be given so that every point, and every
// resume, runs the kernel the file names for it. A point's id is
// phi-e-gamma-seed, with a suffix -dt<dt/T_n>, -<scheme>, -<kernel> for each of
// time_steps, schemes and kernels that lists more than one value (so a study
// without them keeps its ids and folders). Units: those of the scene file.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <shearbench/formats/scene_file.hpp>

namespace shearbench {

struct RheologyPoint {
  std::string id;                  // folder name, e.g. "phi0.463-e0.8-g0.0025-s1"
  CheckedShearScene scene;         // steps, sample_every, seed, phi, law, shear rate, dt, scheme, kernel set; validated
  double restitution = 0;          // the e asked for (its ratio is in scene.law)
  double strain = 0;               // budget
  std::uint64_t window_steps = 0;  // steps per profile/order window
  std::uint64_t snapshot_every = 0;  // steps between sampled states within a window
};

struct RheologyStudy {
  std::string name;
  std::filesystem::path output;  // the scene's run.output
  std::vector<RheologyPoint> points;
  std::string source;  // the file's text
};

// Throws std::invalid_argument naming the file, the key, the value and the
// allowed range (line and column for broken TOML), for the [study] table and,
// through parse_scene, for the rest of the file; and for any grid point that
// validate() refuses, naming the point.
[[nodiscard]] RheologyStudy parse_rheology_study(std::string_view text, const std::string& origin);
[[nodiscard]] RheologyStudy load_rheology_study(const std::filesystem::path& path);

}  // namespace shearbench
