#include <shearbench/runs/rheology_tables.hpp>

#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/reference/kinetic_theory.hpp>
#include <shearbench/io/atomic_file.hpp>
#include <shearbench/analysis/constitutive_fit.hpp>
#include <shearbench/runs/rheology_point.hpp>
#include <shearbench/analysis/friction_law.hpp>

namespace shearbench {
namespace {

// The point's mu(I) columns (analysis/friction_law.hpp) from its mean total
// stress; null where it has no steady-state stresses or p <= 0.
std::array<nlohmann::json, 4> friction_columns(const ShearScene& scene, const nlohmann::json& total) {
  std::array<nlohmann::json, 4> columns{nullptr, nullptr, nullptr, nullptr};
  for (const char* c : {"xx", "yy", "zz", "xz"}) {
    if (total[c].is_null()) return columns;
  }
  const auto component = [&](const char* c) {
    return MeanWithError{total[c]["mean"].get<double>(), total[c]["standard_error"].get<double>()};
  };
  const std::optional<FrictionLaw> law =
      friction_law(scene, component("xx"), component("yy"), component("zz"), component("xz"));
  if (!law) return columns;
  return {law->inertial_number, law->inertial_number_standard_error, law->friction, law->friction_standard_error};
}

// The builds that computed a point, in order, "VERSION REVISION" each, joined
// by ';' (empty for a summary written before provenance was recorded).
std::string builds_field(const nlohmann::json& summary) {
  if (!summary.contains("provenance")) return "";
  std::string out;
  for (const nlohmann::json& b : summary["provenance"]["builds"]) {
    if (!out.empty()) out += ';';
    out += fmt::format("{} {}", b["version"].get<std::string>(), b["git_revision"].get<std::string>());
  }
  return out;
}

}  // namespace

// One row per point done, from its summary.json: what the plots and fits read.
std::string points_table(const RheologyStudy& study, const std::filesystem::path& out) {
  std::string csv =
      "point,phi,restitution,ratio,shear_rate_Tn,n,seed,strain,from_strain,to_strain,samples,"
      "sigma_xx,sigma_xx_se,sigma_yy,sigma_yy_se,sigma_zz,sigma_zz_se,sigma_xz,sigma_xz_se,"
      "collisional_xz,streaming_xz,collisional_pressure,streaming_pressure,"
      "P_dimensionless,tau_dimensionless,tau_dimensionless_se,P_xx_dimensionless,P_yy_dimensionless,P_zz_dimensionless,"
      "P_collisional_dimensionless,P_streaming_dimensionless,tau_collisional_dimensionless,tau_streaming_dimensionless,"
      "C2,C2_se,N1_over_p,N2_over_p,stress_ratio,"
      "autocorrelation_time_xz_samples,band_onset_strain,q6_initial,q6_final,translational_initial,"
      "contacts_per_particle,relaxation_time_times_strain_rate,C1,C1_se,C3,C3_se,C4,C4_se,"
      "particle_steps,wall_seconds,kernel,threads,inertial_number,inertial_number_se,mu,mu_se,builds\n";
  const auto field = [](const nlohmann::json& value) -> std::string {
    if (value.is_null()) return "";
    if (value.is_number()) return fmt::format("{:.10g}", value.get<double>());
    if (value.is_boolean()) return value.get<bool>() ? "1" : "0";
    return value.get<std::string>();
  };
  for (const RheologyPoint& point : study.points) {
    PointStatus status = rheology_point_status(out / point.id, point);
    if (!status.done) continue;
    const nlohmann::json s = std::move(status.summary);
    const auto& p = s["parameters"];
    const auto& total = s["stress"]["total"];
    const auto& coll = s["stress"]["collisional"];
    const auto& stream = s["stress"]["streaming"];
    const auto mean = [](const nlohmann::json& e) { return e.is_null() ? nlohmann::json(nullptr) : e["mean"]; };
    const auto error = [](const nlohmann::json& e) {
      return e.is_null() ? nlohmann::json(nullptr) : e["standard_error"];
    };
    const auto pressure = [&](const nlohmann::json& part) -> nlohmann::json {
      if (part["xx"].is_null()) return nullptr;
      return -(part["xx"]["mean"].get<double>() + part["yy"]["mean"].get<double>() + part["zz"]["mean"].get<double>()) /
             3.0;
    };
    const auto& dimless = s["dimensionless"];
    const auto& visc = s["effective_viscosity"];
    const auto& aniso = s["anisotropy"];
    const auto maybe = [](const nlohmann::json& object, const char* key) {
      return object.is_null() ? nlohmann::json(nullptr) : object[key];
    };
    std::vector<std::string> row{
        point.id,
        field(p["phi"]),
        field(p["restitution"]),
        field(p["ratio"]),
        field(p["shear_rate_times_Tn"]),
        field(p["n"]),
        field(p["seed"]),
        field(p["strain"]),
        field(s["steady_state"]["from_strain"]),
        field(s["steady_state"]["to_strain"]),
        field(s["steady_state"]["samples"]),
        field(mean(total["xx"])),
        field(error(total["xx"])),
        field(mean(total["yy"])),
        field(error(total["yy"])),
        field(mean(total["zz"])),
        field(error(total["zz"])),
        field(mean(total["xz"])),
        field(error(total["xz"])),
        field(mean(coll["xz"])),
        field(mean(stream["xz"])),
        field(pressure(coll)),
        field(pressure(stream)),
        field(maybe(dimless, "pressure")),
        field(maybe(dimless, "shear_stress")),
        field(maybe(dimless, "shear_stress_standard_error")),
        field(maybe(dimless, "P_xx")),
        field(maybe(dimless, "P_yy")),
        field(maybe(dimless, "P_zz")),
        field(maybe(dimless, "pressure_collisional")),
        field(maybe(dimless, "pressure_streaming")),
        field(maybe(dimless, "shear_stress_collisional")),
        field(maybe(dimless, "shear_stress_streaming")),
        field(maybe(visc, "C2")),
        field(maybe(visc, "standard_error")),
        field(maybe(aniso, "N1_over_p")),
        field(maybe(aniso, "N2_over_p")),
        field(maybe(aniso, "stress_ratio")),
        field(total["xz"].is_null() ? nlohmann::json(nullptr) : total["xz"]["autocorrelation_time_samples"]),
        field(s["band"]["onset_strain"]),
        field(s["order"]["q6_initial"]),
        field(s["order"]["q6_final"]),
        field(s["order"]["translational_initial"]),
        field(s["mean_contacts_per_particle"]),
        field(s["constitutive"]["relaxation_time_times_strain_rate"]),
        field(mean(s["constitutive"]["C1"])),
        field(error(s["constitutive"]["C1"])),
        field(mean(s["constitutive"]["C3"])),
        field(error(s["constitutive"]["C3"])),
        field(mean(s["constitutive"]["C4"])),
        field(error(s["constitutive"]["C4"])),
        field(s["cost"]["particle_steps"]),
        field(s["cost"]["wall_seconds"]),
        field(p["kernel"]),
        field(p["threads"])};
    for (const nlohmann::json& column : friction_columns(*point.scene, total)) row.push_back(field(column));
    row.push_back(builds_field(s));
    for (std::size_t k = 0; k < row.size(); ++k) csv += (k ? "," : "") + row[k];
    csv += "\n";
  }
  return csv;
}

// C1..C4 against T_r |e| at each (phi, e) of the study's points done, pooling seeds.
std::string constitutive_fits(const RheologyStudy& study, const std::filesystem::path& out) {
  std::map<std::pair<double, double>, std::vector<nlohmann::json>> groups;
  for (const RheologyPoint& point : study.points) {
    PointStatus status = rheology_point_status(out / point.id, point);
    if (!status.done) continue;
    groups[{point.scene->volume_fraction, point.restitution}].push_back(std::move(status.summary));
  }
  std::string csv =
      "phi,restitution,ratio,coefficient,points,x_min,x_max,intercept,intercept_se,slope,slope_se,chi2_per_dof\n";
  for (const auto& [key, summaries] : groups) {
    for (const char* name : {"C1", "C2", "C3", "C4"}) {
      std::vector<CoefficientPoint> points;
      for (const nlohmann::json& s : summaries) {
        const nlohmann::json& c = s["constitutive"][name];
        if (c.is_null() || !(c["standard_error"].get<double>() > 0.0)) continue;
        points.push_back({s["constitutive"]["relaxation_time_times_strain_rate"].get<double>(), c["mean"].get<double>(),
                          c["standard_error"].get<double>()});
      }
      std::set<double> distinct;
      for (const CoefficientPoint& p : points) distinct.insert(p.x);
      if (distinct.size() < 2) continue;
      const LinearFit fit = fit_linear(points);
      csv += fmt::format(
          "{:.6g},{:.6g},{:.10g},{},{},{:.6g},{:.6g},{:.10g},{:.10g},{:.10g},{:.10g},{}\n", key.first, key.second,
          summaries.front()["parameters"]["ratio"].get<double>(), name, fit.points, *distinct.begin(),
          *distinct.rbegin(), fit.intercept, fit.intercept_standard_error, fit.slope, fit.slope_standard_error,
          std::isnan(fit.chi_squared_per_degree) ? std::string() : fmt::format("{:.6g}", fit.chi_squared_per_degree));
    }
  }
  return csv;
}

// The kinetic-theory lines (Lun et al. 1984) for the study's restitutions.
std::string kinetic_theory_table(const RheologyStudy& study) {
  std::set<double> restitutions;
  for (const RheologyPoint& p : study.points) restitutions.insert(p.restitution);
  std::string csv =
      "radial_distribution,restitution,phi,temperature,P_dimensionless,P_streaming,P_collisional,"
      "tau_dimensionless,tau_streaming,tau_collisional\n";
  for (const auto& [form, name, limit] :
       {std::tuple{reference::RadialDistribution::carnahan_starling, "carnahan-starling", 0.74},
        std::tuple{reference::RadialDistribution::lun_savage, "lun-savage", reference::kLunSavageMaximumFraction}}) {
    for (const double e : restitutions) {
      for (double phi = 0.01; phi < limit - 1e-9; phi += 0.005) {
        const reference::KineticShearStresses k = reference::lun_simple_shear(phi, e, form);
        csv += fmt::format("{},{:.6g},{:.4f},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", name, e, phi,
                           k.temperature, k.pressure, k.pressure_streaming, k.pressure_collisional, k.shear_stress,
                           k.shear_stress_streaming, k.shear_stress_collisional);
      }
    }
  }
  return csv;
}

void write_tables(const RheologyStudy& study, const std::filesystem::path& out) {
  write_file_atomically(out / "points.csv", points_table(study, out));
  // A study of one shear rate per (phi, e) has nothing to fit: no table then
  // (a header without rows is not a table).
  const std::string fits = constitutive_fits(study, out);
  if (fits.find('\n') + 1 < fits.size()) write_file_atomically(out / "constitutive_fit.csv", fits);
  write_file_atomically(out / "kinetic_theory.csv", kinetic_theory_table(study));
}

}  // namespace shearbench
