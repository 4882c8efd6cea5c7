#include <shearbench/formats/run_files.hpp>

#include <algorithm>
#include <cmath>
#include <string_view>

#include <fmt/format.h>

#include <shearbench/formats/json_output.hpp>

namespace shearbench {
namespace {

// This invocation's kernel time by phase: seconds, the fraction of
// invocation_wall_seconds (null without wall time) and microseconds per step
// (null without steps). The phases leave out the harness's own work (sample
// bookkeeping, state checks), which `other` holds.
nlohmann::json phases_json(const ShearResult& result) {
  const double wall = result.invocation_wall_seconds;
  const auto steps = static_cast<double>(result.invocation_steps);
  nlohmann::json phases = nlohmann::json::object();
  auto add = [&](std::string_view name, double seconds) {
    phases[std::string(name)] = {
        {"seconds", seconds},
        {"fraction", wall > 0.0 ? nlohmann::json(seconds / wall) : nlohmann::json(nullptr)},
        {"per_step_us", steps > 0.0 ? nlohmann::json(1e6 * seconds / steps) : nlohmann::json(nullptr)}};
  };
  const KernelPhaseTimes& times = result.invocation_phase_seconds;
  for (const KernelPhase& phase : kKernelPhases) add(phase.name, times.*phase.seconds);
  add("other", std::max(0.0, wall - times.total()));
  return phases;
}

// A number, or null where it is not one (no averaged samples, an empty bin).
nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json tensor_or_null(const ShearResult& result, const Mat3& tensor) {
  return result.has_averages() ? tensor_json(tensor) : nlohmann::json(nullptr);
}

nlohmann::json segments_json(const ShearResult& result) {
  nlohmann::json segments = nlohmann::json::array();
  for (const RunSegment& s : result.segments) {
    segments.push_back(
        {{"kernel", s.kernel}, {"threads", s.threads}, {"first_step", s.first_step + 1}, {"last_step", s.last_step}});
  }
  return segments;
}

}  // namespace

nlohmann::json run_summary_json(const ShearScene& scene, const ShearResult& result, const std::string& command) {
  const double ratio = scene.law.ratio(scene.mass);  // T_n/T_r
  return {
      {"command", command},
      // The scene's own units: what a, m and T_n are in them (1, 1, 1 from the
      // command line; a scene file may choose others).
      {"units",
       {{"radius_a", scene.radius},
        {"mass_m", scene.mass},
        {"spring_time_T_n", scene.spring_time()},
        {"meaning",
         "every dimensional value is in the scene's units of length, mass and time, in which a, m and "
         "T_n = sqrt(m/K) have the values given here; stress is force per area in those units, "
         "sigma a T_n^2 / m in the paper's dimensionless form"}}},
      {"stress_convention", "tension positive (paper eqs. 13, 22): sigma = -(P_collisional + P_streaming)"},
      // Every field of the scene (scene_fields.hpp), then what follows from them.
      {"parameters",
       [&] {
         nlohmann::json parameters = scene_parameters_json(scene);
         parameters["ratio"] = ratio;
         parameters["box_side"] = result.side;
         return parameters;
       }()},
      {"build", build_json()},
      {"stress",
       {{"collisional", tensor_or_null(result, result.mean_collisional)},
        {"streaming", tensor_or_null(result, result.mean_streaming)},
        {"total", tensor_or_null(result, result.mean_total())}}},
      // C2 = 2 a sigma_xz / (R gamma) (reference/PHYSICS.md section 7); undefined without shear or dashpot.
      {"effective_viscosity_C2", number_or_null(scene.effective_viscosity_factor() * result.mean_total()(0, 2))},
      {"mean_contacts_per_particle", number_or_null(result.mean_contacts_per_particle)},
      {"averaged_samples", result.averaged_samples},
      // Per bin: null where no particle was ever seen (sampling off, an empty bin).
      {"velocity_profile",
       [&] {
         nlohmann::json bins = nlohmann::json::array();
         for (const double v : result.velocity_profile) bins.push_back(number_or_null(v));
         return bins;
       }()},
      {"segments", segments_json(result)},
      {"rebuilds", result.counters.rebuilds},
      {"packing_acceptance",
       std::isnan(result.packing_acceptance) ? nlohmann::json(nullptr) : nlohmann::json(result.packing_acceptance)},
      {"initial_largest_overlap", number_or_null(result.initial_overlap)},
      // Over every invocation of a resumed run (and every kernel of its
      // segments), then of this invocation alone (null rate when it took no steps).
      {"wall_seconds", result.wall_seconds},
      {"particle_steps_per_second", result.particle_steps_per_second},
      {"invocation_steps", result.invocation_steps},
      {"invocation_serial_steps", result.invocation_serial_steps},
      {"invocation_wall_seconds", result.invocation_wall_seconds},
      {"invocation_particle_steps_per_second", number_or_null(result.invocation_particle_steps_per_second)},
      {"phases", phases_json(result)},
  };
}

std::string stress_series_csv(const ShearScene& scene, const ShearResult& result) {
  // Units and convention are in summary.json beside it and in
  // reference/PHYSICS.md section 8.
  std::string csv = "step,time,strain,contacts_per_particle";
  for (const char* part : {"sigma", "c", "s"})
    for (const char* component : {"xx", "yy", "zz", "xy", "xz", "yz"}) csv += fmt::format(",{}_{}", part, component);
  csv += ",C2\n";
  const double c2_factor = scene.effective_viscosity_factor();
  for (const StressSample& s : result.samples) {
    csv += fmt::format("{},{:.10g},{:.10g},{:.10g}", s.step, s.time, s.strain, s.contacts_per_particle);
    const Mat3 total = s.collisional + s.streaming;
    for (const Mat3* t : {&total, &s.collisional, &s.streaming}) {
      const Mat3& m = *t;
      csv += fmt::format(",{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}", m(0, 0), m(1, 1), m(2, 2), m(0, 1),
                         m(0, 2), m(1, 2));
    }
    const double c2 = c2_factor * total(0, 2);
    csv += std::isfinite(c2) ? fmt::format(",{:.10g}\n", c2) : std::string(",\n");
  }
  return csv;
}

std::string velocity_profile_csv(const ShearScene& scene, const ShearResult& result) {
  const double shear_rate = scene.shear_rate;
  // Header first, no comment lines (pandas, gnuplot). affine = shear_rate * z;
  // count = particles seen in the bin over the averaged samples; standard_error
  // of velocity_x from the spread of the per-sample bin means, samples taken as
  // independent. An empty bin's velocity and a standard error from fewer than
  // two samples are nan (pandas and gnuplot read it as missing), never 0.
  std::string csv = "z,velocity_x,affine,count,standard_error\n";
  const auto bins = static_cast<double>(result.velocity_profile.size());
  for (std::size_t b = 0; b < result.velocity_profile.size(); ++b) {
    const double z = (static_cast<double>(b) + 0.5) / bins * result.side;
    csv += fmt::format("{:.10g},{:.10g},{:.10g},{:.0f},{:.10g}\n", z, result.velocity_profile[b], shear_rate * z,
                       result.profile_count[b], result.profile_standard_error[b]);
  }
  return csv;
}

}  // namespace shearbench
