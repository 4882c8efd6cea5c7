#pragma once
// The largest stable time step of the suite's leapfrog (kick, drift) with its
// one-step contact laws, from the stiffness K, the mass m and the number of
// contacts per particle the harness expects. Used by `plan` and by the shear
// harness (validate(ShearScene) refuses a step above it). Times in the unit of
// the contact law (T_n = sqrt(m/K) on the command line).
//
// Derivation (stated once, here):
// 1. A dense box near equilibrium is a network of linear springs K along the
//    contact normals. With the mass matrix m I its normal modes have
//    omega^2 = eigenvalues of (K/m) B^T B (B: bond extensions from
//    displacements). Since ((u_j - u_i).n)^2 <= 2 (u_i.n)^2 + 2 (u_j.n)^2,
//      omega_max^2 <= (K / mu) max_i lambda_max(F_i),   mu = m/2,
//    with mu the reduced mass of a pair (a lone pair has omega^2 = K/mu = 2K/m)
//    and F_i = sum over the contacts of i of n n^T the particle's fabric
//    tensor, whose trace is its coordination z.
// 2. The harness knows only the z it expects, so it assumes the directions:
//    z contacts spread isotropically give lambda_max(F) = z/3, which makes the
//    bound exact for the simple cubic (z = 6), bcc (8) and fcc (12) lattices
//    (fcc: omega_max^2 = 8 K/m, reached at the X and L points of the zone); every
//    12-contact neighbourhood of equal spheres (fcc, hcp, icosahedral) is
//    isotropic. Two or more contacts may include two opposite ones on a line (a
//    force chain: lambda = 2), and fewer than two are collinear (lambda = z), so
//      lambda_F(z) = z for z <= 2, max(2, z/3) above.
//    Forces already carried by contacts add a geometric stiffness f/r across the
//    normal, |f|/(K r) = stretch / r of a few percent at most: neglected.
// 3. Leapfrog on an undamped mode is stable for omega dt < 2. The contact laws
//    change that per mode as follows (exact for the linear network, since every
//    bond has the same K and T_r, so the modes do not mix):
//    - series (reference/include/shearbench/physics/contact_law.hpp): f_n = q f_{n-1} + K g s_n with
//      q = e^{-h}, h = dt/T_r and the one-step gain g = (1 - q)/h <= 1: the
//      dashpot lowers the stiffness seen over a step to K g and lets the force
//      relax. A mode x_n ~ z^n then obeys z^2 - (1 + q - Omega^2) z + q = 0 with
//      Omega^2 = omega^2 dt^2 g (besides a neutral root z = 1), whose roots lie
//      inside the unit circle iff Omega^2 < 2 (1 + q), i.e.
//        omega^2 dt^2 < 2 h coth(h/2)     (-> omega dt < 2 as T_r -> infinity),
//      solved for dt (its left side grows faster than its right).
//    - parallel: f_n = K delta_n + (R/dt) s_n, a damping lagged by half a step:
//      z^2 + (Omega^2 + c - 2) z + 1 - c = 0, Omega = omega dt, c = Omega^2 T_r/dt;
//      stable iff Omega^2 (1 + 2 T_r/dt) < 4, i.e.
//        dt < sqrt(T_r^2 + 4/omega^2) - T_r.
//    - series with explicit Euler (q = 1 - h, g = 1): stable iff h < 2 and
//      omega^2 dt^2 < 2 (2 - h) (stability.cpp, euler_dt_max).

#include <shearbench/physics/contact_law.hpp>
#include <shearbench/harness/shear_scene.hpp>

namespace shearbench {

struct StabilityLimit {
  double coordination = 0.0;  // expected contacts per particle z
  double fabric = 0.0;        // lambda_max of the fabric tensor assumed for z
  double omega_max = 0.0;     // highest mode frequency sqrt(lambda K / mu) [1/time]
  double dt_max = 0.0;        // largest stable step [time]; dt must be below it
};

// Contacts per particle the harness expects in a sheared box: a dense box
// (phi >= 0.5) may reach the fcc-like 12; a dilute one rarely more than 6.
[[nodiscard]] double expected_coordination(double volume_fraction) noexcept;

// lambda_F(z) of the derivation above.
[[nodiscard]] double fabric_eigenvalue(double coordination) noexcept;

// The bound for mass m, the law's K and T_r and z contacts per particle.
[[nodiscard]] StabilityLimit stability_limit(ContactModel model, const ContactLaw& law, double mass,
                                             double coordination, ForceUpdate update = ForceUpdate::exponential);

// The bound for a shear scene at its expected coordination.
[[nodiscard]] StabilityLimit stability_limit(const ShearScene& scene);

// Throws std::invalid_argument naming dt, the bound (both in T_n), the
// coordination and the opt-out when scene.dt >= the scene's dt_max.
void require_stable_time_step(const ShearScene& scene);

}  // namespace shearbench
