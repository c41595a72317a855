#pragma once
// Frequency-domain strip theory: Theodorsen's unsteady thin-aerofoil loads on every strip of the
// wing, projected onto the structural modes.
//
// Per unit span, harmonic motion e^(i w t), semi-chord b, elastic axis a semi-chords aft of
// mid-chord, plunge h positive DOWN, pitch alpha nose up, lift L up, moment M about the elastic
// axis nose up (Theodorsen 1935, in the form of Bisplinghoff, Ashley & Halfman):
//   L = pi rho b^2 (h'' + U a' - b a a'') + 2 pi rho U b C(k) Q3
//   M = pi rho b^2 (b a h'' - U b (1/2 - a) a' - b^2 (1/8 + a^2) a'')
//       + 2 pi rho U b^2 (a + 1/2) C(k) Q3,        Q3 = h' + U alpha + b (1/2 - a) alpha'
//   k = w b / U,  C(k) = H1(k) / (H1(k) + i H0(k)),  H_n = J_n - i Y_n (Hankel, second kind)
// The lift slope 2 pi may be replaced by a finite-span value (lift_slope), which scales the
// circulatory terms only.
#include <Eigen/Dense>

#include <complex>
#include <vector>

namespace swirl::flutter {

/// Theodorsen's function; C(0) = 1.
std::complex<double> theodorsen(double k);

/// One aerodynamic strip of the wing.
struct Strip {
  double y = 0;      ///< spanwise station of the strip centre, m
  double width = 0;  ///< spanwise width, m
  double b = 0;      ///< semi-chord, m
  double a = 0;      ///< elastic axis aft of mid-chord, in semi-chords
};

/// Mode shapes sampled at the strips: w (m, positive up) and pitch (rad, nose up) of the
/// elastic axis per unit modal coordinate; strips x modes.
struct StripModes {
  std::vector<Strip> strips;
  Eigen::MatrixXd heave, pitch;
};

/// Generalised aerodynamic forces: f = Q q for modal motion q e^(i w t) (N per unit modal
/// coordinate, in the modal coordinates' own units), at speed U (m/s) and air density rho.
/// lift_slope: 2 pi for Theodorsen's 2D value.
Eigen::MatrixXcd strip_forces(const StripModes& m, double rho, double U, double omega,
                              double lift_slope = 2.0 * 3.141592653589793);

/// Steady aerodynamic stiffness per unit dynamic pressure: f = q_dyn A0 q at w = 0.
Eigen::MatrixXd strip_steady_stiffness(const StripModes& m, double lift_slope = 2.0 * 3.141592653589793);

}  // namespace swirl::flutter
