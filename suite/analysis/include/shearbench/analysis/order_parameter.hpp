#pragma once
// How crystalline a box is: the measures reported for every rheology point, at
// the start and as a time series under shear (reference/PHYSICS.md,
// section 6.2). Lengths in a.

#include <cstddef>
#include <vector>

#include <shearbench/physics/lees_edwards.hpp>
#include <shearbench/physics/system_state.hpp>

namespace shearbench {

// Global bond-orientational order Q6 (Steinhardt, Nelson and Ronchetti 1983):
// Q6 = sqrt(4 pi / 13 sum_m |<Y6m(bond)>|^2), averaged over the bonds shorter
// than `cutoff` of up to `centres` particles (evenly spaced ids; all when N is
// smaller), under the Lees-Edwards minimum image at `offset`. 0.5745 for a
// perfect fcc crystal, about 1/sqrt(bonds) for a disordered box. Returns 0 when
// there is no bond. Cost O(centres N).
[[nodiscard]] double bond_orientational_order(const std::vector<Vec3>& positions, const LeesEdwardsBox& box,
                                              double offset, double cutoff, std::size_t centres = 1000);

// Translational order |(1/N) sum_j exp(i k . x_j)| at the fcc (111) reciprocal
// vector k = (2 pi / l)(1, 1, 1) of the lattice the packing starts from
// (l = L / cells, cells from fcc_cells_for): 1 for that lattice, about N^(-1/2) for a
// disordered box. Returns nothing meaningful under shear once the lattice
// planes have been displaced; it is a measure of the start.
[[nodiscard]] double fcc_translational_order(const std::vector<Vec3>& positions, double side, int cells);

// The fcc unit cells per side of the lattice the packing starts from: the
// smallest c with 4 c^3 >= N (the sites beyond N are vacancies).
[[nodiscard]] int fcc_cells_for(std::size_t particles);

}  // namespace shearbench
