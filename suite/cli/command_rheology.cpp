// `shearbench rheology STUDY`: every point of a rheology study, each a resumable
// run in its own folder (shearbench/runs/rheology_point.hpp), points already done skipped,
// one or more side by side, then the study's table of all points done.

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <tuple>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/reference/kinetic_theory.hpp>
#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/output_lock.hpp>
#include <shearbench/io/stop_on_signal.hpp>
#include <shearbench/harness/shear_run.hpp>
#include <shearbench/analysis/constitutive_fit.hpp>
#include <shearbench/runs/rheology_point.hpp>
#include <shearbench/runs/rheology_study.hpp>

#include "commands.hpp"

namespace shearbench::cli {
namespace {

struct Options {
  std::string study;
  std::optional<std::string> out;  // absent: the study's run.output
  int jobs = 1;
  std::string only;
  bool list = false;
  bool quiet = false;
};

nlohmann::json read_summary(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

double particle_steps(const RheologyPoint& p) {
  return static_cast<double>(p.scene->particles) * static_cast<double>(p.scene->steps);
}

// The inertial number I = |gamma| d / sqrt(p / rho_p) and the friction
// coefficient mu = sigma_xz sign(gamma) / p of a point (mu(I) rheology), from
// its mean total stress. Stresses here are tension positive, so sigma_xz > 0 for
// gamma > 0 and p = -(sigma_xx + sigma_yy + sigma_zz) / 3 > 0 in compression
// (mu = -P_xz / p in the compression-positive convention). Standard errors by
// first-order propagation: the pressure's as (se_xx + se_yy + se_zz) / 3, the
// bound for any correlation of the three, then sigma_xz and p taken as
// independent. Null where the point has no steady-state stresses or p <= 0.
struct FrictionLaw {
  nlohmann::json inertial_number, inertial_number_se, mu, mu_se;
};

FrictionLaw friction_law(const ShearScene& scene, const nlohmann::json& total) {
  FrictionLaw out{nullptr, nullptr, nullptr, nullptr};
  for (const char* c : {"xx", "yy", "zz", "xz"}) {
    if (total[c].is_null()) return out;
  }
  const auto mean = [&](const char* c) { return total[c]["mean"].get<double>(); };
  const auto error = [&](const char* c) { return total[c]["standard_error"].get<double>(); };
  const double pressure = -(mean("xx") + mean("yy") + mean("zz")) / 3.0;
  if (!(pressure > 0.0)) return out;
  const double pressure_se = (error("xx") + error("yy") + error("zz")) / 3.0;
  const double density = scene.mass / (4.0 / 3.0 * std::numbers::pi * std::pow(scene.radius, 3));
  const double rate = std::fabs(scene.shear_rate);
  const double inertial = rate * 2.0 * scene.radius / std::sqrt(pressure / density);
  const double sign = scene.shear_rate > 0 ? 1.0 : -1.0;
  const double mu = sign * mean("xz") / pressure;
  out.inertial_number = inertial;
  out.inertial_number_se = 0.5 * inertial * pressure_se / pressure;
  out.mu = mu;
  out.mu_se = std::hypot(error("xz") / pressure, mu * pressure_se / pressure);
  return out;
}

// The builds that computed a point, in order, "VERSION REVISION" each, joined
// by ';' (empty for a summary written before provenance was recorded).
std::string builds_field(const nlohmann::json& summary) {
  if (!summary.contains("provenance")) return "";
  std::string out;
  for (const nlohmann::json& b : summary["provenance"]["builds"]) {
    out += (out.empty() ? "" : ";") + b["version"].get<std::string>() + " " + b["git_revision"].get<std::string>();
  }
  return out;
}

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
    const std::filesystem::path path = out / point.id / "summary.json";
    if (!std::filesystem::exists(path)) continue;
    const nlohmann::json s = read_summary(path);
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
    const FrictionLaw friction = friction_law(*point.scene, total);
    row.push_back(field(friction.inertial_number));
    row.push_back(field(friction.inertial_number_se));
    row.push_back(field(friction.mu));
    row.push_back(field(friction.mu_se));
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
    const std::filesystem::path path = out / point.id / "summary.json";
    if (!std::filesystem::exists(path)) continue;
    groups[{point.scene->volume_fraction, point.restitution}].push_back(read_summary(path));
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

void run_study(const Options& options) {
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument(fmt::format("--jobs = {} is out of range: it must be from 1 to 64", options.jobs));
  }
  RheologyStudy study = load_rheology_study(options.study);
  if (options.out) require_output_path("--out", *options.out);
  const std::filesystem::path out = options.out ? std::filesystem::path(*options.out) : study.output;
  require_output_path("run.output", out);
  std::vector<const RheologyPoint*> selected;
  const std::regex only(options.only.empty() ? ".*" : options.only);
  for (RheologyPoint& p : study.points) {
    if (options.jobs > 1) p.scene = p.scene.serial();  // one core per point
    if (std::regex_search(p.id, only)) selected.push_back(&p);
  }
  if (selected.empty())
    throw std::invalid_argument(fmt::format("--only '{}' matches no point of the study", options.only));

  double total_work = 0.0, pending_work = 0.0;
  std::vector<const RheologyPoint*> pending;
  for (const RheologyPoint* p : selected) {
    total_work += particle_steps(*p);
    if (!rheology_point_done(out / p->id)) {
      pending.push_back(p);
      pending_work += particle_steps(*p);
    }
  }
  if (options.list) {
    for (const RheologyPoint* p : selected) {
      fmt::print("{:<34} {:>12} steps {:>10.3g} particle-steps  {}\n", p->id, p->scene->steps, particle_steps(*p),
                 rheology_point_done(out / p->id) ? "done" : "to do");
    }
    fmt::print("{} points, {} to do: {:.3g} of {:.3g} particle-steps\n", selected.size(), pending.size(), pending_work,
               total_work);
    return;
  }
  // One writer per study: a second `rheology` into the same folder would run
  // the same points from the same checkpoints.
  StopOnSignal stop_on_signal(true);
  OutputLock lock(out, kFolderLockName, "study folder " + out.string());
  write_file_atomically(out / "study.toml", study.source);

  const std::atomic<bool>& stop = stop_on_signal.requested();
  std::atomic<std::size_t> next{0};
  std::mutex report;
  std::size_t done = selected.size() - pending.size();
  double work_done = 0.0;
  std::vector<std::string> failures;
  const auto started = std::chrono::steady_clock::now();
  const auto worker = [&] {
    for (std::size_t k = next++; k < pending.size() && !stop; k = next++) {
      const RheologyPoint& point = *pending[k];
      try {
        const PointRunInfo info = run_rheology_point(point, out / point.id, &stop);
        const std::lock_guard guard(report);
        if (!info.finished) continue;
        ++done;
        work_done += particle_steps(point);
        // The tables after every point, so that an interrupted study's are current.
        write_tables(study, out);
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        const double rate = work_done / elapsed;
        if (!options.quiet) {
          fmt::print(stderr, "rheology: {}/{} points done: {} in {:.1f} s ({:.3g} particle-steps/s); ETA {:.0f} s\n",
                     done, selected.size(), point.id, info.wall_seconds,
                     static_cast<double>(info.steps_taken) * static_cast<double>(point.scene->particles) /
                         std::max(info.wall_seconds, 1e-9),
                     (pending_work - work_done) / std::max(rate, 1e-9));
        }
      } catch (const std::exception& error) {
        const std::lock_guard guard(report);
        failures.push_back(fmt::format("{}: {}", point.id, error.what()));
        fmt::print(stderr, "rheology: point {} failed: {}\n", point.id, error.what());
      }
    }
  };
  std::vector<std::thread> workers;
  for (int j = 1; j < options.jobs; ++j) workers.emplace_back(worker);
  worker();
  for (std::thread& t : workers) t.join();
  write_tables(study, out);
  if (stop) {
    fmt::print(stderr,
               "rheology: stopped; the running points wrote their checkpoints: run the same command to resume\n");
    throw Interrupted{};
  }
  if (!failures.empty()) {
    std::string all;
    for (const std::string& f : failures) all += "\n  " + f;
    throw std::runtime_error(fmt::format("{} of {} points failed:{}", failures.size(), pending.size(), all));
  }
  if (!options.quiet) fmt::print(stderr, "rheology: {} points done; table {}\n", done, (out / "points.csv").string());
}

}  // namespace

void add_rheology_command(CLI::App& app) {
  auto options = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "rheology", "Run a rheology study (suite/studies/README.md): every point a resumable run in its own folder");
  command->add_option("study", options->study, "study file (a scene file with a [study] table)")->required();
  command->add_option("--out", options->out, "output folder (default: the study's run.output)");
  command->add_option("--jobs", options->jobs, "points run side by side, one thread each (1..64)");
  command->add_option("--only", options->only, "run only the points whose id matches this regular expression");
  command->add_flag("--list", options->list, "list the points, their cost and which are done; run nothing");
  command->add_flag("--quiet", options->quiet, "no progress lines");
  command->callback([options] { run_study(*options); });
}

}  // namespace shearbench::cli
