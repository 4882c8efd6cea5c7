// `shearbench figures`: the main job's data for the paper's Figs. 1 and 2 --
// analytic curves, simulated points from every kernel, and the convergence of
// the simulated values with dt. Plots are drawn from these CSVs by
// scripts/plot/figures.gp.

#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/io/atomic_file.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/analysis/convergence.hpp>

#include "commands.hpp"
#include "curve_table.hpp"

namespace shearbench::cli {
namespace {

reference::CollisionOutcome analytic(ContactModel model, double ratio) {
  return model == ContactModel::series ? reference::series_collision(ratio) : reference::parallel_collision(ratio);
}

// Ratios of the simulated points: across each model's rebounding range, close
// to its critical ratio, and on the sticking side.
std::vector<double> point_ratios(ContactModel model) {
  if (model == ContactModel::series) {
    return {0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.52, 0.53, 0.535, 0.54, 0.55, 0.58};
  }
  return {0.5, 0.75, 0.8, 0.9, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0};
}

constexpr double kPointSteps[] = {0.1, 0.02};
constexpr double kConvergenceSteps[] = {0.08, 0.04, 0.02, 0.01, 0.005};

struct Figures {
  std::string simulated =
      "kernel,model,dt,ratio,analytic_contact_time,simulated_contact_time,"
      "analytic_restitution,simulated_restitution\n";
  std::string convergence = "kernel,model,ratio,dt,contact_time_error,restitution_error\n";
  std::string orders = "kernel,model,ratio,contact_time_order,restitution_order\n";
  std::string summary;
};

void simulate_kernel(std::string_view kernel, ContactModel model, Figures& figures) {
  for (const double dt : kPointSteps) {
    for (const double ratio : point_ratios(model)) {
      const auto exact = analytic(model, ratio);
      const auto run = simulate_collision({.model = model, .ratio = ratio, .dt = dt, .kernel = std::string(kernel)});
      figures.simulated += fmt::format("{},{},{},{},{:.12g},{:.12g},{:.12g},{:.12g}\n", kernel, to_string(model), dt,
                                       ratio, exact.contact_time.value_or(NAN), run.contact_time.value_or(NAN),
                                       exact.restitution, run.restitution);
    }
  }
  const std::vector<double> ratios =
      model == ContactModel::series ? std::vector<double>{0.0, 0.2, 0.4, 0.5} : std::vector<double>{0.8, 1.0, 2.0};
  for (const double ratio : ratios) {
    const auto exact = analytic(model, ratio);
    std::vector<double> steps, time_errors, restitution_errors;
    for (const double dt : kConvergenceSteps) {
      const auto run = simulate_collision({.model = model, .ratio = ratio, .dt = dt, .kernel = std::string(kernel)});
      const double time_error = run.contact_time.value_or(NAN) / *exact.contact_time - 1.0;
      const double restitution_error = run.restitution / exact.restitution - 1.0;
      figures.convergence += fmt::format("{},{},{},{},{:.6e},{:.6e}\n", kernel, to_string(model), ratio, dt, time_error,
                                         restitution_error);
      steps.push_back(dt);
      time_errors.push_back(time_error);
      restitution_errors.push_back(restitution_error);
    }
    // At ratio 0 the series restitution is exactly 1 up to round-off: no order.
    const bool restitution_exact = std::fabs(restitution_errors.back()) < 1e-12;
    const double time_order = observed_order(steps, time_errors);
    const double restitution_order = restitution_exact ? NAN : observed_order(steps, restitution_errors);
    figures.orders +=
        fmt::format("{},{},{},{:.3f},{:.3f}\n", kernel, to_string(model), ratio, time_order, restitution_order);
    figures.summary += fmt::format(
        "  {:<10} {:<8} T_n/T_r = {:<5}  order of T_c error {:5.2f}, of e error {}\n", kernel, to_string(model), ratio,
        time_order, restitution_exact ? std::string("(exact)") : fmt::format("{:5.2f}", restitution_order));
  }
}

}  // namespace

void add_figures_command(CLI::App& app) {
  auto out = std::make_shared<std::string>("results");
  auto* command = app.add_subcommand("figures",
                                     "Write the data of Figs. 1 and 2: analytic curves, simulated points "
                                     "of every kernel and their convergence with dt (CSV)");
  command->add_option("--out", *out, "Output folder")->capture_default_str();
  command->callback([out] {
    require_output_path("--out", *out);
    Figures figures;
    for (const KernelInfo& kernel : registered_kernels()) {
      for (const ContactModel model : {ContactModel::series, ContactModel::parallel}) {
        simulate_kernel(kernel.name, model, figures);
      }
    }
    const std::filesystem::path dir = *out;  // made by the first write
    write_file_atomically(dir / "analytic_series.csv",
                          analytic_curve_csv(ContactModel::series, default_curve_range(ContactModel::series)));
    write_file_atomically(dir / "analytic_parallel.csv",
                          analytic_curve_csv(ContactModel::parallel, default_curve_range(ContactModel::parallel)));
    write_file_atomically(dir / "simulated_points.csv", figures.simulated);
    write_file_atomically(dir / "convergence.csv", figures.convergence);
    write_file_atomically(dir / "convergence_order.csv", figures.orders);
    fmt::print("series critical ratio T_n/T_r = {:.10f} (sticks above)\n", reference::series_critical_ratio());
    fmt::print("observed convergence orders of the simulated binary collision (dt = {} .. {} T_n):\n{}",
               kConvergenceSteps[0], kConvergenceSteps[std::size(kConvergenceSteps) - 1], figures.summary);
  });
}

}  // namespace shearbench::cli
