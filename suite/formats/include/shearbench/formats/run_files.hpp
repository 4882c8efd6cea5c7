#pragma once
// The files of a shear run's output folder, the same for `shear --out`, `run`
// and every rheology point (reference/PHYSICS.md section 8 defines each column):
//   summary.json         the run: parameters (scene_fields.hpp), mean stresses,
//                        C2, contacts, the velocity profile, timings and phases
//                        (a rheology point embeds it as its summary's "run")
//   stress_series.csv    every stress sample: step, time, strain = gamma t,
//                        contacts per particle, the total, collisional and
//                        streaming stress (tension positive) and C2
//   velocity_profile.csv the mean-velocity profile over the averaged samples
// Units: the scene's (a, m, T_n); stress m/(a T_n^2).

#include <string>

#include <nlohmann/json.hpp>

#include <shearbench/harness/shear_run.hpp>

namespace shearbench {

inline constexpr const char* kRunSummaryFile = "summary.json";
inline constexpr const char* kStressSeriesFile = "stress_series.csv";
inline constexpr const char* kVelocityProfileFile = "velocity_profile.csv";

// The layout of stress_series.csv. Version 2 added the total stress sigma_*,
// C2, and made it the rheology point's series too (its series.csv of version 1
// named the total sigma_total_*, strain |gamma| t and had no time column; the
// reports read both for one release).
inline constexpr int kStressSeriesFormatVersion = 2;

// The summary of a run (what `shear --json` prints): its "command" is `command`.
[[nodiscard]] nlohmann::json run_summary_json(const ShearScene& scene, const ShearResult& result,
                                              const std::string& command = "shear");

// Header first, no comment lines (pandas, gnuplot): step, time, strain,
// contacts_per_particle, sigma_{xx,yy,zz,xy,xz,yz} (total), c_* (collisional),
// s_* (streaming), C2 (empty where undefined: no shear or no dashpot).
[[nodiscard]] std::string stress_series_csv(const ShearScene& scene, const ShearResult& result);

// z, velocity_x, affine, count, standard_error: per z bin over the averaged
// samples (nan where a bin is empty or has fewer than two samples).
[[nodiscard]] std::string velocity_profile_csv(const ShearScene& scene, const ShearResult& result);

}  // namespace shearbench
