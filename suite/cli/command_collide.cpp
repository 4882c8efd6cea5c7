// `shearbench collide`: one head-on binary collision, simulated and analytic.

#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <shearbench/reference/binary_collision.hpp>
#include <shearbench/kernels/registry.hpp>
#include <shearbench/harness/collision.hpp>
#include <shearbench/formats/json_output.hpp>

#include "commands.hpp"
#include "scene_options.hpp"

namespace shearbench::cli {

void add_collide_command(CLI::App& app) {
  struct Options {
    CollisionSetup setup;
    std::string precision = "double";
    bool json = false;
  };
  auto options = std::make_shared<Options>();
  auto* command = app.add_subcommand("collide",
                                     "Simulate one head-on binary collision and compare it with the "
                                     "analytic contact time and restitution");
  command->add_option("--ratio", options->setup.ratio, "T_n/T_r = sqrt(mK)/R, >= 0")->required();
  command->add_option("--dt", options->setup.dt, "Time step dt/T_n, in (0, 1]")->capture_default_str();
  add_model_option(*command, options->setup.model);
  command->add_option("--kernel", options->setup.kernel, "Contact kernel (see `shearbench kernels`)")
      ->capture_default_str();
  command->add_option("--phase", options->setup.phase, "Where within a step the first touch falls, in [0, 1)")
      ->capture_default_str();
  add_scheme_option(*command, options->setup.scheme);
  add_precision_option(*command, options->precision);
  command->add_flag("--allow-unstable", options->setup.allow_unstable_scheme,
                    "Run explicit Euler even where dt > 2 T_r makes it unstable");
  command->add_flag("--json", options->json, "Print one JSON object");
  command->callback([options] {
    options->setup.kernel = kernel_at_precision(options->setup.kernel, options->precision);
    const CollisionSetup& setup = options->setup;
    const CollisionMeasurement simulated = simulate_collision(setup);
    const auto analytic = setup.model == ContactModel::series ? reference::series_collision(setup.ratio)
                                                              : reference::parallel_collision(setup.ratio);
    const double critical =
        setup.model == ContactModel::series ? reference::series_critical_ratio() : reference::parallel_critical_ratio();
    if (options->json) {
      const nlohmann::json out = {
          {"command", "collide"},
          {"units", "time in T_n = sqrt(m/K); speeds relative"},
          {"parameters",
           [&] {
             nlohmann::json p = collision_parameters_json(setup, simulated.approach_speed);
             p["precision"] = options->precision;
             return p;
           }()},
          {"critical_ratio", critical},
          {"analytic", outcome_json(analytic.contact_time, analytic.restitution)},
          {"simulated",
           [&] {
             auto s = outcome_json(simulated.contact_time, simulated.restitution);
             s["steps"] = simulated.steps;
             return s;
           }()},
      };
      fmt::print("{}\n", out.dump(2));
      return;
    }
    auto show = [](const std::optional<double>& t) { return t ? fmt::format("{:.10g}", *t) : std::string("sticks"); };
    fmt::print("{} model, T_n/T_r = {}, dt = {} T_n, phase {}, scheme {}, kernel {}\n", to_string(setup.model),
               setup.ratio, setup.dt, setup.phase, to_string(setup.scheme), setup.kernel);
    fmt::print("  analytic : T_c/T_n = {:<16}  e = {:.10g}\n", show(analytic.contact_time), analytic.restitution);
    fmt::print("  simulated: T_c/T_n = {:<16}  e = {:.10g}\n", show(simulated.contact_time), simulated.restitution);
  });
}

}  // namespace shearbench::cli
