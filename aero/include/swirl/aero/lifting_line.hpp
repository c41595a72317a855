#pragma once
// Steady nonlinear lifting line (the numerical lifting line of Phillips & Snyder 2000).
//
// The wing's quarter-chord line is cut into the strips of its surface grid (wing.hpp): strip j
// carries a horseshoe vortex of circulation Gamma_j, a bound segment from A_j to B_j on the
// quarter-chord line and two legs from there to infinity along the freestream u_inf; with
// root: symmetry the mirror images (y -> -y, circulation sense reversed) are included. At the
// bound segment's midpoint P_j the velocity is
//   V_j = V_inf + sum_i v_ji Gamma_i,
//   v_ji = 1/(4 pi) [ u x r2 / (r2 (r2 - u.r2)) + (r1 + r2) (r1 x r2) / (r1 r2 (r1 r2 + r1.r2))
//                     - u x r1 / (r1 (r1 - u.r1)) ],   r1 = P_j - A_i, r2 = P_j - B_i
// (the bound segment's own term vanishes at its midpoint). Each strip's Kutta-Joukowski lift
// equals its sectional lift from the polar at the local angle of attack:
//   R_j = rho Gamma_j |V_j x dl_j| - 1/2 rho |V_j|^2 c_j |dl_j| cl(alpha_j) = 0,
//   alpha_j = atan2(V_j . n_j, V_j . a_j)
// with dl_j = B_j - A_j, a_j the chordwise unit vector (leading to trailing edge) and n_j the
// section normal. Solved by Newton's method with a finite-difference Jacobian and step halving;
// converged when max |R_j| <= tolerance * (1/2 rho |V_inf|^2 c_ref^2), else an error.
#include "swirl/aero/wing.hpp"

#include <functional>
#include <vector>

namespace swirl::aero {

struct LiftingLineOptions {
  Vec3 freestream = Vec3(1.0, 0.0, 0.0);  ///< m/s
  double density = 1.225;                 ///< kg/m^3
  double tolerance = 1e-10;
  int max_iterations = 50;
};

struct LiftingLineResult {
  std::vector<double> gamma;      ///< m^2/s, per strip (root to tip)
  std::vector<double> alpha;      ///< rad, effective angle of attack per strip
  std::vector<double> cl;         ///< sectional lift coefficient per strip
  std::vector<double> y;          ///< m, strip centres
  Vec3 force = Vec3::Zero();      ///< N, on the modelled half, rho Gamma V x dl summed
  double area = 0.0;              ///< m^2, planform area of the modelled half
  int iterations = 0;
};

/// cl(alpha) of a section (alpha in rad): a polar, or e.g. thin-airfoil theory 2 pi alpha.
using SectionLift = std::function<double(double alpha)>;

/// Solves the lifting line on the quarter-chord line of the wing's surface grid. Throws
/// std::runtime_error when Newton's method does not converge.
LiftingLineResult solve_lifting_line(const SurfaceGrid& grid, const SectionLift& cl,
                                     const LiftingLineOptions& options = {});

}  // namespace swirl::aero
