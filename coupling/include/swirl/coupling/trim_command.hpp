#pragma once
// `swirl trim CASE`: the collective at 0.75 R of every propeller for the case's trim condition
// (windmilling: zero mean torque; thrusting: the given mean thrust) at the case's speed and rpm.
// interaction: hybrid trims the blade elements with Pitt-Peters dynamic inflow (means over whole
// revolutions of the marched rotor, polar: the shipped NACA 0012 table), with the steady
// blade-element-momentum result (Prandtl tip and hub losses, swirl) beside it; the wing is not
// seen (no aerodynamic interaction in hybrid). interaction: fully_coupled trims the lifting lines
// with the wing present, or one propeller's without a wing in their own particle wake
// (coupled_run.hpp, run_trim_fully_coupled). Writes trim.json and run.json.
#include "swirl/aero/rotor.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

/// The blade-element rotor of propellers.<i> (geometry, rotation sense, the shipped polar).
aero::Rotor rotor_from_case(const caseio::Case& c, std::size_t i);

/// trim.json (`out`) and run.json into output.dir, atomically.
void write_trim_outputs(const caseio::Case& c, const nlohmann::json& out, const std::string& command_line,
                        std::chrono::steady_clock::time_point wall0);

/// The shipped polar table of the airfoil named by `key` (NACA0012 only so far); exit 2 (InputError
/// naming the key) for any other airfoil.
std::shared_ptr<const aero::Polar> shipped_polar(const caseio::Case& c, const std::string& key);

/// Collective (rad, at 0.75 R) of propellers.<i> for the case's trim condition at the case
/// speed, by blade elements with Pitt-Peters inflow in the case's free stream (aero_run.hpp's freestream:
/// at flow.alpha the disc's inflow is inclined, and the revolution means hold the edgewise part);
/// steady BEM at the axial component starts it. The case's collective when trim.condition is
/// none. `state` ends settled at that collective.
double trimmed_collective(const caseio::Case& c, std::size_t i, const aero::Rotor& rotor, aero::RotorState& state);
/// The same in axial flow at U (m/s), whatever flow.alpha: the trim about which the propeller
/// derivatives of `swirl pk` and `swirl derivatives` are taken, in axial flow.
double trimmed_collective_axial(const caseio::Case& c, std::size_t i, const aero::Rotor& rotor, aero::RotorState& state,
                                double U);

/// With trim.condition thrusting: exits 2 naming trim.thrust when the steady BEM cannot reach the
/// thrust at speed U (collectives up to 30 deg above the inflow angle at 0.75 R).
void check_thrust_reachable(const caseio::Case& c, const aero::Rotor& rotor, double U, double omega, double rho);

/// A failed trim of propellers.<i> at U m/s: with trim.condition thrusting, a target out of reach
/// (aero::TrimUnreachableError) is bad input naming trim.thrust (exit 2); any other failure, and
/// a windmilling trim without a zero-torque collective, a failed run (RunError, exit 1).
[[noreturn]] void trim_failed(const caseio::Case& c, std::size_t i, double U, const std::exception& e);

/// Empty when this build can trim the case; otherwise what is missing.
std::string trim_missing(const caseio::Case& c);

int run_trim(const caseio::Case& c, const std::string& command_line, bool quiet);

}  // namespace swirl::coupling
