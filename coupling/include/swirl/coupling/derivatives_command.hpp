#pragma once
// `swirl derivatives CASE [--k A:B:STEP]`: whirl-flutter derivatives of the first propeller,
// identified from the mid-fidelity rotor model by forced harmonic motion, the way the seed's
// toolchain obtained them from its solver.
//
// The rotor: blade elements with Pitt-Peters dynamic inflow (aero/rotor.hpp), trimmed for the
// case's condition at the case speed, loads averaged over the azimuth (no blade-passage ripple).
// For each reduced frequency k = w R / U and each hub motion x_m in [y_h, z_h, theta_y, theta_z]
// (amplitude 1e-3 m or 0.5 deg), the hub moves as x_m = A sin(w t) for 4 settling and 4
// measured periods; every hub load f in [F_y, F_z, M_y, M_z] (global axes, moments about the hub
// centre) is fitted over the measured periods by least squares as
//   f = f0 + A (K_fm sin(w t) + w C_fm cos(w t)),
// so f = K x + C x' as in the quasi-steady model (propeller_derivatives.hpp), which is written
// beside it. Writes derivatives.csv and run.json.
#include "swirl/aero/rotor.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/coupling/propeller_derivatives.hpp"

#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

/// The identification above at one reduced frequency k = w R / U, from a rotor state settled at
/// the given collective (rad): K and C of f = K x + C x' (thrust and torque are left 0).
flutter::PropellerDerivatives identify_derivatives(const aero::Rotor& rotor, const aero::RotorState& settled,
                                                   double collective, double rho, double U, double omega, double k);

/// The same identification with the lifting-line rotor and its particle wake (interaction:
/// fully_coupled): from `settled` (a developed wake at the trim pose `pose0`), each hub motion
/// (y, z by amplitude 0.01 m; pitch, yaw by 1 deg) is forced harmonically at w = k U / R for
/// `settle` periods, then the loads are fitted over `measure` whole periods by least squares.
flutter::PropellerDerivatives identify_derivatives_lines(const aero::LiftingLineRotor& model,
                                                         const aero::RotorWakeState& settled,
                                                         const aero::RotorPose& pose0, double U, double k,
                                                         int settle = 2, int measure = 2);

int run_derivatives(const caseio::Case& c, const std::string& k_range, const std::string& command_line,
                    bool quiet = false);

}  // namespace swirl::coupling
