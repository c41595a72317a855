#pragma once
// Blade-element rotor with Pitt-Peters three-state dynamic inflow (the propeller of the
// `hybrid` interaction mode), a steady blade-element-momentum (BEM) solver, and collective trim.
//
// Frames. Hub frame H: x_H along the shaft, pointing downstream (nominally global +x), y_H and z_H
// in the rotor plane (nominally global y and z). R_GH holds the hub axes in global coordinates
// (columns). Thrust acts along -x_H. A blade's geometric azimuth theta is measured about +x_H
// from +y_H toward +z_H; its element at radius r sits at p = r e_r, e_r = (0, cos th, sin th),
// e_th = (0, -sin th, cos th). Rotation sense s: clockwise seen from the front (looking
// downstream, along +x) = angular velocity along +x, s = +1; counterclockwise = along -x, s = -1.
// Blade k (0..N-1) is at theta_k = theta_0 + s 2 pi k / N, and d(theta_0)/dt = s Omega.
//
// Element kinematics (hub frame). Air velocity relative to the hub V_a = R_GH^T V_inf - v_hub;
// pylon angular velocity w (without the spin); induced velocity v_i along +x_H:
//   U_P = V_a.x_H - (w x p).x_H + v_i          (axial, through the disc, + downstream)
//   U_T = Omega r - s (V_a - w x p).e_th       (tangential, against the blade's motion; less the
//                                                swirl u_t, see losses and swirl below)
//   phi = atan2(U_P, U_T), alpha = beta - phi, W^2 = U_P^2 + U_T^2 (radial flow neglected)
//   beta = collective + twist(r/R) - twist(0.75)
//   dL = 1/2 rho W^2 c cl(alpha, Re), dD = 1/2 rho W^2 c cd, Re = rho W c / 1.81e-5
//   dT = dL cos(phi) - dD sin(phi)   (along -x_H),  dF = dL sin(phi) + dD cos(phi)   (along -s e_th)
// Hub loads (about the hub centre, hub frame): f = sum (-dT x_H - s dF e_th) dr, m = sum p x f dr;
//   thrust T = sum dT dr, torque Q = sum r dF dr (> 0: absorbs shaft power; < 0: the air drives the
//   rotor), power P = Q Omega, m.x_H = -s Q, M_y = -sum r dT sin th dr, M_z = sum r dT cos th dr.
//
// Pitt-Peters (Pitt & Peters 1981; Peters & HaQuang 1988), non-dimensional by Omega R and
// tau = Omega t; inflow v_i(r, th) = Omega R [l0 + (r/R)(ls sin th + lc cos th)] (so lc is the
// gradient along y_H and ls along z_H); state lambda = (l0, ls, lc):
//   M dlambda/dtau + L^-1 lambda = C,  C = (C_T, C_s, C_c)
//   C_T = T / (rho A (Omega R)^2),  C_s = -M_y / (rho A (Omega R)^2 R),  C_c = M_z / (rho A (Omega R)^2 R),
//   A = pi R^2 (aerodynamic loads only; the forcing of each shape is the load's projection on it)
//   M = diag(8/(3 pi), 16/(45 pi), 16/(45 pi))
//   mu_z = V_a.x_H / (Omega R), mu = |V_a in the disc plane| / (Omega R), lam = mu_z + k l0,
//   V_T = sqrt(mu^2 + lam^2), V = (mu^2 + lam (lam + k l0)) / V_T, k = <1/F> (1 without tip
//   loss; see losses below),
//   wake skew chi = atan2(mu, |lam|), X = tan(chi / 2);
//   in wind axes (l0, l_perp, l_par), l_par along the in-plane air velocity (its downstream side):
//     L = Lt diag(V_T, V, V)^-1,  Lt = [ 1/2          0                 15 pi X / 64       ]
//                                      [ 0            4 / (1 + cos chi) 0                  ]
//                                      [ 15 pi X / 64 0                 4 cos chi/(1+cos chi)]
//   rotated into the hub components (ls, lc) by the in-plane wind direction.
//   Steady state: 2 V_T l0 = C_T (momentum theory). Small perturbations of l0 in axial flight
//   relax with the time constant t = M_11 / (Omega (2 V - dC_T/dl0)) (s), the blade loads' own
//   feedback dC_T/dl0 < 0 included; without it t = (4 / (3 pi)) R / (Omega R V).
// Losses and swirl (RotorSpec::tip_loss and swirl, both on by default). The Pitt-Peters inflow is the disc's mean
// momentum; each element then sees v = v_i / F, Prandtl's tip and hub loss F at its own flow angle
// (the BEM's F below), and the swirl u_t = N dF / (4 pi r rho F |U_P|) of the angular momentum its
// torque puts into the annulus, U_T = Omega r - u_t - s (V_a - w x p).e_th. With v = v_0 / F the
// annulus momentum of the BEM, 4 pi r rho F U_P v dr with U_P = V + v_0 / F, is
// 4 pi r rho v_0 (V + v_0 / F) dr: summed over the disc A = pi R^2 of the Pitt-Peters forcing (the
// hub's disc, without blades, taken at F = 1, as the lossless model takes the whole disc) it is
// 2 rho A v_0 (V + <1/F> v_0). So the mass flow is the disc's mean through-flow, and the state's
// V_T takes lam = mu_z + <1/F> l0, with <1/F> (RotorLoads::mean_inverse_loss) from the same
// loads evaluation (the steady state is C_T = 2 l0 V_T with that V_T; d<1/F>/dl0 is left out of
// V). In cruise v_0 << V and <1/F> changes the seed propeller's thrust by 0.1 %; in hover, where
// U_P = v, taking V_T from l0 alone had overstated v_0 by about sqrt(<1/F>) (<1/F> = 1.2 for A8's
// rotor) and settled at 0.896 of the BEM thrust (now 0.99). The cyclic states are divided by
// the same F at the elements; their mass flow V takes the same <1/F>. The torque stays 13-16 %
// below BEM's in hover (test_rotor, README).
// The swirl's 1/U_P is that of the annulus' mass flow, 1/|U_P|, smoothed as
// 1 / sqrt(U_P^2 + (0.02 Omega R)^2) (the first steps of a hover, the windmill brake): no pole
// where the flow through the disc stops, the same swirl for either direction of that flow.
// Both come from a damped Newton iteration per element, started from the element's last solution
// (RotorState::loss_guess), then relaxed fixed-point steps if Newton stalls, converged to
// 1e-10 Omega R, else a ConvergenceError naming the radius, azimuth and U_P. Why: without them the blade elements give the seed propeller at
// 133 m/s 25-31 % more thrust than the BEM with losses and swirl, and than the lifting lines in
// their particle wake (A9); with them 1-2 % from the BEM and 3-4 % from the lifting lines.
// Integration: classical fourth-order Runge-Kutta on (lambda, theta_0) over each step, with the
// inputs held over the step (loads re-evaluated at each stage).
#include "swirl/aero/errors.hpp"
#include "swirl/aero/polar.hpp"

#include <Eigen/Dense>

#include <functional>
#include <memory>
#include <vector>

namespace swirl::aero {

/// Dynamic viscosity of air for the Reynolds number of polar blocks, Pa s.
inline constexpr double air_dynamic_viscosity = 1.81e-5;

enum class RotationSense { counterclockwise, clockwise };  ///< seen from the front (along +x)

struct RotorSpec {
  int blades = 0;
  double radius = 0;       ///< m
  double hub_radius = 0;   ///< m, where the blades start
  std::vector<double> chord_r_over_R, chord_m;     ///< table: r/R, chord (m); linear between
  std::vector<double> twist_r_over_R, twist_rad;   ///< table: r/R, twist (rad); linear between
  RotationSense rotation = RotationSense::counterclockwise;
  int radial_elements = 24;  ///< uniform annuli between hub_radius and radius, loads at midpoints
  /// Prandtl's tip and hub loss on the Pitt-Peters inflow, v = v_i / F (see the header)
  bool tip_loss = true;
  /// the wake's swirl from each element's torque by local angular momentum (see the header)
  bool swirl = true;
};

/// VALIDATION.md A8's hover rotor: two untwisted blades of the Caradonna-Tung size (R 1.143 m,
/// constant chord 0.1905 m, root cut-out at 0.2 R), counterclockwise, `radial` strips.
RotorSpec a8_hover_rotor_spec(int radial = 16);

/// Immutable rotor model: geometry on the radial elements and the polar.
class Rotor {
public:
  /// Checks the spec (throws std::invalid_argument naming the bad field).
  Rotor(RotorSpec spec, std::shared_ptr<const Polar> polar);

  int blades() const { return spec_.blades; }
  double radius() const { return spec_.radius; }
  double hub_radius() const { return spec_.hub_radius; }
  double disc_area() const;                 ///< pi R^2
  int sense() const { return sense_; }      ///< s: +1 clockwise (along +x), -1 counterclockwise
  const RotorSpec& spec() const { return spec_; }
  const Polar& polar() const { return *polar_; }

  /// Element arrays (size radial_elements): radius (m), width (m), chord (m), twist - twist(0.75) (rad).
  const std::vector<double>& r() const { return r_; }
  const std::vector<double>& dr() const { return dr_; }
  const std::vector<double>& chord() const { return c_; }
  const std::vector<double>& twist_rel() const { return tw_; }
  /// The same at the element edges (radial_elements + 1 nodes, hub_radius to radius).
  const std::vector<double>& node_r() const { return node_r_; }
  const std::vector<double>& node_chord() const { return node_c_; }
  const std::vector<double>& node_twist_rel() const { return node_tw_; }
  /// Blade pitch at element i: collective (at 0.75 R) + twist(r/R) - twist(0.75).
  double pitch(std::size_t i, double collective) const { return collective + tw_[i]; }

private:
  RotorSpec spec_;
  std::shared_ptr<const Polar> polar_;
  int sense_ = -1;
  std::vector<double> r_, dr_, c_, tw_, node_r_, node_c_, node_tw_;
};

/// What drives the rotor during one step (held constant over the step).
struct RotorInputs {
  Eigen::Vector3d freestream_G = Eigen::Vector3d::Zero();      ///< air velocity, m/s, global
  Eigen::Matrix3d R_GH = Eigen::Matrix3d::Identity();          ///< hub axes in global (columns)
  Eigen::Vector3d hub_velocity_H = Eigen::Vector3d::Zero();    ///< m/s, hub frame
  Eigen::Vector3d hub_angular_velocity_H = Eigen::Vector3d::Zero();  ///< rad/s, pylon (no spin)
  double omega = 0;        ///< rotor speed, rad/s (> 0; the sense is the rotor's)
  double density = 1.225;  ///< kg/m^3
  double collective = 0;   ///< rad, blade pitch at 0.75 R
};

/// Copyable state: a copy is a checkpoint.
struct RotorState {
  Eigen::Vector3d lambda = Eigen::Vector3d::Zero();  ///< (l0, ls, lc), per Omega R
  double azimuth = 0;  ///< theta_0, rad, blade 0 from +y_H toward +z_H
  double time = 0;     ///< s
  /// Per sampled element, 7 values of the last loss-and-swirl solve (F, u_t, its 2 x 2 Jacobian,
  /// whether set): where the next one starts. The loads agree with a cold start within that
  /// iteration's tolerance (1e-10 Omega R). Written by calc_rotor_loads through a const state:
  /// one state must not be evaluated from two threads at once.
  mutable std::vector<double> loss_guess;
};

/// How the blade loads are sampled.
enum class BladeSampling {
  actual_azimuth,     ///< each blade at its own azimuth (periodic loads, blade passage)
  revolution_average  ///< each element averaged over `azimuths` equally spaced azimuths
};

struct BladeLoads {
  double azimuth = 0;            ///< rad (geometric; 0 in revolution_average)
  std::vector<double> alpha;     ///< rad, per element
  std::vector<double> dT_dr;     ///< N/m, along -x_H
  std::vector<double> dF_dr;     ///< N/m, tangential, against the rotation
};

struct RotorLoads {
  double thrust = 0;   ///< N, along -x_H
  double torque = 0;   ///< N m, > 0 absorbs power
  double power = 0;    ///< W, torque * omega
  Eigen::Vector3d force_H = Eigen::Vector3d::Zero();   ///< on the hub, hub frame: (-T, F_y, F_z)
  Eigen::Vector3d moment_H = Eigen::Vector3d::Zero();  ///< about the hub centre: (-s Q, M_y, M_z)
  Eigen::Vector3d force_G = Eigen::Vector3d::Zero(), moment_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d forcing = Eigen::Vector3d::Zero();   ///< Pitt-Peters (C_T, C_s, C_c)
  /// <1/F>: the mean of 1/F over the disc pi R^2 (area-weighted: r dr over the sampled elements,
  /// Prandtl's F at each element's flow angle; the hub's disc, without blades, at F = 1); 1 without
  /// tip loss. It sets the Pitt-Peters mass flow (see the header).
  double mean_inverse_loss = 1.0;
  std::vector<BladeLoads> blades;  ///< actual_azimuth: one per blade; average: one mean blade
};

struct RotorOptions {
  BladeSampling sampling = BladeSampling::actual_azimuth;
  int azimuths = 36;  ///< per revolution, for revolution_average
};

/// Prandtl's loss F = F_tip F_hub at radius r and flow angle phi (the form below, shared by the
/// BEM and the Pitt-Peters elements), with |sin phi| at least 1e-9 and F at least 1e-3 (no hub
/// loss when r_hub = 0; tip, hub false: that factor is 1).
double prandtl_loss(int blades, double r, double R, double r_hub, double phi, bool tip = true, bool hub = true);

/// Blade-element loads for the state's inflow and azimuth.
RotorLoads calc_rotor_loads(const Rotor& rotor, const RotorState& state, const RotorInputs& in,
                            const RotorOptions& opt = {});

struct PittPeters {
  Eigen::Matrix3d M, L_inv;  ///< hub components (l0, ls, lc)
  double V_T = 0, V = 0, chi = 0;
};
/// The matrices at the state's inflow (mu_z, in-plane mu and its direction from the inputs);
/// mean_inverse_loss is the loads' <1/F> (RotorLoads::mean_inverse_loss; 1 without tip loss).
PittPeters calc_pitt_peters(const Rotor& rotor, const RotorState& state, const RotorInputs& in,
                            double mean_inverse_loss);

/// dlambda/dt (1/s) = Omega M^-1 (C - L^-1 lambda).
Eigen::Vector3d calc_inflow_rate(const Rotor& rotor, const RotorState& state, const RotorInputs& in,
                                 const RotorOptions& opt = {});

/// Advances (lambda, azimuth, time) by dt with RK4; returns the loads at the end of the step.
RotorLoads step_rotor(const Rotor& rotor, RotorState& state, const RotorInputs& in, double dt,
                      const RotorOptions& opt = {});

/// Mean thrust, torque, power and hub loads over whole revolutions.
struct MeanLoads {
  double thrust = 0, torque = 0, power = 0;
  Eigen::Vector3d force_H = Eigen::Vector3d::Zero(), moment_H = Eigen::Vector3d::Zero();
};
/// Marches `revolutions` whole revolutions with `steps_per_revolution` steps each; returns the
/// mean (trapezoidal in time) over the last revolution.
MeanLoads march_revolutions(const Rotor& rotor, RotorState& state, const RotorInputs& in,
                            int revolutions, int steps_per_revolution, const RotorOptions& opt = {});

// ---------------------------------------------------------------------------------------------
// Steady blade-element momentum theory, axial flow (the reference and the first trim guess).
// Per annulus, axial induced velocity v and swirl u_t at the disc, U_P = V + v, U_T = Omega r - u_t,
// Prandtl loss F = F_tip F_hub (Glauert's form with the local flow angle):
//   F_tip = (2/pi) acos(exp(-N (R - r) / (2 r sin phi))),  F_hub = (2/pi) acos(exp(-N (r - r_h) / (2 r_h sin phi)))
//   blade element = momentum:  N 1/2 rho W^2 c C_n = 4 pi r rho F U_P v,
//                              N 1/2 rho W^2 c C_t r = 4 pi r^2 rho F U_P u_t,
//   C_n = cl cos phi - cd sin phi, C_t = cl sin phi + cd cos phi.
// With kappa = N c / (8 pi r F) both reduce to one residual in phi (after Ning 2014, valid in
// hover, V = 0, too), solved by bracketing on (0, pi/2] and bisection to 1e-13 rad:
//   R(phi) = Omega r (sin^2 phi - kappa C_n) - V (sin phi cos phi + kappa C_t) = 0
//   then U_P = Omega r sin phi / (cos phi + kappa C_t / sin phi), U_T = U_P / tan phi.
// Momentum region only (no turbulent-wake correction): an annulus with v / V < -0.4 (windmill
// brake beyond the momentum theory's validity) is an error.
// With swirl = false, u_t = 0 (U_T = Omega r) and the kappa C_t terms drop out: the blade
// elements then see the same kinematics as the Pitt-Peters model with RotorSpec::swirl = false.
struct BemOptions {
  bool tip_loss = true, hub_loss = true;
  bool swirl = true;
};
/// The BEM options of the rotor's own blade elements (RotorSpec::tip_loss for tip and hub, swirl).
inline BemOptions bem_options(const Rotor& rotor) {
  return {rotor.spec().tip_loss, rotor.spec().tip_loss, rotor.spec().swirl};
}
struct BemResult {
  double thrust = 0, torque = 0, power = 0;  ///< N, N m, W (signs as RotorLoads)
  std::vector<double> v, u_t, phi, alpha, F, dT_dr, dQ_dr;  ///< per element
  double mean_v = 0;   ///< area-weighted mean axial induced velocity over the annuli, m/s
};
BemResult solve_bem(const Rotor& rotor, double axial_speed, double omega, double density,
                    double collective, const BemOptions& opt = {});
/// One element of the same theory, per blade, at axial air speed V and tangential air speed
/// U_T0 (both relative to the blade, before induction; U_T0 = Omega r in solve_bem): a blade
/// element in a perturbed flow by local momentum (the quasi-steady BEM whirl derivatives).
struct BemElement {
  double phi = 0, alpha = 0, F = 1;  ///< rad, rad, loss factor
  double v = 0, u_t = 0;             ///< induced axial velocity and swirl, m/s
  double up = 0, ut = 0;             ///< U_P = V + v, U_T = U_T0 - u_t, m/s
  double dT_dr = 0, dF_dr = 0;       ///< normal (thrust) and tangential force per unit radius, N/m
};
BemElement solve_bem_element(const Rotor& rotor, std::size_t i, double axial_speed, double tangential_speed,
                             double density, double collective, const BemOptions& opt = {});

// ---------------------------------------------------------------------------------------------
// Trim: the collective at 0.75 R for zero mean torque (windmilling) or a given mean thrust.
struct TrimTarget {
  enum class Kind { windmilling, thrust } kind = Kind::windmilling;
  double thrust = 0;  ///< N, for Kind::thrust
};
struct TrimOptions {
  double collective_min = -0.35, collective_max = 1.4;  ///< rad, the search range
  double torque_tolerance = 0.01;   ///< N m, |mean torque| at the windmilling trim
  double thrust_tolerance = 0.05;   ///< N, |mean thrust - target|
  double scan_step = 0.035;         ///< rad, bracket search step
  int max_iterations = 100;
  // dynamic (Pitt-Peters) trim only:
  int steps_per_revolution = 72;
  int max_revolutions = 200;        ///< per collective, to settle the mean
  double settle_fraction = 0.1;     ///< settled when the revolution means change by < this x tolerance
};
struct TrimResult {
  double collective = 0;   ///< rad
  double thrust = 0, torque = 0, power = 0;
  int iterations = 0;      ///< residual evaluations
};
/// Steady BEM trim at axial speed V. Throws TrimUnreachableError when no collective in the range
/// reaches the target (with the range of the residual), std::runtime_error when no collective
/// of the range can be evaluated or the iteration does not converge.
TrimResult trim_collective_bem(const Rotor& rotor, double axial_speed, double omega, double density,
                               const TrimTarget& target, const BemOptions& bem = {},
                               const TrimOptions& opt = {});
/// Pitt-Peters trim: each trial collective is marched from `state` until the means over
/// consecutive whole revolutions agree; the mean over the last revolution is the residual.
/// On success `state` holds the settled state at the trimmed collective. Throws like the BEM
/// trim, and UnsettledError (also when it cut the search for a bracket short) where the means
/// did not settle in max_revolutions.
TrimResult trim_collective(const Rotor& rotor, RotorState& state, const RotorInputs& in,
                           const TrimTarget& target, const RotorOptions& ro = {},
                           const TrimOptions& opt = {});

namespace detail {
/// One evaluation of a trim's residual f (torque, or thrust minus the target) at a collective.
struct TrimEval {
  double f, thrust, torque, power;
};
/// The search both trims use (exposed for its tests): from `start` (or the nearest collective of
/// the scan that evaluates) outwards in scan_step steps both ways until f changes sign, a side
/// ending where an evaluation throws; then the Illinois variant of regula falsi to |f| <= tol.
/// No bracket: TrimUnreachableError when every failure was a BemRegionError, else the failure's
/// kind (UnsettledError, ConvergenceError).
TrimResult find_collective(const std::function<TrimEval(double)>& eval, double start, double tol,
                           const TrimOptions& o, const char* what);
}  // namespace detail

}  // namespace swirl::aero
