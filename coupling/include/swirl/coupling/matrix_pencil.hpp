#pragma once
// Matrix-pencil estimation of modal frequency and damping from uniformly sampled time histories
// (Hua & Sarkar 1990; Sarkar & Pereira 1995).
//
// Model:   y_c(t_k) = sum_m R_cm z_m^k,   z_m = exp(s_m dt),   t_k = t_first + k dt,
// for channels c sharing the poles s_m. For a conjugate pair s = -zeta w_n +/- i w_n sqrt(1-zeta^2)
//          y_c(t) = A_c exp(-zeta w_n (t - t_first)) cos(w_d (t - t_first) + phi_c),
//          A_c = 2 |R_cm|, phi_c = arg R_cm.
// Steps: each channel, scaled by its rms, fills a Hankel matrix (N - L) x (L + 1) with pencil
// parameter L; the channels' matrices are stacked; SVD; the first M right singular vectors V
// (order M = 2 K for K requested modes, or else the number of singular values above both
// threshold * sigma_max and floor_factor * median(sigma): with L >= N/3 most singular values
// belong to the noise, so their median measures the noise floor); the poles are the eigenvalues of the least-squares solution A of V1 A = V2 (V without
// its last / first row); residues by least squares on the Vandermonde matrix of the poles.
// Reported: oscillatory poles (Im z > 0, hence below Nyquist), sorted by frequency:
//   frequency_hz = |s| / (2 pi)          undamped natural frequency
//   damped_frequency_hz = Im(s) / (2 pi)
//   damping_ratio = -Re(s) / |s|         negative for a growing mode
// Real poles (Im z = 0, z > 0: offsets, drifts, static divergence) are listed apart, in
// real_poles, with their rate s (1/s; > 0 grows), amplitude |R_cm| and the same confidence.
// Confidence: the poles are re-estimated with the pencil parameter at N/3 and N/2 and with the
// window shortened by 10 % at its start; pole_spread = the largest |s' - s| / |s| of the nearest
// re-estimated pole; confidence = exp(-pole_spread / 0.01) (1: stable, 0.37: moved by 1 %).
#include <Eigen/Dense>

#include <complex>
#include <optional>
#include <utility>
#include <vector>

namespace swirl::stability {

struct PencilOptions {
  std::optional<int> modes;          ///< K physical modes (order 2K); empty: from singular values
  double threshold = 1e-6;           ///< singular values above threshold * sigma_max ...
  double floor_factor = 5.0;         ///< ... and above floor_factor * median(sigma) are kept
  double pencil_fraction = 1.0 / 3;  ///< L / N, within [1/3, 1/2]
  std::optional<std::pair<double, double>> band;  ///< keep modes with frequency in [fmin, fmax] Hz
  bool estimate_confidence = true;
};

struct PencilMode {
  double frequency_hz = 0, damped_frequency_hz = 0, damping_ratio = 0;
  std::vector<double> amplitude;   ///< per channel, in the channel's unit
  std::vector<double> phase_rad;   ///< per channel, at the first sample of the window
  double pole_spread = 0, confidence = 1;
  std::complex<double> s;          ///< continuous-time pole, 1/s
};

struct PencilRealPole {
  double s = 0;                    ///< continuous-time pole, 1/s: > 0 grows, < 0 decays
  std::vector<double> amplitude;   ///< per channel, |R_cm| in the channel's unit
  std::vector<double> sign;        ///< per channel, the sign of R_cm (+1 or -1)
  double pole_spread = 0, confidence = 1;
  double pair_frequency_hz = 0;    ///< > 0: taken from a pair with less than half a cycle in the window
};

struct PencilResult {
  std::vector<PencilMode> modes;   ///< sorted by frequency
  std::vector<PencilRealPole> real_poles;  ///< sorted by s, the fastest-growing first
  double fit_residual = 0;         ///< rms over channels of ||y - fit|| / ||y|| (all poles)
  int order = 0;                   ///< number of poles M
  int pencil = 0;                  ///< pencil parameter L
  std::vector<double> singular_values;  ///< normalised by the largest
  std::vector<std::complex<double>> poles_z;  ///< every discrete pole of the residue fit (both of a pair)
};

/// y: N samples x C channels, sampled every dt seconds. Throws InputError on unusable data
/// (too few samples, a constant or non-finite channel, a bad option).
PencilResult matrix_pencil(const Eigen::MatrixXd& y, double dt, const PencilOptions& options = {});

/// Moves the pairs of `r` with less than half a cycle in a window of `window_s` seconds to its
/// real poles: such a pair is a non-oscillatory term (a drift, a static response settling or
/// growing; a ramp is a double pole at zero, which the pencil splits into a slow pair of huge
/// opposite amplitudes), not a mode. Each becomes the real pole of rate Re s and amplitude
/// A cos(phase), the pair's value at the window's start, with its frequency kept in
/// pair_frequency_hz; the real poles are sorted again, the fastest-growing first.
void separate_slow_pairs(PencilResult& r, double window_s);

/// Residues of further channels on given discrete poles: the least-squares R (poles x channels)
/// of y_c(k) = sum_m R_mc z_m^k, the same fit as the pencil's own residues. Used to read channels
/// that did not take part in the pole estimate (the hub's attitude for the whirl sense) on the
/// poles of a fit, `PencilResult::poles_z`. Throws InputError when there are fewer samples than
/// poles or a value is not finite.
Eigen::MatrixXcd residues_on_poles(const Eigen::MatrixXd& y, const std::vector<std::complex<double>>& z);

/// Whirl of a pylon-mounted rotor in one mode, from the complex amplitudes of the hub's pitch
/// (rotation about +y) and yaw (nose toward +y, about -z) in the global frame: the nose moves by
/// y ~ yaw, z ~ pitch (the rotor ahead of its pivot, upstream), and its orbit turns about +x with
/// the sign of Im(Y conj(Z)). Returns the circularity 2 Im(Y conj Z) / (|Y|^2 + |Z|^2) in [-1, 1]
/// signed so that > 0 is forward whirl (the orbit turns with the rotor, spin_x its angular
/// velocity's x component) and < 0 backward: +-1 a circle, 0 a straight line; 0 without motion.
double whirl_circularity(std::complex<double> pitch, std::complex<double> yaw, double spin_x);

}  // namespace swirl::stability
