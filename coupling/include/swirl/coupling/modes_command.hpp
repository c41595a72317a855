#pragma once
// `swirl modes CASE [--rpm A:B:STEP]`: structural modes about the undeformed state with the rotors
// spinning -> modes.csv (and campbell.csv over the rpm range), a table on stdout, run.json.
#include <string>
#include <vector>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

/// Runs the command; returns the exit code (0).
int run_modes(const caseio::Case& c, const std::string& rpm_range, const std::string& command_line, bool quiet);

}  // namespace swirl::coupling
