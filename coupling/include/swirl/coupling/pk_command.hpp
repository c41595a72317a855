#pragma once
// `swirl pk CASE --speeds A:B:STEP`: frequency-domain flutter of the case's structure.
//
// Structure: the multibody model linearised about the undeformed state with the rotors spinning
// (gyroscopic terms and structural damping kept), reduced to its lowest undamped modes.
// Aerodynamics: Theodorsen strip theory on every beam segment of the wing (strip_theory.hpp) and,
// unless interaction is none, quasi-steady blade-element whirl derivatives at every hub
// (propeller_derivatives.hpp), with the collective trimmed at each speed by the same blade
// elements when the case asks for trim. The p-k method (pk.hpp) tracks every mode over the speeds.
// Writes pk.csv, pk.json and run.json; with --whirl-map, whirl_map.csv (the pitch stiffness
// that makes the first propeller neutrally stable at the case speed, per yaw/pitch stiffness
// ratio, for the propeller alone: its pylon hinges free, every other coordinate clamped).
#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

struct PkArgs {
  std::string speeds;                 ///< "A:B:STEP", m/s
  int modes = 12;                     ///< structural modes kept
  bool finite_span = false;           ///< lift slope 2 pi AR / (AR + 2) instead of 2 pi
  bool wing_alone = false;            ///< leave the propellers out entirely
  bool whirl_map = false;
  std::string ratios = "0.2:2.0:0.1"; ///< yaw/pitch stiffness ratios for the whirl map
  std::string derivatives = "quasi-steady";  ///< or "identified" (propeller_derivatives / swirl derivatives)
  std::string command_line;
  bool quiet = false;
};

int run_pk(const caseio::Case& c, const PkArgs& args);

}  // namespace swirl::coupling
