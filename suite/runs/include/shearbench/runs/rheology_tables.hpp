#pragma once
// A study's tables, from the summaries of its points done (reference/PHYSICS.md
// section 8 defines each column): points.csv (a row per point: the steady-state
// stresses, the dimensionless forms, C1..C4, the order, the cost, mu(I)),
// constitutive_fit.csv (C1..C4 against T_r |e| per (phi, e), pooling seeds) and
// kinetic_theory.csv (Lun et al. 1984 for the study's restitutions).

#include <filesystem>
#include <string>

#include <shearbench/runs/rheology_study.hpp>

namespace shearbench {

[[nodiscard]] std::string points_table(const RheologyStudy& study, const std::filesystem::path& out);
[[nodiscard]] std::string constitutive_fits(const RheologyStudy& study, const std::filesystem::path& out);
[[nodiscard]] std::string kinetic_theory_table(const RheologyStudy& study);

// Writes the three into `out` (constitutive_fit.csv only where there is a line
// to fit), atomically; called after every point, so that an interrupted study's
// tables are current.
void write_tables(const RheologyStudy& study, const std::filesystem::path& out);

}  // namespace shearbench
