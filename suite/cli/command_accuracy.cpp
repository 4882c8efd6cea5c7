// `shearbench accuracy`: the binary-collision half of the speed-versus-accuracy
// study -- errors of e and T_c for every contact scheme and precision against
// dt, T_n/T_r and the touch phase, with observed orders (CSV). The cost half is
// the benchmark's --schemes mode; shearbench_reports.accuracy_report joins the two.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/io/atomic_file.hpp>
#include <shearbench/io/validate.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/analysis/accuracy_study.hpp>
#include <shearbench/analysis/convergence.hpp>
#include <shearbench/analysis/shear_accuracy.hpp>

#include "commands.hpp"
#include "integer_option.hpp"
#include "scene_options.hpp"

namespace shearbench::cli {
namespace {

std::string format_order(double order) { return std::isnan(order) ? "nan" : fmt::format("{:.3f}", order); }

// The shear-box half: every scheme and step against the reference run.
void write_shear_accuracy(const ShearAccuracyStudy& study, const std::filesystem::path& dir) {
  const std::vector<ShearAccuracyPoint> points = run_shear_accuracy(study);
  const ShearAccuracyPoint& ref = points.front();
  auto relative = [](const MeanWithError& a, const MeanWithError& b) { return a.mean / b.mean - 1.0; };
  // Standard error of a.mean / b.mean - 1 from the two independent errors.
  auto relative_error = [](const MeanWithError& a, const MeanWithError& b) {
    return std::fabs(a.mean / b.mean) * std::hypot(a.standard_error / a.mean, b.standard_error / b.mean);
  };
  // The header on the first line (pandas, gnuplot); the scene goes to the
  // sidecar accuracy_shear.json.
  std::string table =
      "scheme,dt,reference,shear_stress,shear_stress_se,pressure,pressure_se,shear_stress_difference,"
      "shear_stress_difference_se,pressure_difference,pressure_difference_se,wall_seconds\n";
  const nlohmann::json scene = {
      {"what",
       "mean stresses of the sheared box for each scheme and step against a reference run "
       "(accuracy_shear.csv)"},
      {"units",
       "a = m = K = 1, T_n = 1; stress in m/(a T_n^2), tension positive; pressure = -tr(sigma)/3; "
       "differences relative to the reference row"},
      {"n", study.scene.particles},
      {"phi", study.scene.volume_fraction},
      {"ratio", study.scene.law.ratio(study.scene.mass)},
      {"shear_rate", study.scene.shear_rate},
      {"strain", study.strain},
      {"warmup_strain", study.warmup_strain},
      {"kernel", study.scene.kernel},
      {"reference_scheme", std::string(to_string(study.reference_scheme))},
      {"reference_dt", study.reference_dt}};
  std::string summary;
  for (const ShearAccuracyPoint& p : points) {
    const double ds = relative(p.shear_stress, ref.shear_stress), dp = relative(p.pressure, ref.pressure);
    const double ds_se = p.reference ? 0.0 : relative_error(p.shear_stress, ref.shear_stress);
    const double dp_se = p.reference ? 0.0 : relative_error(p.pressure, ref.pressure);
    table += fmt::format("{},{},{},{:.8e},{:.3e},{:.8e},{:.3e},{:.4e},{:.3e},{:.4e},{:.3e},{:.2f}\n", p.scheme, p.dt,
                         p.reference ? 1 : 0, p.shear_stress.mean, p.shear_stress.standard_error, p.pressure.mean,
                         p.pressure.standard_error, ds, ds_se, dp, dp_se, p.wall_seconds);
    summary += p.reference
                   ? fmt::format(
                         "  reference {:<11} dt = T_n/{:<4.0f} sigma_xz = {:.5e} +- {:.1e}, p = {:.5e} "
                         "+- {:.1e}\n",
                         p.scheme, 1.0 / p.dt, p.shear_stress.mean, p.shear_stress.standard_error, p.pressure.mean,
                         p.pressure.standard_error)
                   : fmt::format("  {:<11} dt = T_n/{:<4.0f} sigma_xz {:+.2f}% +- {:.2f}%, p {:+.2f}% +- {:.2f}%\n",
                                 p.scheme, 1.0 / p.dt, 100 * ds, 100 * ds_se, 100 * dp, 100 * dp_se);
  }
  write_file_atomically(dir / "accuracy_shear.csv", table);
  write_file_atomically(dir / "accuracy_shear.json", scene.dump(2) + "\n");
  fmt::print("sheared box, mean stresses against the reference (relative difference +- its standard error):\n{}",
             summary);
}

}  // namespace

void add_accuracy_command(CLI::App& app) {
  struct Options {
    std::string out = "results";
    AccuracyGrid grid;
    double goal_ratio = 0.5;  // the goal's range is T_n/T_r in [0, goal_ratio]
    bool shear = false;
    ShearAccuracyStudy shear_study;
    ShearSceneOptions shear_box;  // the study's scene, but for what the study sets per run
  };
  auto options = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "accuracy",
      "Errors of e and T_c of the binary collision for every contact scheme and precision, against dt, "
      "T_n/T_r and the touch phase (mean and worst over random phases), with observed orders (CSV)");
  command->add_option("--out", options->out, "Output folder")->capture_default_str();
  command->add_option("--phases", options->grid.phases, "Random touch phases per point, >= 1")
      ->transform(int_in("phases", 1))
      ->capture_default_str();
  command->add_option("--seed", options->grid.seed, "Seed of the phases")
      ->transform(integer_in("seed", 0))
      ->capture_default_str();
  command->add_option("--ratios", options->grid.ratios, "T_n/T_r values, each in [0, 0.54]");
  command->add_option("--steps", options->grid.steps, "dt/T_n values, each in (0, 0.1]");
  command->add_flag("--shear", options->shear,
                    "Instead: the sheared box's mean stresses for each scheme and step against a reference run "
                    "(accuracy_shear.csv)");
  ShearScene& scene = options->shear_box.scene;
  scene = options->shear_study.scene;
  scene.particles = 864;
  scene.volume_fraction = 0.5;
  scene.shear_rate = 0.02;
  scene.kernel = "soa";
  add_shear_scene_options(*command, options->shear_box, kBoxOptions | kShearRateOption, "--shear: ");
  command->add_option("--strain", options->shear_study.strain, "--shear: strain of each run")->capture_default_str();
  command->add_option("--kernel", scene.kernel, "--shear: contact kernel")->capture_default_str();
  command->add_option("--threads", scene.threads, "--shear: OpenMP threads")
      ->transform(int_in("threads", 1))
      ->capture_default_str();
  command->add_option("--schemes", options->shear_study.schemes, "--shear: schemes compared with the reference");
  command->add_option("--shear-steps", options->shear_study.steps, "--shear: dt/T_n values compared");
  command->callback([options] {
    require_output_path("--out", options->out);
    if (options->shear) {
      ShearAccuracyStudy study = options->shear_study;
      study.scene = options->shear_box.with_law();
      require_range("strain", study.strain, study.warmup_strain, 1e6, /*lower_open=*/true);
      write_shear_accuracy(study, options->out);  // the folder is made when the table is written
      return;
    }
    for (const double r : options->grid.ratios) require_range("ratio T_n/T_r", r, 0.0, 0.54);
    for (const double dt : options->grid.steps) require_range("time step dt", dt, 0.0, 0.1, /*lower_open=*/true);
    require_range("phases", options->grid.phases, 1.0, 100000.0);
    const std::vector<AccuracyPoint> points = run_accuracy_study(options->grid, "oracle", "simd-float");

    std::string table =
        "scheme,precision,kernel,ratio,dt,restitution_error_mean,restitution_error_worst,"
        "contact_time_error_mean,contact_time_error_worst\n";
    using Key = std::tuple<std::string, std::string>;  // scheme, precision
    std::map<Key, std::map<double, std::vector<const AccuracyPoint*>>> by_ratio;
    std::map<Key, std::map<double, AccuracyPoint>> by_step;  // worst and mean over ratios <= goal
    for (const AccuracyPoint& p : points) {
      table += fmt::format("{},{},{},{},{},{:.6e},{:.6e},{:.6e},{:.6e}\n", p.scheme, p.precision, p.kernel, p.ratio,
                           p.dt, p.restitution_error_mean, p.restitution_error_worst, p.contact_time_error_mean,
                           p.contact_time_error_worst);
      const Key key{p.scheme, p.precision};
      by_ratio[key][p.ratio].push_back(&p);
      if (p.ratio > options->goal_ratio) continue;
      AccuracyPoint& worst = by_step[key][p.dt];
      worst.scheme = p.scheme;
      worst.precision = p.precision;
      worst.dt = p.dt;
      worst.restitution_error_worst = std::max(worst.restitution_error_worst, p.restitution_error_worst);
      worst.restitution_error_mean = std::max(worst.restitution_error_mean, p.restitution_error_mean);
      worst.contact_time_error_worst = std::max(worst.contact_time_error_worst, p.contact_time_error_worst);
    }

    std::string orders =
        "scheme,precision,ratio,restitution_order_worst,restitution_order_mean,"
        "contact_time_order_worst\n";
    for (const auto& [key, ratios] : by_ratio) {
      for (const auto& [ratio, row] : ratios) {
        std::vector<std::pair<double, double>> e_worst, e_mean, t_worst;
        for (const AccuracyPoint* p : row) {
          e_worst.emplace_back(p->dt, p->restitution_error_worst);
          e_mean.emplace_back(p->dt, p->restitution_error_mean);
          t_worst.emplace_back(p->dt, p->contact_time_error_worst);
        }
        const auto& [scheme, precision] = key;
        orders +=
            fmt::format("{},{},{},{},{},{}\n", scheme, precision, ratio, format_order(fitted_order(e_worst, precision)),
                        format_order(fitted_order(e_mean, precision)), format_order(fitted_order(t_worst, precision)));
      }
    }

    // The worst over T_n/T_r in [0, ratio_max] and all phases; one field per
    // column, no comments, so that pandas and gnuplot read the header.
    std::string steps =
        "scheme,precision,dt,restitution_error_worst,restitution_error_mean_worst_ratio,contact_time_error_worst,"
        "ratio_max\n";
    std::string step_orders = "scheme,precision,restitution_order_worst\n";  // of the worst e error over the ratios
    std::string summary;
    for (const auto& [key, row] : by_step) {
      std::vector<std::pair<double, double>> e_worst;
      for (const auto& [dt, p] : row) {
        steps += fmt::format("{},{},{},{:.6e},{:.6e},{:.6e},{}\n", p.scheme, p.precision, dt, p.restitution_error_worst,
                             p.restitution_error_mean, p.contact_time_error_worst, options->goal_ratio);
        e_worst.emplace_back(dt, p.restitution_error_worst);
      }
      const auto& [scheme, precision] = key;
      const double order = fitted_order(e_worst, precision);
      step_orders += fmt::format("{},{},{}\n", scheme, precision, format_order(order));
      const auto at50 = row.find(0.02);
      summary += fmt::format(
          "  {:<12} {:<7} worst e error at dt = T_n/50: {:>9}   order of the worst e error {:>6}\n", scheme, precision,
          at50 == row.end() ? std::string("-") : fmt::format("{:.2e}", at50->second.restitution_error_worst),
          format_order(order));
    }

    const std::filesystem::path dir = options->out;  // made by the first write
    write_file_atomically(dir / "accuracy_collisions.csv", table);
    write_file_atomically(dir / "accuracy_orders.csv", orders);
    write_file_atomically(dir / "accuracy_by_step.csv", steps);
    write_file_atomically(dir / "accuracy_step_orders.csv", step_orders);
    fmt::print("binary collisions, {} phases a point, T_n/T_r in [0, {}], orders fitted over dt <= {} T_n:\n{}",
               options->grid.phases, options->goal_ratio, kOrderFitLargestStep, summary);
  });
}

}  // namespace shearbench::cli
