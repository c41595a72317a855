#pragma once
// Surface panels for thick wings: constant-strength source and doublet quadrilaterals with the
// Dirichlet (Morino) boundary condition (Katz & Plotkin, Low-Speed Aerodynamics, 2nd ed., §9.8,
// §10.4 and §12.4), in the conventions below.
//
// Body. The closed surface of a thick grid (wing.hpp, build_thick_surface): panel (k, j) of the
// grid, k = 0..2nc-1 around the section from the lower trailing edge, j = 0..ns-1 root to tip,
// with vertices (k, j), (k+1, j), (k+1, j+1), (k, j+1); a tip cap of nc panels between the tip
// section's lower and upper points (a triangle at the leading and trailing edges), and with
// root: free a root cap likewise. Every panel's vertices run right-handed about its outward
// normal n (into the fluid); n = unit((v3 - v1) x (v4 - v2)), area |(v3 - v1) x (v4 - v2)| / 2,
// collocation point the vertices' mean. With root: symmetry every panel has a mirror image in
// y = 0 (vertices reflected and reversed, the same strengths).
//
// Formulation. Total velocity V = V_inf + u_ext + grad phi, where u_ext is the velocity that the
// vortex particles induce (a rotational field, given from outside) and phi the perturbation
// potential of the body and of its doublet wake panels. Inside the body phi = 0. Green's identity
// then represents phi by a doublet sheet mu = phi (the potential just outside) and a source sheet
// sigma = d phi / dn = (v_body - V_inf - u_ext) . n (no flow through the moving surface):
//   phi(P) = sum_k mu_k D_k(P) + sum_k sigma_k S_k(P) + sum_w mu_w D_w(P),
//   D_k(P) = Omega_k(P) / (4 pi)       Omega: solid angle of the panel seen from P, positive on
//                                       the side n points to (the potential jumps by mu across
//                                       the panel along n);
//   S_k(P) = -1/(4 pi) int_k dS / |P - Q|.
// The Dirichlet condition phi = 0 at every collocation point just inside the body (the panel's
// own D is -1/2 there) gives a dense system for mu.
//   * Doublet panels: a quadrilateral is split into the triangles (v1, v2, v3) and (v1, v3, v4),
//     each with the exact solid angle of van Oosterom & Strackee (1983); neighbouring panels then
//     share their edges, so the surface is closed exactly (sum_k D_k = -1 inside). A constant
//     doublet panel induces the velocity of a vortex ring of circulation mu along its edges
//     v1 -> v4 -> v3 -> v2, left-handed about n (phi falls away from the sheet on both sides,
//     so the flow passes through the panel against n).
//   * Source panels: the same two triangles, each with the closed form (Newman 1986) of
//       int dS / r = sum_edges t_e ln((R_a + R_b + l_e)/(R_a + R_b - l_e)) - h Omega,
//     t_e the signed in-plane distance from P's foot to the edge (positive inside), h the height
//     of P along n, R_a, R_b the distances to the edge's ends; velocity
//       u = sigma/(4 pi) (sum_edges m_e ln((R_a + R_b + l_e)/(R_a + R_b - l_e)) + n Omega),
//     m_e the edge's outward in-plane normal.
//   * Far field: a panel farther than far_field_ratio times its largest diagonal from P is a
//     point source sigma A and a point doublet mu A n at its collocation point (Katz & Plotkin
//     §10.4); far_field_ratio = 0 keeps the exact forms everywhere.
// Kutta condition: every strip sheds a wake doublet mu_w = mu_upper - mu_lower of its two
// trailing-edge panels (k = 2nc-1 and k = 0), normal up (from the lower to the upper side).
//
// Pressure. The tangential velocity relative to the surface, at each collocation point,
//   V_t = (V_inf + u_ext - v_body)_t + grad_s mu,
// grad_s mu from the neighbouring panels: second-order three-point differences along the grid
// directions k and j (two-point one-sided differences at the trailing edge, whose neighbours lie
// across the wake, and at the tip; the mirror panel across y = 0 with root: symmetry), least
// squares over the neighbours on the caps. Steady Bernoulli, Cp = 1 - |V_t|^2 / |V_inf|^2;
// panel force F_k = -q Cp_k A_k n_k with q = rho |V_inf|^2 / 2, about its collocation point.
#include "swirl/aero/wing.hpp"

#include <Eigen/Dense>

#include <array>
#include <vector>

namespace swirl::aero {

/// Velocity potential and velocity that one planar triangle (a, b, c), right-handed about its
/// normal, induces at p: with unit source strength (pot = S, vel), and the solid angle Omega
/// (D = Omega / 4 pi). Zero for a degenerate triangle. smoothing > 0 bounds the edge logarithm
/// near the edges (distances R replaced by sqrt(R^2 + smoothing^2)) for points off the surface.
struct TriangleInfluence {
  double solid_angle = 0.0;      ///< Omega, sr
  double source_potential = 0.0; ///< S = -1/(4 pi) int dS/r, m
  Vec3 source_velocity = Vec3::Zero();  ///< 1/(4 pi) int (p - q)/|p - q|^3 dS
};
TriangleInfluence triangle_influence(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                     double smoothing = 0.0);

/// The panels of a closed thick surface, built from a thick grid (build_thick_surface layout).
struct PanelMesh {
  int nc2 = 0;   ///< panels around the section, 2 * chordwise
  int ns = 0;    ///< strips
  bool symmetric = false;
  std::vector<std::array<int, 4>> vertices;  ///< grid node indices per panel
  int surface_count() const { return nc2 * ns; }  ///< panels (k, j), index j * nc2 + k
  int tip_cap_begin() const { return nc2 * ns; }  ///< then nc tip-cap panels, LE to TE
  int root_cap_begin() const { return nc2 * ns + nc2 / 2; }  ///< then nc root-cap panels (free)
  int size() const { return static_cast<int>(vertices.size()); }
  int index(int k, int j) const { return j * nc2 + k; }
};
PanelMesh panel_mesh(const SurfaceGrid& thick);

/// Panel geometry at given node positions.
struct PanelGeometry {
  std::vector<Vec3> centre, normal;
  std::vector<double> area, diameter;
};
PanelGeometry panel_geometry(const PanelMesh& m, const std::vector<Vec3>& nodes);

struct PanelOptions {
  Vec3 freestream_G = Vec3(1.0, 0.0, 0.0);  ///< m/s
  double density = 1.225;                  ///< kg/m^3
  double far_field_ratio = 5.0;            ///< 0: exact panel forms everywhere
  double steady_wake_length = 0.0;         ///< m; 0: 100 reference chords
};

/// Steady solution: strengths, pressures and loads, frame G (the mirror image's loads are not
/// added).
struct PanelSolution {
  Eigen::VectorXd mu, sigma;          ///< per panel, m^2/s and m/s
  std::vector<double> wake_mu;        ///< per strip, m^2/s
  std::vector<double> cp;             ///< per panel
  std::vector<Vec3> surface_velocity; ///< tangential velocity relative to the surface, m/s
  std::vector<Vec3> panel_force;      ///< N
  Vec3 force = Vec3::Zero();          ///< N
  Vec3 moment0 = Vec3::Zero();        ///< N m about the origin of G
};

class PanelModel {
public:
  /// thick: a grid from build_thick_surface (or the same layout set from outside), frame G.
  PanelModel(SurfaceGrid thick, PanelOptions options);

  const SurfaceGrid& grid() const { return grid_; }
  const PanelMesh& mesh() const { return mesh_; }
  const PanelGeometry& geometry() const { return geo_; }
  double reference_area() const { return area_; }  ///< planform area of the modelled half, m^2
  double reference_chord() const { return cref_; }

  /// Potential at points P per unit doublet (D) and source (S) strength of every body panel,
  /// mirror images included; P on panel i's collocation point takes D_ii = -1/2 (the inside).
  void influence(const std::vector<Vec3>& points, Eigen::MatrixXd& D, Eigen::MatrixXd& S,
                 const std::vector<int>* self = nullptr) const;

  /// Steady flow with a frozen flat wake: one panel per strip from the trailing edge along V_inf.
  PanelSolution solve_steady() const;

private:
  void pressures(PanelSolution& s, const std::vector<Vec3>& onset) const;

  SurfaceGrid grid_;
  PanelOptions opt_;
  PanelMesh mesh_;
  PanelGeometry geo_;
  double area_ = 0.0, cref_ = 1.0;
};

}  // namespace swirl::aero
