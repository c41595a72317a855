#pragma once
// `swirl sweep CASE [-j N]`: a time-domain flutter sweep over sweep.speeds.
//
// Each speed is one `swirl run` of the case with flow.speed replaced, in its own process (up to
// N at once) and folder OUT/speed_<V>; a speed whose folder already holds a completed run is not
// run again; a failed speed is reported and the others go on (exit 1 at the end if any failed).
// Then the matrix pencil reads the monitored channels (sweep.monitor) of each history after
// sweep.t_start, within sweep.band (default 0.5 Hz .. 80 % of Nyquist); modes below 1 % of the
// largest amplitude are noise, not modes. Flutter: the lowest pair of speeds where a mode,
// followed by its frequency (within 20 %), goes from damped to growing; its speed and frequency
// by linear interpolation of the damping ratio to zero. The critical mode of each speed is the
// one nearest the flutter mode's frequency (without flutter: the least damped). Writes sweep.csv
// (every mode of every speed, the critical one flagged) and flutter.json (null with the reason
// when no mode crosses).
#include <string>
#include <vector>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

struct SweepSettings {
  int jobs = 1;
  /// OpenMP threads of each run: > 0 as given (--threads), else the threads available divided
  /// among the jobs (at least one), so that parallel speeds do not oversubscribe the cores
  int threads = 0;
  std::string case_file;
  std::vector<std::string> sets;  ///< the --set overrides, passed on to every run
  std::string command_line;
  bool quiet = false;
};

int run_sweep(const caseio::Case& c, const SweepSettings& s);

}  // namespace swirl::coupling
