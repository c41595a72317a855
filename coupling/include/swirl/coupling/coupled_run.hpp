#pragma once
// `swirl run` for a flexible wing: the vortex lattice with its particle wake and the multibody
// beam, strongly coupled in every time step (interaction: none; propellers on the wing count by
// their mass and gyroscopics only).
//
// Step t_n -> t_n+1 = (n+1) dt, from the checkpoints of both sides:
//   1. predict the beam node frames at t_n+1: coupling.predictor structure (the default) steps
//      the structure from its checkpoint under the loads at t_n+1 extrapolated linearly from t_n
//      and t_n-1, linear extrapolates the frames of the last two steps (the first step: the
//      frames at t_0);
//   2. move the lattice's nodes with them (transfer.hpp) and advance the aerodynamics to t_n+1;
//   3. the structure steps from its checkpoint under the trapezoidal loads (F_n + F_n+1) / 2
//      (aerodynamic loads moved to the nodes with the transpose of the motion map, plus the
//      excitation);
//   4. the residual is the change of the node frames, scaled to lengths: positions, rotations x
//      chord, velocities x dt, angular velocities x dt x chord; relative to the frames' own motion
//      since rest (floor 1e-9 chord); below coupling.tolerance the step is accepted, otherwise
//      the accelerator (acceleration.hpp) proposes the next frames and the step repeats from 2.
//   A step that does not converge in coupling.max_iterations stops the run (exit 1).
// Excitation (blended_impulse): F(t) = F0 (1 - cos(2 pi (t - t0) / T)) / 2 for t0 <= t <= t0 + T,
// along +z at (x_ea + chord_offset c, y_station, 0), moved to the beam like an aerodynamic load;
// each step carries its exact mean over the step (blended_impulse_mean), so that the structure
// receives F0 T / 2 at any step.
// Writes history.csv (time_s, tip_heave_m, tip_pitch_rad, lift_N, drag_N, excitation_N,
// particles, coupling_iterations, coupling_residual), loads.csv (sectional loads of the last
// step) and run.json.
#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

struct CoupledRunSettings {
  bool quiet = false;
  std::string command_line;
};

int run_coupled(const caseio::Case& c, const CoupledRunSettings& settings);

/// `swirl trim` with interaction: fully_coupled: the lifting-line propellers trimmed in the
/// particle wake of the rigid wing (fully_coupled.hpp, trim_lines), or without a wing the one
/// propeller's lifting lines in their own particle wake (trim_isolated_lines) -> trim.json.
int run_trim_fully_coupled(const caseio::Case& c, const std::string& command_line, bool quiet);

}  // namespace swirl::coupling
