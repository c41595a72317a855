#pragma once
// `swirl sweep CASE [-j N]`: a time-domain flutter sweep over sweep.speeds.
//
// Each speed is one `swirl run` of the case with flow.speed replaced, in its own process (up to
// N at once) and folder OUT/speed_<V>; a speed whose folder already holds a completed run is not
// run again; a failed speed is reported and the others go on (exit 1 at the end if any failed).
// Then the matrix pencil reads the monitored channels (sweep.monitor) of each history after
// sweep.t_start; the critical mode of a speed is the least damped mode within sweep.band (default
// 0.5 Hz .. 80 % of Nyquist) whose amplitude is at least 1 % of the largest (a smaller one is
// noise, not a mode). Writes sweep.csv (every mode of every speed, the critical one flagged) and
// flutter.json: the speed where the critical mode's damping ratio crosses zero, by linear
// interpolation between the two speeds that bracket it, or null with the reason.
#include <string>
#include <vector>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

struct SweepSettings {
  int jobs = 1;
  std::string case_file;
  std::vector<std::string> sets;  ///< the --set overrides, passed on to every run
  std::string command_line;
  bool quiet = false;
};

int run_sweep(const caseio::Case& c, const SweepSettings& s);

}  // namespace swirl::coupling
