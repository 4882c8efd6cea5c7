#pragma once
// Each subcommand registers its options and its action on the application.
// Actions throw std::invalid_argument for bad input (exit status 2, nothing
// written), std::runtime_error for failures while running (exit status 1), and
// Interrupted when a run stopped on SIGINT/SIGTERM (exit status 130).

#include <CLI/CLI.hpp>

namespace shearbench::cli {

// A run that stopped on a signal, having said on standard error what it kept.
struct Interrupted {};
inline constexpr int kInterruptedStatus = 130;  // 128 + SIGINT, as a shell reports it

void add_curves_command(CLI::App& app);
void add_collide_command(CLI::App& app);
void add_shear_command(CLI::App& app);
void add_figures_command(CLI::App& app);
void add_kernels_command(CLI::App& app);
void add_scene_commands(CLI::App& app);  // plan, run
void add_crosscheck_command(CLI::App& app);
void add_export_lammps_command(CLI::App& app);
void add_accuracy_command(CLI::App& app);
void add_rheology_command(CLI::App& app);
void add_analyse_command(CLI::App& app);

}  // namespace shearbench::cli
