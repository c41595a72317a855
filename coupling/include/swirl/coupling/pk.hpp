#pragma once
// The p-k method (Hassig 1971) on a linear structure with frequency-dependent aerodynamics.
//
// Structure: M q'' + C q' + K q = f, with C holding structural damping and gyroscopic terms.
// Aerodynamics: for harmonic motion q e^(i w t) the forces are f = Q(U, w) q (complex).
// p-k: with Q = Q_R + i Q_I evaluated at the mode's own frequency w,
//     [p^2 M + p (C - Q_I / w) + (K - Q_R)] q = 0,
// solved as a real 2n state-space eigenproblem; the root p = sigma + i w that belongs to the
// tracked mode (largest modal assurance criterion against its shape at the previous speed)
// gives a new w; repeat until w no longer changes. Then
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
  std::vector<PkRoot> modes;     ///< in the order of the structural modes at the first speed
};

struct Crossing {
  double speed_mps = 0, frequency_hz = 0;
  int mode = 0;                  ///< 0-based index of the tracked mode
  double bracket[2] = {0, 0};
};

struct PkResult {
  std::vector<PkSpeed> speeds;
  std::optional<Crossing> flutter;  ///< lowest speed where an oscillatory mode's damping turns negative
};

class PkSolver {
public:
  PkSolver(Eigen::MatrixXd M, Eigen::MatrixXd C, Eigen::MatrixXd K, AeroOperator Q,
           PkOptions options = {});

  /// Tracks every mode over increasing speeds (the first speed may be 0).
  PkResult sweep(const std::vector<double>& speeds) const;

  /// One mode at one speed, starting from a previous root of that mode.
  PkRoot solve(double U, const PkRoot& start) const;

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
