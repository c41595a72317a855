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
// one nearest the flutter mode's frequency (without flutter: the least damped).
// Static divergence (analyse_speed): the pencil's real poles, and its pairs with under half a
// cycle in the window (a growing static response is often fitted by one), are non-oscillatory
// terms A e^(r t); one counts when its rms over the window is >= 1 % of the signal's rms. A speed
// diverges when its leading rate r has r x window >= 1 (the term grows by e or more; slower ones
// cannot be told from an offset or a drift). From the first diverging speed down, the bracket's
// lower end is the highest speed with r x window < 0.05 (no growth), its upper end the next speed
// (growing, perhaps by less than e); the divergence speed is where r, linear between them, is
// zero, with the lower end's r taken as min(r, 0) (an offset hides the slow root: the estimate is
// then the lower end, conservative). Flutter is sought only up to the lower end (above it the
// response is statically unstable and soon nonlinear); a diverging speed's critical mode is its
// growing real pole (0 Hz, damping ratio -1, as in pk.csv).
// Writes sweep.csv (every mode in the band of every speed and the growing real poles, the
// critical one flagged, rate_per_s = Re s) and flutter.json (null with the reason when no mode
// crosses; divergence_speed_mps and "divergence", or null with divergence_reason).
#include <Eigen/Dense>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "swirl/coupling/matrix_pencil.hpp"

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

/// The matrix pencil's window inside every run of the sweep: sweep.t_start before the simulated
/// time with at least 16 samples after it, sweep.band's lower end below the histories' Nyquist
/// frequency; exit 2 (InputError naming the key) otherwise. Nothing when the case has no sweep.
void check_sweep_window(const caseio::Case& c);

/// What `swirl sweep` asks of a case before its first run (`swirl check --for sweep` too): a
/// sweep section, a flexible wing or a propeller on its pylon, an excitation, what `swirl run`
/// asks (check_run), and the window (check_sweep_window). InputError naming the key otherwise.
void check_sweep(const caseio::Case& c);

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

/// The matrix pencil's reading of one speed: y holds the monitored channels after t_start
/// (samples x channels), sampled every dt seconds; band as in PencilOptions. harmonics: the
/// base frequencies (Hz) of the rotors' periodic forcing (blades x revolutions per second, one
/// per propeller whose blades the run resolves): a mode within kHarmonicTolerance of a multiple
/// of one, with |damping| <= kHarmonicDamping, is that forced response (an undamped pole at the
/// forcing frequency), not a structural mode: it is listed but is no candidate for the critical
/// mode, and does not set the 1 % scale of the modes' sizes.
struct SpeedModes {
  stability::PencilResult pencil;
  std::vector<double> mode_size;      ///< per mode in the band: rms over channels of amplitude / channel rms
  std::vector<double> real_size;      ///< per real pole: rms over channels of its term's window rms / channel rms
  std::vector<bool> mode_periodic;    ///< a rotor harmonic (see above)
  std::vector<bool> mode_kept;        ///< not periodic, and mode_size >= 1 % of the largest such mode's
  std::vector<bool> real_kept;        ///< real_size >= 0.01
  double window_s = 0;                ///< (samples - 1) dt
  std::optional<double> leading_rate_per_s;  ///< the largest rate among the kept real poles, if any
  double leading_confidence = 0;      ///< that pole's confidence (as the pencil's modes')
  std::optional<double> decay_rate_per_s;    ///< the largest kept rate with rate x window <= -0.05
  bool diverging = false;             ///< leading_rate_per_s x window_s >= 1
  std::vector<double> mode_whirl;     ///< per mode in the band: the first propeller's whirl circularity
                                      ///< (stability::whirl_circularity; > 0 forward), empty without a hub
};
inline constexpr double kWhirlNamed = 0.1;  ///< |circularity| below this: a planar (line) orbit
/// "forward", "backward" or "planar" for a whirl circularity.
const char* whirl_name(double circularity);
inline constexpr double kHarmonicTolerance = 0.01;  ///< relative frequency distance
inline constexpr double kHarmonicDamping = 0.01;    ///< largest |damping ratio| of a forced response
/// A mode is followed from speed to speed, and the critical mode sought off the flutter crossing,
/// within this relative distance of the flutter mode's frequency.
inline constexpr double kFollow = 0.2;
SpeedModes analyse_speed(const Eigen::MatrixXd& y, double dt, std::pair<double, double> band,
                         const std::vector<double>& harmonics = {});

int run_sweep(const caseio::Case& c, const SweepSettings& s);

}  // namespace swirl::coupling
