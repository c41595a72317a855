#pragma once
// Surface panels for thick wings: constant-strength source and doublet quadrilaterals with the
// Dirichlet (Morino) boundary condition (Katz & Plotkin, Low-Speed Aerodynamics, 2nd ed., §9.8,
// §10.4 and §12.4), in the conventions below.
//
// Body. The closed surface of a thick grid (wing.hpp, build_thick_surface): panel (k, j) of the
// grid, k = 0..2nc-1 around the section from the lower trailing edge, j = 0..ns-1 root to tip,
// with vertices (k, j), (k+1, j), (k+1, j+1), (k, j+1) on the upper surface (k >= nc) and the same
// cycle from (k+1, j) on the lower one, so that a lower panel's split into triangles along v1-v3
// is the mirror image in z = 0 of its upper partner's (a symmetric section stays symmetric when
// the structure warps the panels); a tip cap of nc panels between the tip
// section's lower and upper points (a triangle at the leading and trailing edges), and with
// root: free a root cap likewise. Every panel's vertices run right-handed about its outward
// normal n (into the fluid); n = unit((v3 - v1) x (v4 - v2)), area |(v3 - v1) x (v4 - v2)| / 2,
// collocation point the mean of the area-weighted centroids of the two splits into triangles,
// (v1, v2, v3) + (v1, v3, v4) and (v1, v2, v4) + (v2, v3, v4) (quad_centre_weights), diameter
// the largest distance between two vertices. With root: symmetry every panel has a mirror image
// in y = 0 (vertices reflected and reversed, the same strengths).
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
// own D is -1/2 there) gives a dense system for mu. A rigid body keeps its body-frame system's
// LU factorisation; a deforming one (PanelOptions::keep_factorisation) solves each new system by
// iterative refinement with the last factorisation kept (to a backward error of 1e-13) and
// factorises afresh when the matrix has moved too far from the kept one's or the refinement
// converges slowly or not at all.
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
//   * Far field: a panel farther than far_field_ratio times its diameter from P is a
//     point source sigma A and a point doublet mu A n at its collocation point (Katz & Plotkin
//     §10.4); far_field_ratio = 0 keeps the exact forms everywhere.
// Kutta condition: every strip sheds a wake doublet mu_w = mu_upper - mu_lower of its two
// trailing-edge panels (k = 2nc-1 and k = 0), normal up (from the lower to the upper side).
//
// Pressure. The tangential velocity relative to the surface, at each collocation point,
//   V_t = w_t + grad_s mu,   w = V_inf + u_ext - v_body (the onset flow relative to the panel),
// grad_s mu from the neighbouring panels: second-order three-point differences along the grid
// directions k and j (two-point one-sided differences at the trailing edge, whose neighbours lie
// across the wake, at the tip and at a free root; the mirror panel across y = 0 with root:
// symmetry), least
// squares over the neighbours on the caps. Unsteady Bernoulli (Katz & Plotkin eq. 13.28, the
// reference velocity being the panel's kinematic velocity V_inf - v_body):
//   p - p_inf = rho (|V_inf + u_ext - v_body|^2 / 2 - |V_t|^2 / 2 - d mu/dt),
// u_ext the state's external field (external.hpp; zero without one) at the panel: another
// component's flow is onset flow with its own total head, which a propeller raises in its
// slipstream by about 1/2 rho (|V_s|^2 - |V_inf|^2) (exact far behind an actuator disc; ahead of
// a propeller, where u_ext is potential, it overstates the head by as much),
// d mu/dt following the panel by second-order backward differences (first order on the first
// step, zero at the impulsive start); Cp = (p - p_inf) / (rho |V_inf|^2 / 2). Panel force
// F_k = -(p_k - p_inf) A_k n_k at its collocation point. The differences resolve the leading
// edge's suction peak with the chordwise panels, to first order: thin sections need fine
// meshes (NACA 0004, AR 8: the pressure lift exceeds rho U Gamma of the strip's circulation by
// 10 % at 8 panels per side, 4.7 % at 16, 1.5 % at 32; NACA 0012 by 5.8, 1.7 and 0.3 %).
//
// Wake (time marching; the schemes of uvlm.hpp otherwise). Each strip's trailing edge carries an
// implicit wake panel fixed to the body: from the trailing edge along the bisector of the two
// trailing-edge panels, of length |V_inf| dt / 4, with the Kutta strength mu_w = mu_upper -
// mu_lower, part of the linear system: its end line, the newest shed vortex, sits at the quarter
// point of the wake panel one step sheds, as in the lattice (Katz & Plotkin sec. 13.8: 0.2-0.3
// of the step's travel). Half the step's travel, the centroid of the shed vorticity (the choice
// until 2026-12), overstated the unsteady lift: NACA 0004, AR 20 midspan, plunge k = 0.5, 16
// cosine panels per side, +17 / +15 / +14 % from Theodorsen at dt = c/8, c/16, c/32 (U = 1),
// +12.8 % at 32 panels; at a quarter +7.4 / +8.6 % at 16 panels and c/8, c/16, +1.8 % at 32
// panels and c/8. Each step
// the implicit panel's end row is released into the free wake with the strength mu_w(t_n) it had
// (the shed vorticity is the line between the implicit panel and this row), a new end row is
// attached, and once the free rows exceed max(panel_rows, the rows that span near_wake_length,
// one reference chord by default) the oldest row turns into particles exactly as in the lattice
// (circulation conserved). Why a chord of panel wake: the Dirichlet condition at the sharp
// trailing edge is sensitive to the near wake, and a particle sheet close to it is a poor copy
// of the panel sheet (particles at strip centres, spaced a strip apart): with particles from
// 0.2 c behind the trailing edge the converged lift of an AR 8 NACA 0012 wing is 3 % below the
// steady solution, with a chord of panels 0.02 %. The free wake rows enter the Dirichlet condition through
// their doublet potential; the particles (and the line left where the last row was converted)
// through u_ext in the source strengths. Wake points see: the body's doublets as vortex rings
// and its sources (closed forms with the distances smoothed by the wake core within 0.3
// far_field_ratio diameters, 1.5 at the default, the three-point Gauss rule on each triangle out
// to far_field_ratio diameters, point sources beyond, summed by a treecode (source_tree.hpp);
// far_field_ratio = 0: the closed forms everywhere), the wake panels as vortex rings, and the particles, all with core sigma; the
// stretching term uses the full velocity gradient, analytic for every form (the closed forms'
// in triangle_influence).
// Surface protection: a particle whose step crosses a surface panel is reflected across the
// panel's plane (as in the lattice).
#include "swirl/aero/induced.hpp"
#include "swirl/aero/uvlm.hpp"
#include "swirl/aero/wing.hpp"

#include <Eigen/Dense>

#include <array>
#include <memory>
#include <mutex>
#include <span>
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
/// source_gradient not null: also adds the analytic gradient of source_velocity (as computed,
/// smoothing included), d u_i / d p_j into source_gradient[3 i + j]. The velocity is
/// u = 1/(4 pi) (sum_e m_e L_e + n Omega) (m_e the edge's outward in-plane normal,
/// L_e = ln((R_a + R_b + l)/(R_a + R_b - l))), so
///   grad L_e = 2 l / (S^2 - l^2) ((q_a - p)/R_a + (q_b - p)/R_b),  S = R_a + R_b,
/// and grad Omega is minus the Biot-Savart sum of the triangle's edges with circulation 4 pi
/// (the solid angle's gradient is a closed vortex line's velocity).
TriangleInfluence triangle_influence(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                     double smoothing = 0.0, double* source_gradient = nullptr);

/// The panels of a closed thick surface, built from a thick grid (build_thick_surface layout).
struct PanelMesh {
  int nc2 = 0;   ///< panels around the section, 2 * chordwise
  int ns = 0;    ///< strips
  bool symmetric = false;
  std::vector<std::array<int, 4>> vertices;  ///< grid node indices per panel
  int surface_count() const { return nc2 * ns; }  ///< panels (k, j), index k * ns + j
  int tip_cap_begin() const { return nc2 * ns; }  ///< then nc tip-cap panels, LE to TE
  int root_cap_begin() const { return nc2 * ns + nc2 / 2; }  ///< then nc root-cap panels (free)
  int size() const { return static_cast<int>(vertices.size()); }
  int index(int k, int j) const { return k * ns + j; }
};
PanelMesh panel_mesh(const SurfaceGrid& thick);

/// The weights w of a quadrilateral's collocation point sum w_i v_i (and of its velocity, the
/// same weights of the node velocities): the mean of the area-weighted centroids of its two
/// splits into triangles, along the diagonal v1-v3 and along v2-v4. For a planar panel both are
/// its centroid. A panel that the structure warps has no single centroid, and the one of a fixed
/// split would bias the collocation point's velocity by a twelfth of the nodes' bilinear mode
/// (v1 - v2 + v3 - v4). Measured on the seed wing (session 27): with one split, the same on both
/// surfaces, a reversed impulse was answered 2e-3 unlike the mirror image within 0.1 s; with the
/// lower surface's split swapped the hybrid flutter speed moved from 157.36 to 156.38 m/s. With
/// both splits together (and the mirror-image triangles, panel_mesh) the answer is the mirror image
/// to round-off, and the flutter speed 157.26 m/s.
std::array<double, 4> quad_centre_weights(const Vec3& v1, const Vec3& v2, const Vec3& v3, const Vec3& v4);

/// Panel geometry at given node positions.
struct PanelGeometry {
  std::vector<Vec3> centre, normal;
  std::vector<double> area, diameter;
  std::vector<std::array<double, 4>> centre_weights;  ///< quad_centre_weights of each panel
};
PanelGeometry panel_geometry(const PanelMesh& m, const std::vector<Vec3>& nodes);

/// The lattice's options (free stream, density, dt, wake rows and near-wake length, particles,
/// box, core, viscosity, capacity) and the panels' own.
struct PanelOptions : UvlmOptions {
  double far_field_ratio = 5.0;            ///< 0: exact panel forms everywhere
  double steady_wake_length = 0.0;         ///< m; 0: 100 reference chords
  /// A deforming body (nodes set from outside, or a motion that is not rigid in the mirror's
  /// sense) has a new doublet system every step and every coupling iteration. true: it is solved
  /// by iterative refinement with the state's kept factorisation (of the last system factorised;
  /// the body frame's at the start) until the residual's backward error is at most 1e-13, when
  /// the new matrix is close enough to the kept one that it must be regular (panels.cpp,
  /// solve_system); factorised afresh (and kept) when it is not, or when the refinement takes
  /// more than 4 corrections or fails in 8; false: every system is factorised (the reference).
  bool keep_factorisation = true;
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

/// Surface panels in time: the interface of UvlmModel over the same state type (UvlmState:
/// gamma holds the panels' doublet strengths mu, index PanelMesh::index and the caps after;
/// nodes the thick grid's nodes; wake_nodes row 0 the implicit panels' end row; loads per panel,
/// with panel_cp).
class PanelModel {
public:
  /// thick: a grid from build_thick_surface (or the same layout), in the body frame B.
  PanelModel(SurfaceGrid thick, PanelOptions options,
             std::shared_ptr<const InducedVelocity> evaluator = nullptr);

  const SurfaceGrid& grid() const { return grid_; }
  const PanelMesh& mesh() const { return mesh_; }
  const PanelGeometry& geometry() const { return geo_; }  ///< in B
  const PanelOptions& options() const { return opt_; }
  double core_radius() const { return sigma_; }
  /// free wake panel rows kept before the oldest turns into particles: panel_rows, or more to
  /// span near_wake_length
  int wake_panel_rows() const { return rows_; }
  double reference_area() const { return area_; }  ///< planform area of the modelled half, m^2
  double reference_chord() const { return cref_; }
  const InducedVelocity& evaluator() const { return *eval_; }

  /// Potential at points P per unit doublet (D) and source (S) strength of every body panel in
  /// the B-frame geometry, mirror images included; P on panel i's collocation point (self[p] =
  /// i) takes D_ii = -1/2 (the inside).
  void influence(const std::vector<Vec3>& points, Eigen::MatrixXd& D, Eigen::MatrixXd& S,
                 const std::vector<int>* self = nullptr) const;

  /// Steady flow in B with a frozen flat wake: one panel per strip from the trailing edge along
  /// V_inf.
  PanelSolution solve_steady() const;

  UvlmState start(const FrameMotion& m, double t0 = 0.0,
                  std::shared_ptr<const ExternalField> external = nullptr) const;
  void advance(UvlmState& s, const FrameMotion& m_next) const;
  /// Node positions and velocities (G) set from outside: the influence matrices are rebuilt.
  void advance(UvlmState& s, const std::vector<Vec3>& nodes_G, const std::vector<Vec3>& velocities_G) const;
  ConvectedWake convect_wake(const UvlmState& s) const;
  void advance(UvlmState& s, const FrameMotion& m_next, const ConvectedWake& wake) const;
  void advance(UvlmState& s, const std::vector<Vec3>& nodes_G, const std::vector<Vec3>& velocities_G,
               const ConvectedWake& wake) const;

  /// Per strip (root to tip; the caps' loads go to their strip), frame G.
  std::vector<StripLoad> strip_loads(const Loads& l) const;
  /// Total velocity at points in G (V_inf and everything induced, smoothed by the wake core),
  /// without the state's external field.
  std::vector<Vec3> velocity_at(const UvlmState& s, const std::vector<Vec3>& points_G) const;

  struct Pose;  // the geometry of one instant (internal)

private:
  struct System;
  Pose pose(const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel) const;
  // kept: a factorisation of an earlier system to solve this one with (solve_system); null: factorise
  void build_system(const Pose& p, System& sys, std::shared_ptr<const PanelFactor> kept = nullptr) const;
  Eigen::VectorXd solve_system(UvlmState& s, const System& sys, const Eigen::VectorXd& rhs) const;
  void solve(UvlmState& s, const Pose& p, const System& sys) const;
  // u_rot: everything induced at the centres (particles, the converted line, the external
  // field); u_ext: the external field's part, which joins Bernoulli's reference
  void loads(UvlmState& s, const Pose& p, const std::vector<Vec3>& u_rot, const std::vector<Vec3>& u_ext) const;
  void convect_free(UvlmState& s, const Pose& p, std::vector<Vec3>& old) const;
  void protect(UvlmState& s, const std::vector<Vec3>& old, const Pose& p_old, const Pose& p_new) const;
  void step_impl(UvlmState& s, const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel,
                 bool rigid, const ConvectedWake* cw) const;
  // more: other segments summed in the same evaluation (an external field's, segment_spans)
  std::vector<Vec3> induced_all(const UvlmState& s, const Pose& p, const std::vector<Vec3>& pts,
                                std::vector<double>* gradient, std::span<const SegmentSpan> more = {}) const;
  std::vector<Vec3> frame_nodes(const FrameMotion& m, std::vector<Vec3>& vel) const;
  bool mirror_compatible(const FrameMotion& m) const;
  void surface_gradient(const PanelGeometry& g, const std::vector<Vec3>& nodes, const Eigen::VectorXd& mu,
                        std::vector<Vec3>& out) const;

  SurfaceGrid grid_;
  PanelOptions opt_;
  std::shared_ptr<const InducedVelocity> eval_;
  PanelMesh mesh_;
  PanelGeometry geo_;
  double area_ = 0.0, cref_ = 1.0, sigma_ = 0.0, guard_ = 1e-6, implicit_length_ = 0.0;
  int rows_ = 1;
  struct Lazy;  // the B-frame system, built on first use (steady solutions do not need it)
  std::shared_ptr<Lazy> sys_B_;
  const System& system_B() const;
};

}  // namespace swirl::aero
