#pragma once
// The p-k method (Hassig 1971) on a linear structure with frequency-dependent aerodynamics.
//
// Structure: M q'' + C q' + K q = f, with C holding structural damping and gyroscopic terms.
// Aerodynamics: for harmonic motion q e^(i w t) the forces are f = Q(U, w) q (complex).
// p-k: with Q = Q_R + i Q_I evaluated at the mode's own frequency w,
//     [p^2 M + p (C - Q_I / w) + (K - Q_R)] q = 0,
// solved as a real 2n state-space eigenproblem; the root p = sigma + i w that belongs to the
// tracked mode (largest modal assurance criterion against its shape at the previous speed)
// gives a new w; repeat until w no longer changes. The modes are carried by continuation: from
// the structural roots at rest to the first speed U1 with the aerodynamics scaled by (u / U1)^2
// (the density grown from zero at U1: the dynamic pressure of speed u, while no aerodynamics is
// asked for at a speed that was not given), then from each speed to the next; in steps of at most
// max_speed_step in u, halved while two modes land on one root (a root lost to a step that was
// too long, which leaves one mode unseen). Then
//     frequency_hz = w / (2 pi),   damping_ratio = -Re(p) / |p|   (negative: unstable).
// With frequency-independent aerodynamics the converged roots are exactly the roots of
// det(p^2 M + p C_eff + K_eff) = 0.
#include <Eigen/Dense>

#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace swirl::flutter {

/// f = Q(U, w) q for motion q e^(i w t); U in m/s, w in rad/s.
using AeroOperator = std::function<Eigen::MatrixXcd(double U, double omega)>;

struct PkOptions {
  double tolerance = 1e-10;      ///< relative change of w that ends the iteration
  int max_iterations = 500;
  double omega_floor = 1e-6;     ///< rad/s: aerodynamics of an aperiodic root taken at this w
  int refine_iterations = 60;    ///< bisection steps for the flutter speed
  double neutral_damping = 1e-7; ///< |damping ratio| below this counts as neutral, not unstable
  double max_speed_step = 5.0;   ///< m/s: longest continuation step between tracked speeds
  int max_step_halvings = 12;    ///< halvings of a step whose modes share a root, then kept
  /// Told of each speed of a sweep as it is reached, and of each flutter refinement as it starts
  /// (swirl pk's progress on stderr); none by default.
  std::function<void(const std::string&)> progress;
};

struct PkRoot {
  std::complex<double> p;        ///< 1/s
  double frequency_hz = 0, damping_ratio = 0;
  bool converged = false;
  int iterations = 0;
  Eigen::VectorXcd shape;        ///< modal coordinates, unit norm
};

struct PkSpeed {
  double speed = 0;
  std::vector<PkRoot> modes;     ///< in the order of the structural modes at U = 0
  int shared_roots = 0;          ///< pairs of modes still on one root after every halving
};

struct Crossing {
  double speed_mps = 0, frequency_hz = 0;
  int mode = 0;                  ///< 0-based index of the tracked mode
  double bracket[2] = {0, 0};
  Eigen::VectorXcd shape;        ///< the root's modal coordinates at the crossing, unit norm
};

struct PkResult {
  std::vector<PkSpeed> speeds;
  std::optional<Crossing> flutter;  ///< lowest speed where an oscillatory mode's damping turns negative
  /// without a crossing: a mode (0-based) already unstable and oscillatory at the first speed
  /// (above 0), so that flutter lies below the range
  std::optional<int> unstable_at_first_speed;
};

class PkSolver {
public:
  PkSolver(Eigen::MatrixXd M, Eigen::MatrixXd C, Eigen::MatrixXd K, AeroOperator Q,
           PkOptions options = {});

  /// Tracks every mode from U = 0 over the speeds (each may be 0; the order is the user's).
  PkResult sweep(const std::vector<double>& speeds) const;

  /// The modes at `from` carried to `to` by continuation (see the header comment); the number of
  /// mode pairs still sharing a root goes to *shared.
  std::vector<PkRoot> carry(double from, double to, std::vector<PkRoot> modes, int* shared = nullptr) const;

  /// One mode at one speed, starting from a previous root of that mode.
  PkRoot solve(double U, const PkRoot& start) const;

  /// The same with the aerodynamic forces scaled by `scale` (a density scaled by it).
  PkRoot solve_scaled(double U, double scale, const PkRoot& start) const;

  /// The structural roots at U = 0 (no aerodynamics), sorted by frequency.
  std::vector<PkRoot> structural_roots() const;

private:
  Eigen::MatrixXd M_, C_, K_;
  AeroOperator Q_;
  PkOptions opt_;
};

/// Static divergence: the lowest dynamic pressure q with det(K - q A0) = 0 (A0: steady
/// aerodynamic stiffness per unit dynamic pressure), as a speed for density rho; empty if none.
std::optional<double> divergence_speed(const Eigen::MatrixXd& K, const Eigen::MatrixXd& A0, double rho);

}  // namespace swirl::flutter
