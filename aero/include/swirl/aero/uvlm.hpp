#pragma once
// Unsteady vortex lattice (Katz & Plotkin, Low-Speed Aerodynamics, ch. 12-13) on the mean surface
// of a lifting surface, with a wake of trailing-edge panel rows that turn into vortex particles.
//
// Lattice. Panel (i, j) of the mean-surface grid (wing.hpp) carries a vortex ring of circulation
// Gamma_ij (m^2/s) whose leading segment lies at the panel's quarter chord and whose trailing
// segment lies at the next panel's quarter chord. The last row's trailing segment, where the newest
// wake row starts, lies a quarter of one step's travel, |V_inf| dt / 4, behind the trailing edge
// along the last panel (Katz & Plotkin sec. 13.8: 0.2-0.3 of it): the newest shed vortex is then
// at the quarter point of its wake panel, as every bound vortex is on its panel. A quarter panel
// instead (the choice until 2026-12) is right only when U dt equals the last panel's length; at a
// fixed mesh the loads then drift with dt (A5's wing, plunge k = 0.5, 8 uniform chordwise panels:
// amplitude -11 / +4 / +11 % from Theodorsen at dt = 2 / 1 / 0.5 x c/(8U)) and with cosine spacing,
// whose trailing-edge panel is short, fall far below Theodorsen (a 2D model of the same scheme:
// 0.61 of it at 8 panels and dt = c/(4U)). With |V_inf| = 0 the quarter panel remains. Lifting
// lines keep their trailing segment a quarter chord behind the trailing edge. The collocation point is at the panel's three-quarter chord, mid-span; the normal is
// the cross product of the panel diagonals (pointing to the upper side, +z for a flat wing).
// Neumann condition at each collocation point C_i with normal n_i:
//   sum_j A_ij Gamma_j = -(V_inf - v_body(C_i) + u_wake(C_i)) . n_i,
// A_ij = n_i . (velocity at C_i of ring j with unit circulation and, with root: symmetry, of its
// mirror image). A is built once and LU-factorised (partial pivoting); it is reused as long as the
// surface moves rigidly in a way that keeps the mirror plane (any rigid motion with root: free).
//
// Kutta condition and wake. Each step the trailing-edge ring's circulation of the previous step is
// shed into a new wake panel row attached to the trailing-edge segment (explicit Katz & Plotkin
// shedding: the newest wake row carries Gamma_TE(t - dt), so the trailing-edge segment carries the
// newly shed vorticity Gamma_TE(t) - Gamma_TE(t - dt)). Once the rows exceed
// max(panel_rows, the rows of |V_inf| dt that span near_wake_length, one reference chord by
// default; wake_panel_rows(); with no free stream, a body moving in still air, panel_rows) the
// oldest row is converted into particles (particles.hpp), one per strip at the ring's centroid
// carrying the row's back-edge line and half of each interior side line, and one at the tip (and,
// with root: free, the root) side-line midpoint carrying that trailing line: alpha = sum
// Gamma_net l, so the total vector circulation of the lattice is conserved exactly; the remaining
// last panel row's back edge carries Gamma_last - Gamma_converted. Why a chord of panel wake (as
// the surface panels'): particles right behind the trailing edge copy the shed sheet poorly (one
// per strip, spaced a strip apart, within a core or two of the last collocation points), and how
// poorly depends on the step. Harmonic plunge at k = 0.3 of a flat wing of semi-span 4.56 c with
// its mirror image, 24 x 12 cosine panels, core 0.19 c (the seed example's lattice in chords),
// midspan lift against Theodorsen: with one row, |L| 0.974 / 0.997 / 1.025 and phase +1.4 / +2.1 /
// +3.6 deg at dt = 0.13 / 0.065 / 0.0325 c/U; with a chord of rows 0.990 / 0.998 and +2.08 / +2.09
// deg, and the panel wake without particles 1.001 and +2.04 deg at 0.065 c/U.
// (tests/test_vlm.cpp, "A5 with the particle wake", holds the chord of rows to this.)
//
// Wake kinematics, each step (stated schemes):
//  * convection of wake nodes and particles by the total local velocity V_inf + u (all sources)
//    with second-order Adams-Bashforth, x_{n+1} = x_n + dt (3/2 u_n - 1/2 u_{n-1}) (Euler on the
//    first step of each node or particle);
//  * vortex stretching, transpose scheme d alpha/dt = (grad u)^T alpha (conserves sum alpha);
//    grad u analytic for particles and segments alike (induced.hpp);
//    integrated with the same AB2;
//  * viscous diffusion by core spreading: d(sigma^2)/dt = 2 nu (exact for a Gaussian core);
//  * regularisation: particles with the Winckelmans-Leonard high-order algebraic kernel, core
//    sigma = wake core radius; lattice segments seen from wake points use the smoothing eps = sigma,
//    seen from the surface a guard eps = 1e-6 c_ref (induced.hpp);
//  * deletion: particles farther than box_length downstream (along V_inf) of the surface's most
//    downstream point are removed;
//  * surface protection: a particle whose step takes it through a surface panel (its signed
//    distance to the panel plane changes sign between t_n and t_n+1 while its foot lies inside the
//    panel) is reflected back across the panel's plane;
//  * blow-up: after each convection every particle must be finite (else NonFiniteError) and
//    stretched at most max_stretch times its strength at creation (ParticleSet::stretch; else
//    BlowUpError, errors.hpp, naming the most stretched particle).
//
// Loads (Kutta-Joukowski with the unsteady term). On every bound lattice line l (except the
// trailing-edge line, which is free vorticity) with net circulation Gamma_l:
//   F_l = rho Gamma_l (V_inf + u(x_l) - v_body(x_l)) x l     at the line midpoint x_l,
// u from all lattice lines, wake and particles; and on every panel
//   F_ij = rho (dGamma_ij/dt) A_ij n_ij                      at the panel centroid,
// dGamma/dt by second-order backward differences (first order on the first step, zero at the
// impulsive start). Side-line forces are shared half and half between the two adjacent panels.
//
// Lifting lines (UvlmOptions::polar set; the grid has one chordwise panel). Each strip is one
// ring of the lattice above (bound segment at the quarter chord, trailing segment a quarter chord
// behind the trailing edge, then the same wake), but the circulation comes from the sectional
// polar instead of the Neumann condition. At the bound segment's midpoint P_j, moving with v_b,
//   W = V_inf - v_b + u(P_j)   (u: every other ring, the wake, particles, the external field;
//                               the own bound segment induces nothing on its own line),
// W_s its part normal to the bound segment, alpha_j = atan2(W_s.n_j, W_s.a_j) with a_j the
// strip's chord direction (leading to trailing edge) and n_j = a_j x e_span, and
//   Gamma_j = 1/2 |W_s| c_j cl(alpha_j, Re_j),  Re_j = rho |W_s| c_j / 1.81e-5,
// solved by Newton's method with the analytic Jacobian and step halving (the lifting-line rotor's
// solver, wake_detail.hpp), converged to 1e-7 of max(|Gamma|, 1e-3 |V_inf| c_ref), else a
// ConvergenceError naming the step (beyond stall the solution need not be unique). Loads: quasi-steady from the polar at W_s (no added-mass term), per strip
// f = 1/2 rho |W_s|^2 c (cl L + cd D) |dl| at P_j, D = W_s/|W_s|, L = D x e_span, and the
// quarter-chord moment 1/2 rho |W_s|^2 c^2 cm |dl| about e_span (positive nose up).
#include "swirl/aero/errors.hpp"
#include "swirl/aero/external.hpp"
#include "swirl/aero/induced.hpp"
#include "swirl/aero/particles.hpp"
#include "swirl/aero/polar.hpp"
#include "swirl/aero/wing.hpp"

#include <Eigen/Dense>

#include <memory>
#include <stdexcept>
#include <vector>

namespace swirl::aero {

/// Pose and rates of the body frame B in the global frame G at one instant:
/// x_G = R_GB x_B + p_GB, v_G = v_GB + w_GB x (R_GB x_B).
struct FrameMotion {
  Eigen::Matrix3d R_GB = Eigen::Matrix3d::Identity();
  Vec3 p_GB = Vec3::Zero();  ///< origin of B in G, m
  Vec3 w_GB = Vec3::Zero();  ///< angular velocity of B in G, expressed in G, rad/s
  Vec3 v_GB = Vec3::Zero();  ///< velocity of B's origin, m/s
};

/// Harmonic pitch theta = A sin(2 pi f t + phi) nose up about the line x = axis_x, z = 0 (B),
/// parallel to y, and plunge h = H sin(2 pi f_h t + phi_h) along +z.
struct PrescribedMotion {
  double pitch_amplitude_rad = 0.0, pitch_frequency_hz = 0.0, pitch_phase_rad = 0.0;
  double axis_x = 0.0;  ///< m, in B
  double plunge_amplitude_m = 0.0, plunge_frequency_hz = 0.0, plunge_phase_rad = 0.0;
  FrameMotion at(double t) const;
};

struct UvlmOptions {
  Vec3 freestream_G = Vec3(1.0, 0.0, 0.0);  ///< m/s
  double density = 1.225;                  ///< kg/m^3
  double dt = 0.01;                        ///< s
  int panel_rows = 1;                      ///< wake panel rows before particles (at least)
  double near_wake_length = 0.0;           ///< m of panel wake before particles; 0: one reference chord
  bool particles = true;                   ///< false: the panel wake grows without end
  double box_length = 10.0;                ///< m downstream of the surface
  double core_radius = 0.0;                ///< m; 0: max(|V_inf| dt, leading-edge length / ns)
  double kinematic_viscosity = 1.5e-5;     ///< m^2/s
  /// a particle stretched to more than this many times its strength at creation stops the run
  /// with BlowUpError (errors.hpp); 0: no limit
  double max_stretch = kDefaultMaxStretch;
  std::size_t particle_capacity = 100000;
  /// lifting lines: the sectional polar (one chordwise panel); null: the vortex lattice
  std::shared_ptr<const Polar> polar;
};

/// Loads on the modelled surface (the mirror image's loads are not added), frame G.
struct Loads {
  std::vector<Vec3> panel_force;    ///< N, per panel (i*ns + j)
  std::vector<Vec3> panel_moment0;  ///< N m, per panel, about the origin of G
  std::vector<double> panel_cp;     ///< pressure coefficient per panel (surface panels only)
  Vec3 force = Vec3::Zero();
  Vec3 moment0 = Vec3::Zero();
  Vec3 moment_about(const Vec3& p_G) const { return moment0 - p_G.cross(force); }
};

/// Everything that changes in time; a copy is a checkpoint.
struct PanelFactor;  // panels.cpp: the LU factorisation of a surface-panel system

struct UvlmState {
  double t = 0.0;
  long step = 0;
  std::vector<Vec3> nodes, node_velocity;  ///< surface grid nodes in G, m and m/s
  Eigen::VectorXd gamma, gamma_prev, gamma_prev2;  ///< ring circulations, i*ns + j
  Eigen::VectorXd source;                  ///< surface panels only: source strengths sigma, m/s
  int gamma_history = 0;                   ///< how many of gamma_prev, gamma_prev2 are valid
  int wake_rows = 0;                       ///< panel rows in the wake
  std::vector<Vec3> wake_nodes;            ///< (wake_rows+1)*(ns+1), row 0 at the trailing-edge line (the lattice: |V_inf| dt / 4 behind the edge)
  std::vector<Vec3> wake_u_prev;           ///< AB2 history per wake node
  std::vector<char> wake_has_prev;
  std::vector<double> wake_gamma;          ///< wake_rows*ns
  std::vector<double> gamma_converted;     ///< ns: circulation of the last row turned into particles
  ParticleSet particles;
  Loads loads;
  long particles_created = 0, particles_deleted = 0, particles_reflected = 0;
  /// Other components' vorticity (external.hpp), frozen over a step and set by the caller: added
  /// at the collocation points, load points, wake nodes and particles; null: none.
  std::shared_ptr<const ExternalField> external;
  /// Surface panels on a deforming body only: the factorisation of the last system factorised,
  /// kept to solve the next systems by iterative refinement (panels.hpp); null: none yet.
  std::shared_ptr<const PanelFactor> panel_factor;
  /// surface panels on a deforming body: systems factorised since the start (not the body frame's
  /// own; a coupled run carries the count and the factorisation across its sub-iterations)
  long panel_factorisations = 0;
};

/// The wake and particles advanced from t_n to t_n+1 by the velocities at t_n: the costly part
/// of a step, which depends on the state at t_n alone, so the sub-iterations of a coupled step
/// compute it once (UvlmModel::convect_wake) and reuse it. Surface protection is applied per
/// sub-iteration, since it depends on where the surface goes.
struct ConvectedWake {
  long step = -1;
  double t = 0.0;
  std::vector<Vec3> wake_nodes, wake_u_prev;
  std::vector<char> wake_has_prev;
  ParticleSet particles;
  std::vector<Vec3> old_positions;  ///< particles at t_n, for the surface protection
};

/// Steady solution with a frozen straight wake (one long row along V_inf carrying Gamma_TE).
struct SteadySolution {
  Eigen::VectorXd gamma;
  Loads loads;
};

/// Sectional loads of one strip, frame G; per unit span of the strip's width in y (body frame).
struct StripLoad {
  double y = 0.0;          ///< m, strip centre in B
  double width = 0.0;      ///< m
  double chord = 0.0;      ///< m
  Vec3 force_per_span = Vec3::Zero();   ///< N/m
  Vec3 moment0_per_span = Vec3::Zero(); ///< N m/m about the origin of G
};

class UvlmModel {
public:
  UvlmModel(SurfaceGrid grid_B, UvlmOptions options,
            std::shared_ptr<const InducedVelocity> evaluator = nullptr);

  const SurfaceGrid& grid() const { return grid_; }
  const UvlmOptions& options() const { return opt_; }
  double core_radius() const { return sigma_; }
  double reference_area() const { return area_; }  ///< planform area of the modelled half, m^2
  double reference_chord() const { return cref_; }
  /// wake panel rows kept before the oldest turns into particles: panel_rows, or more to span
  /// near_wake_length at the free stream's speed
  int wake_panel_rows() const { return rows_; }

  /// Impulsive start at time t0 in pose m: no wake yet, circulation solved (in the external
  /// field, when given, which the state keeps).
  UvlmState start(const FrameMotion& m, double t0 = 0.0,
                  std::shared_ptr<const ExternalField> external = nullptr) const;
  /// One step of dt to the pose m_next (rigid motion of the model's grid).
  void advance(UvlmState& s, const FrameMotion& m_next) const;
  /// One step of dt with node positions and velocities (G) set from outside (a deforming or
  /// externally driven surface): the influence matrix is rebuilt and factorised for this step.
  void advance(UvlmState& s, const std::vector<Vec3>& nodes_G,
               const std::vector<Vec3>& velocities_G) const;

  /// The convected wake of the step that starts from s (see ConvectedWake).
  ConvectedWake convect_wake(const UvlmState& s) const;
  /// As advance(s, m_next), with the step's wake convected beforehand (convect_wake).
  void advance(UvlmState& s, const FrameMotion& m_next, const ConvectedWake& wake) const;
  /// As advance(s, nodes, velocities), with the step's wake convected beforehand; equal to it
  /// bit for bit.
  void advance(UvlmState& s, const std::vector<Vec3>& nodes_G, const std::vector<Vec3>& velocities_G,
               const ConvectedWake& wake) const;

  /// (the vortex lattice only; throws std::logic_error for lifting lines)
  SteadySolution solve_steady(const FrameMotion& m = FrameMotion{}) const;

  std::vector<StripLoad> strip_loads(const Loads& l) const;

  /// Total velocity (V_inf + induced by lattice, wake and particles) at points in G, as seen by
  /// the wake (smoothed lattice lines); without the state's external field.
  std::vector<Vec3> velocity_at(const UvlmState& s, const std::vector<Vec3>& points_G) const;

private:
  struct Kin;
  Kin kinematics(const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel) const;
  Eigen::MatrixXd influence(const Kin& k) const;
  void place(UvlmState& s, const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel) const;
  void step_impl(UvlmState& s, const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel,
                 const Eigen::PartialPivLU<Eigen::MatrixXd>* lu, const ConvectedWake* cw) const;
  void solve(UvlmState& s, const Kin& k, const Eigen::PartialPivLU<Eigen::MatrixXd>& lu) const;
  void solve_lines(UvlmState& s, const Kin& k) const;
  void compute_loads(UvlmState& s, const Kin& k, double dt_for_rate) const;
  void convect(UvlmState& s, const Kin& k_old, const Kin& k_new) const;
  void convect_free(UvlmState& s, const Kin& k_old, std::vector<Vec3>& old) const;
  void protect(UvlmState& s, const std::vector<Vec3>& old, const Kin& k_old, const Kin& k_new) const;
  void convert_last_row(UvlmState& s) const;
  bool mirror_compatible(const FrameMotion& m) const;
  std::vector<Vec3> frame_nodes(const FrameMotion& m, std::vector<Vec3>& vel) const;

  SurfaceGrid grid_;
  UvlmOptions opt_;
  std::shared_ptr<const InducedVelocity> eval_;

public:
  /// the induced-velocity evaluator the model sums with
  const InducedVelocity& evaluator() const { return *eval_; }
  double sigma_ = 0.0, area_ = 0.0, cref_ = 1.0, guard_ = 1e-6;
  int rows_ = 1;
  double shed_ = 0.0;  ///< m behind the trailing edge: the lattice's trailing-edge line (0: a quarter panel)
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_B_;
};

/// Particles on their own (no surface): one AB2 step of convection, transpose stretching and core
/// spreading, as in the wake. Used by the vortex-ring test.
struct ParticleStep {
  double dt = 0.0;
  double kinematic_viscosity = 0.0;
  Vec3 freestream = Vec3::Zero();
  bool mirror_y = false;
  double max_stretch = kDefaultMaxStretch;  ///< as UvlmOptions::max_stretch
};
void advance_particles(ParticleSet& p, const InducedVelocity& ev, const ParticleStep& o);

}  // namespace swirl::aero
