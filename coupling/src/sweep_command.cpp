#include "swirl/coupling/sweep_command.hpp"

#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/matrix_pencil.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/run_check.hpp"
#include "swirl/coupling/time_history.hpp"
#include "swirl/coupling/version.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>

#include <sys/wait.h>
#include <unistd.h>

namespace swirl::coupling {
namespace {

// SIGTERM, SIGINT or SIGHUP to the sweep (a scheduler's time limit, Ctrl-C): the runs in progress
// are stopped with it, not left running into the output folder.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }
constexpr std::array<int, 3> kStopSignals = {SIGTERM, SIGINT, SIGHUP};
void stop_signal_set(sigset_t& set) {
  sigemptyset(&set);
  for (int sig : kStopSignals) sigaddset(&set, sig);
}

class StopSignals {
public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: waitpid returns EINTR
    for (std::size_t i = 0; i < kStopSignals.size(); ++i) sigaction(kStopSignals[i], &sa, &old_[i]);
  }
  ~StopSignals() {
    for (std::size_t i = 0; i < kStopSignals.size(); ++i) sigaction(kStopSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

private:
  std::array<struct sigaction, 3> old_{};
};

namespace fs = std::filesystem;

std::string column_of(const std::string& monitor) {
  if (monitor == "tip_heave") return "tip_heave_m";
  if (monitor == "tip_pitch") return "tip_pitch_rad";
  if (monitor == "pylon_pitch") return "pylon_pitch_rad";
  return "pylon_yaw_rad";
}

// A speed's finished run (its run.json says completed and its history is there): its case, and the
// build that ran it. Without a case in its run.json (a run written by other means) it is taken as
// it is.
struct FinishedRun {
  nlohmann::json the_case;  // null: none recorded
  std::string build;        // "version (commit c)"; "" when not recorded
};

std::string this_build() { return output::build_id(); }

std::optional<FinishedRun> finished_run(const fs::path& dir) {
  std::ifstream in(dir / "run.json");
  if (!in || !fs::exists(dir / "history.csv")) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(in);
    if (j.value("status", "") != "completed") return std::nullopt;
    FinishedRun r;
    if (j.contains("case")) r.the_case = j["case"];
    if (j.contains("build") && j["build"].is_string())
      r.build = j["build"].get<std::string>();
    else if (j.contains("swirl_version") || j.contains("git_commit"))  // written before session 35
      r.build = fmt::format("{} (commit {})", j.value("swirl_version", "?"), j.value("git_commit", "?"));
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// A resolved case as a speed's run sees it, less what differs between the speeds by design (the
// speed and the output folder) and what `swirl run` does not read (the sweep section: more
// speeds, another window or band re-analyse the finished runs).
nlohmann::json as_run(nlohmann::json j) {
  if (!j.is_object()) return j;
  if (j.contains("flow") && j["flow"].is_object()) j["flow"].erase("speed");
  if (j.contains("output") && j["output"].is_object()) j["output"].erase("dir");
  j.erase("sweep");
  return j;
}

// The first key (dotted path) at which two resolved cases differ, "" when they are the same.
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path = "") {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string key = path.empty() ? k : path + "." + k;
      if (!b.contains(k)) return key;
      if (std::string d = first_difference(v, b[k], key); !d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) return path.empty() ? k : path + "." + k;
    return "";
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) return path;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (std::string d = first_difference(a[i], b[i], fmt::format("{}.{}", path, i)); !d.empty()) return d;
    return "";
  }
  return a == b ? "" : path.empty() ? "case" : path;
}

// Starts `swirl run` for one speed; returns the child's pid.
pid_t launch(const SweepSettings& s, double speed, const fs::path& dir) {
  std::vector<std::string> args = {"swirl", "run", s.case_file};
  for (const auto& o : s.sets) {
    args.push_back("--set");
    args.push_back(o);
  }
  args.push_back("--set");
  args.push_back(fmt::format("flow.speed={:.17g}", speed));
  args.push_back("--out");
  args.push_back(dir.string());
  args.push_back("--threads");
  args.push_back(std::to_string(s.threads > 0 ? s.threads : std::max(1, omp_get_max_threads() / std::max(1, s.jobs))));
  args.push_back("-q");
  fs::create_directories(dir);
  const std::string log = (dir / "swirl.log").string();
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  // the stop signals are blocked over the fork, so that the child never runs the sweep's handler:
  // it takes the default actions back, then unblocks them, before anything that can wait
  sigset_t stop, old;
  stop_signal_set(stop);
  sigprocmask(SIG_BLOCK, &stop, &old);
  const pid_t pid = fork();
  if (pid == 0) {
    for (int sig : kStopSignals) std::signal(sig, SIG_DFL);
    sigprocmask(SIG_SETMASK, &old, nullptr);
    // the child's messages go to the speed's own log
    FILE* f = std::freopen(log.c_str(), "w", stderr);
    (void)f;
    execv("/proc/self/exe", argv.data());
    std::_Exit(127);
  }
  sigprocmask(SIG_SETMASK, &old, nullptr);
  if (pid < 0) throw RunError("sweep: cannot start a process");
  return pid;
}

}  // namespace

SpeedModes analyse_speed(const Eigen::MatrixXd& y, double dt, std::pair<double, double> band,
                         const std::vector<double>& harmonics) {
  SpeedModes out;
  out.pencil = stability::matrix_pencil(y, dt);  // the band is applied below
  const Eigen::Index n = y.rows();
  const std::size_t C = static_cast<std::size_t>(y.cols());
  out.window_s = double(n - 1) * dt;
  // a pair with less than half a cycle in the window is a non-oscillatory term (a growing static
  // response is often fitted by such a pair): it is taken as a real pole with rate Re s
  stability::separate_slow_pairs(out.pencil, out.window_s);
  std::vector<stability::PencilMode> in_band;
  for (const auto& m : out.pencil.modes)
    if (m.frequency_hz >= band.first && m.frequency_hz <= band.second) in_band.push_back(m);
  out.pencil.modes = std::move(in_band);
  std::vector<double> rms(C);
  for (std::size_t k = 0; k < C; ++k)
    rms[k] = std::max(std::sqrt(y.col(static_cast<Eigen::Index>(k)).squaredNorm() / double(n)), 1e-300);
  // the rotors' forced harmonics: near a multiple of a base frequency, and undamped
  for (const auto& m : out.pencil.modes) {
    bool periodic = false;
    for (const double f0 : harmonics) {
      if (!(f0 > 0.0)) continue;
      const double n = std::max(1.0, std::round(m.frequency_hz / f0));
      periodic = periodic || (std::fabs(m.frequency_hz - n * f0) <= kHarmonicTolerance * n * f0 &&
                              std::fabs(m.damping_ratio) <= kHarmonicDamping);
    }
    out.mode_periodic.push_back(periodic);
  }
  // a mode's size: the rms over channels of its amplitude relative to the channel's rms; kept
  // above 1 % of the largest mode (the forced harmonics neither kept nor setting the scale)
  double amax = 0;
  for (std::size_t i = 0; i < out.pencil.modes.size(); ++i) {
    const auto& m = out.pencil.modes[i];
    double a = 0;
    for (std::size_t k = 0; k < C; ++k) a += std::pow(m.amplitude[k] / rms[k], 2);
    out.mode_size.push_back(std::sqrt(a / double(C)));
    if (!out.mode_periodic[i]) amax = std::max(amax, out.mode_size.back());
  }
  for (std::size_t i = 0; i < out.mode_size.size(); ++i)
    out.mode_kept.push_back(!out.mode_periodic[i] && out.mode_size[i] >= 0.01 * amax);
  // a real pole's size: the rms over the window of its term A e^(r t), relative to the channel's
  // rms, rms over channels; kept above 1 % of the signal
  for (const auto& r : out.pencil.real_poles) {
    double g = 0;  // mean of e^(2 r t) over the samples
    for (Eigen::Index i = 0; i < n; ++i) g += std::exp(std::min(2.0 * r.s * double(i) * dt, 700.0));
    g /= double(n);
    double a = 0;
    for (std::size_t k = 0; k < C; ++k) a += std::pow(r.amplitude[k] / rms[k], 2) * g;
    out.real_size.push_back(std::sqrt(a / double(C)));
    out.real_kept.push_back(out.real_size.back() >= 0.01);
    if (!out.real_kept.back()) continue;
    if (!out.leading_rate_per_s || r.s > *out.leading_rate_per_s) {
      out.leading_rate_per_s = r.s;
      out.leading_confidence = r.confidence;
    }
    if (r.s * out.window_s <= -0.05 && (!out.decay_rate_per_s || r.s > *out.decay_rate_per_s)) out.decay_rate_per_s = r.s;
  }
  out.diverging = out.leading_rate_per_s && *out.leading_rate_per_s * out.window_s >= 1.0;
  return out;
}

const char* whirl_name(double circularity) {
  if (circularity >= kWhirlNamed) return "forward";
  if (circularity <= -kWhirlNamed) return "backward";
  return "planar";
}

void check_sweep_window(const caseio::Case& c) {
  if (!c.has("sweep")) return;
  const double T = c.has("time.steps") ? c.real("time.dt") * double(c.integer("time.steps")) : c.real("time.duration");
  if (!(c.real("sweep.t_start") < T))
    c.fail("sweep.t_start", fmt::format("must be less than the simulated time, {} s", T));
  // the histories hold one row a step: the window needs 16 of them, the band its Nyquist frequency
  const double dt = c.real("time.dt");
  const double rows = std::floor((T - c.real("sweep.t_start")) / dt + 1e-9) + 1.0;
  if (rows < 16.0)
    c.fail("sweep.t_start", fmt::format("leaves {} samples of each run ({} s to {} s at dt = {} s); at least 16 "
                                        "are needed", rows, c.real("sweep.t_start"), T, dt));
  if (c.has("sweep.band") && !(c.reals("sweep.band")[0] < 0.5 / dt))
    c.fail("sweep.band", fmt::format("fmin = {} Hz is not below the histories' Nyquist frequency 1/(2 dt) = {} Hz",
                                     c.reals("sweep.band")[0], 0.5 / dt));
}

void check_sweep(const caseio::Case& c) {
  if (!c.has("sweep")) c.fail("sweep", "swirl sweep needs a 'sweep' section (speeds, monitor, t_start)");
  if (!c.has("wing.structure") && (c.has("wing") || !c.has("excitation")))
    c.fail("wing", "a time-domain flutter sweep needs a flexible wing ('wing.structure'), or an isolated propeller on "
                   "its pylon excited at the hub");
  if (!c.has("excitation")) c.fail("excitation", "a sweep needs an excitation to start the response");
  for (double v : c.reals("sweep.speeds")) check_run(c, v);  // each speed is a `swirl run` of this case
  check_sweep_window(c);
}

int run_sweep(const caseio::Case& c, const SweepSettings& s) {
  const auto wall0 = std::chrono::steady_clock::now();
  check_sweep(c);
  const std::vector<double>& speeds = c.reals("sweep.speeds");
  std::vector<std::string> cols;
  for (const auto& m : c.texts("sweep.monitor")) cols.push_back(column_of(m));
  const fs::path dir = c.text("output.dir");
  auto folder = [&](double v) { return dir / fmt::format("speed_{}", v); };  // shortest exact form

  // --- the runs
  const nlohmann::json this_case = as_run(c.to_json());
  std::map<pid_t, double> running;
  std::map<double, int> exit_code;
  std::size_t next = 0;
  std::optional<StopSignals> stop_signals(std::in_place);  // over the runs only
  // a stop signal: the runs in progress are stopped and waited for, then the sweep dies by the
  // signal itself (a shell loop over sweeps stops too); the speeds finished stay for a re-run
  auto stop_now = [&]() {
    const int sig = g_stop_signal;
    std::string stopped;
    for (const auto& [p, v] : running) {
      kill(p, SIGTERM);
      stopped += fmt::format("{}{} m/s", stopped.empty() ? "" : ", ", v);
    }
    for (const auto& [p, v] : running) waitpid(p, nullptr, 0);
    std::fflush(stdout);
    std::cerr << fmt::format("swirl: error: sweep: stopped by signal {} ({}); the runs in progress were stopped with "
                             "it ({}); the speeds finished are kept, and a re-run goes on from them\n",
                             sig, strsignal(sig), stopped.empty() ? "none" : stopped);
    stop_signals.reset();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    std::_Exit(128 + sig);
  };
  while (next < speeds.size() || !running.empty()) {
    if (g_stop_signal) stop_now();
    while (next < speeds.size() && static_cast<int>(running.size()) < s.jobs && !g_stop_signal) {
      const double v = speeds[next++];
      // a finished speed is kept only when this build ran this very case (the same file, --set
      // values and defaults); otherwise it runs again
      if (const auto done = finished_run(folder(v))) {
        const nlohmann::json& dc = done->the_case;
        const std::string d = dc.is_null() ? "" : !dc.is_object() ? "case" : first_difference(as_run(dc), this_case);
        const bool same_build = dc.is_null() || done->build == this_build();
        if (d.empty() && same_build) {
          exit_code[v] = 0;
          if (!s.quiet) std::cerr << fmt::format("sweep: {} m/s already done in {}\n", v, folder(v).string());
          continue;
        }
        if (!s.quiet) {
          if (!d.empty())
            std::cerr << fmt::format("sweep: {} m/s in {} was run with another case ('{}' differs); running it again\n",
                                     v, folder(v).string(), d);
          else
            std::cerr << fmt::format("sweep: {} m/s in {} was run by swirl {}, this is swirl {}; running it again\n", v,
                                     folder(v).string(), done->build.empty() ? "unrecorded" : done->build, this_build());
        }
      }
      if (!s.quiet) std::cerr << fmt::format("sweep: {} m/s started\n", v);
      try {
        running[launch(s, v, folder(v))] = v;
      } catch (...) {
        for (const auto& [p, sp] : running) kill(p, SIGTERM);
        for (const auto& [p, sp] : running) waitpid(p, nullptr, 0);
        throw;
      }
    }
    if (g_stop_signal) stop_now();
    if (running.empty()) break;
    int status = 0;
    pid_t pid = -1;
    // polled, so that a signal arriving between a check and a blocking wait is not missed
    while (!g_stop_signal) {
      pid = waitpid(-1, &status, WNOHANG);
      if (pid != 0 && !(pid < 0 && errno == EINTR)) break;
      const struct timespec nap = {0, 50'000'000};  // 50 ms
      nanosleep(&nap, nullptr);
    }
    if (g_stop_signal) stop_now();
    if (pid < 0) {
      for (const auto& [p, v] : running) kill(p, SIGTERM);
      throw RunError("sweep: waiting for a run failed");
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const double v = it->second;
    running.erase(it);
    exit_code[v] = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    if (!s.quiet) {
      if (exit_code[v] == 0)
        std::cerr << fmt::format("sweep: {} m/s done\n", v);
      else
        std::cerr << fmt::format("sweep: {} m/s FAILED (exit {}); see {}\n", v, exit_code[v],
                                 (folder(v) / "swirl.log").string());
    }
  }

  if (g_stop_signal) stop_now();
  stop_signals.reset();  // the analysis below is short: a signal there acts as usual

  // --- the matrix pencil on every completed speed
  // the rotors' blade-passage frequencies (blades x rev/s), whose multiples force the wing
  std::vector<double> harmonics;
  if (c.text("interaction") != "none")
    for (std::size_t i = 0; i < c.count("propellers"); ++i)
      harmonics.push_back(double(c.integer(fmt::format("propellers.{}.blades", i))) *
                          c.real(fmt::format("propellers.{}.rpm", i)) / 60.0);
  // the first propeller's spin about +x (counterclockwise seen from the front: about -x)
  const double spin_x = c.count("propellers") == 0 ? 0.0
                        : c.text("propellers.0.rotation") == "counterclockwise" ? -1.0 : 1.0;
  struct Found { double f, z, amp; };
  std::vector<double> done_speeds;
  std::vector<std::vector<Found>> modes_at;     // modes above 1 % of the largest amplitude
  std::vector<SpeedModes> readings;             // each done speed's matrix pencil and static divergence
  nlohmann::json failed = nlohmann::json::array();
  for (double v : speeds) {
    if (exit_code[v] != 0) {
      // the run's own status when it wrote one (a stopped run keeps its last good step), so that
      // a particle blow-up or a solver failure is not read as the structure's divergence
      nlohmann::json status = nullptr;
      try {
        std::ifstream in(folder(v) / "run.json");
        if (in) status = nlohmann::json::parse(in).value("status", std::string());
      } catch (const std::exception&) {
      }
      // no status of its own (it failed before writing its run.json): its error line from the log
      if (!status.is_string() || status.get<std::string>().empty() ||
          status.get<std::string>() == "failed before its first output") {
        std::ifstream log(folder(v) / "swirl.log");
        std::string line, last;
        while (std::getline(log, line))  // its error, not a warning before it
          if (line.rfind("swirl: error", 0) == 0 || line.rfind("swirl: internal error", 0) == 0) last = line;
        if (!last.empty()) status = last;
      }
      failed.push_back({{"speed_mps", v}, {"exit_code", exit_code[v]}, {"status", status}});
      continue;
    }
    const std::string hist = (folder(v) / "history.csv").string();
    try {
    const TimeHistory h = read_csv(hist);
    const int tcol = h.column("time_s", hist);
    Eigen::Index first = 0;
    while (first < h.data.rows() && h.data(first, tcol) < c.real("sweep.t_start") - 1e-12) ++first;
    const Eigen::Index n = h.data.rows() - first;
    if (n < 16) throw InputError(fmt::format("sweep.t_start leaves {} samples of the run; at least 16 are needed", n));
    Eigen::MatrixXd y(n, static_cast<Eigen::Index>(cols.size()));
    for (std::size_t k = 0; k < cols.size(); ++k)
      y.col(static_cast<Eigen::Index>(k)) = h.data.col(h.column(cols[k], hist)).segment(first, n);
    const double dt = uniform_step(h.data.col(tcol).segment(first, n), hist);
    SpeedModes sm =
        analyse_speed(y, dt, c.has("sweep.band") ? std::make_pair(c.reals("sweep.band")[0], c.reals("sweep.band")[1])
                                                 : std::make_pair(0.5, 0.4 / dt),
                      harmonics);
    // the first propeller's whirl in each mode: its hub's attitude read on the fit's poles
    if (spin_x != 0.0 && std::count(h.names.begin(), h.names.end(), "hub_pitch_rad") &&
        std::count(h.names.begin(), h.names.end(), "hub_yaw_rad")) {
      Eigen::MatrixXd hub(n, 2);
      hub.col(0) = h.data.col(h.column("hub_pitch_rad", hist)).segment(first, n);
      hub.col(1) = h.data.col(h.column("hub_yaw_rad", hist)).segment(first, n);
      const Eigen::MatrixXcd R = stability::residues_on_poles(hub, sm.pencil.poles_z);
      for (const auto& m : sm.pencil.modes) {
        const std::complex<double> zm = std::exp(m.s * dt);
        Eigen::Index best = 0;
        for (Eigen::Index k = 1; k < R.rows(); ++k)
          if (std::abs(sm.pencil.poles_z[static_cast<std::size_t>(k)] - zm) <
              std::abs(sm.pencil.poles_z[static_cast<std::size_t>(best)] - zm))
            best = k;
        sm.mode_whirl.push_back(stability::whirl_circularity(R(best, 0), R(best, 1), spin_x));
      }
    }
    const stability::PencilResult& r = sm.pencil;
    std::vector<Found> kept;
    for (std::size_t i = 0; i < r.modes.size(); ++i)
      if (sm.mode_kept[i]) kept.push_back({r.modes[i].frequency_hz, r.modes[i].damping_ratio, sm.mode_size[i]});
    readings.push_back(sm);
    done_speeds.push_back(v);
    modes_at.push_back(kept);
    } catch (const std::exception& e) {  // a history the matrix pencil cannot read
      failed.push_back({{"speed_mps", v}, {"error", e.what()}});
      if (!s.quiet) std::cerr << fmt::format("sweep: {} m/s: the matrix pencil failed: {}\n", v, e.what());
    }
  }
  // static divergence: the first diverging speed, and below it the highest speed without growth
  std::optional<std::size_t> first_div;
  for (std::size_t i = 0; i < done_speeds.size() && !first_div; ++i)
    if (readings[i].diverging) first_div = i;
  std::optional<std::size_t> div_low;  // the bracket's lower end
  if (first_div)
    for (std::size_t j = *first_div; j-- > 0 && !div_low;)
      if (!readings[j].leading_rate_per_s || *readings[j].leading_rate_per_s * readings[j].window_s < 0.05) div_low = j;
  // speeds [0, below) are used for flutter
  const std::size_t below = !first_div ? done_speeds.size() : div_low ? *div_low + 1 : 0;
  // flutter: the lowest pair of speeds where a mode (followed by its frequency, within 20 %)
  // goes from damped to growing
  std::optional<std::size_t> cross;
  Found fa{}, fb{};
  for (std::size_t i = 1; i < below && !cross; ++i)
    for (const Found& b : modes_at[i]) {
      if (!(b.z < 0)) continue;
      const Found* a = nullptr;
      for (const Found& m : modes_at[i - 1])
        if (std::fabs(m.f - b.f) <= kFollow * b.f && (!a || std::fabs(m.f - b.f) < std::fabs(a->f - b.f))) a = &m;
      if (a && a->z >= 0 && (!cross || b.z < fb.z)) {
        cross = i;
        fa = *a;
        fb = b;
      }
    }
  // the critical mode of each speed: a diverging speed's growing real pole; with a flutter
  // crossing, at its two speeds the crossing's modes, at the others the least damped mode within
  // the crossing's 20 % of the flutter mode's frequency (nearest in frequency when none is); else
  // the least damped. (Nearest in frequency alone picked a fragment of 2 % of the flutter mode's
  // amplitude at 165 m/s on the seed system, beside the flutter mode growing at -2.7 %.)
  std::string csv = "speed_mps,mode,frequency_hz,damping_ratio,amplitude,fit_residual,critical,rate_per_s,rotor_harmonic,"
                    "whirl_circularity\n";
  struct Crit { double v, f, z, rate; bool diverging; std::optional<double> whirl; };
  std::vector<Crit> crit;
  for (std::size_t s_i = 0; s_i < done_speeds.size(); ++s_i) {
    const SpeedModes& sm = readings[s_i];
    const auto& r = sm.pencil;
    int pick = -1;
    if (!sm.diverging)
      for (std::size_t i = 0; i < r.modes.size(); ++i) {
        if (!sm.mode_kept[i]) continue;
        const auto better = [&](std::size_t cand, int cur) {
          if (cur < 0) return true;
          const auto& A = r.modes[cand];
          const auto& B = r.modes[static_cast<std::size_t>(cur)];
          if (!cross) return A.damping_ratio < B.damping_ratio;
          if (s_i + 1 == *cross || s_i == *cross) {  // the crossing's own modes
            const double f = s_i == *cross ? fb.f : fa.f;
            return std::fabs(A.frequency_hz - f) < std::fabs(B.frequency_hz - f);
          }
          const bool inA = std::fabs(A.frequency_hz - fb.f) <= kFollow * fb.f;
          const bool inB = std::fabs(B.frequency_hz - fb.f) <= kFollow * fb.f;
          if (inA != inB) return inA;
          if (inA) return A.damping_ratio < B.damping_ratio;
          return std::fabs(A.frequency_hz - fb.f) < std::fabs(B.frequency_hz - fb.f);
        };
        if (better(i, pick)) pick = static_cast<int>(i);
      }
    const bool whirl = !sm.mode_whirl.empty();
    for (std::size_t i = 0; i < r.modes.size(); ++i)
      csv += fmt::format("{:.10g},{},{:.10g},{:.10g},{:.6g},{:.6g},{},{:.10g},{},{:.4f}\n", done_speeds[s_i], i + 1,
                         r.modes[i].frequency_hz, r.modes[i].damping_ratio, r.modes[i].amplitude[0], r.fit_residual,
                         int(i) == pick ? 1 : 0, r.modes[i].s.real(), sm.mode_periodic[i] ? 1 : 0,
                         whirl ? sm.mode_whirl[i] : 0.0);
    int number = static_cast<int>(r.modes.size());
    for (std::size_t i = 0; i < r.real_poles.size(); ++i) {
      if (!sm.real_kept[i] || !(r.real_poles[i].s * sm.window_s >= 1.0)) continue;  // growing real poles
      const bool critical = sm.diverging && r.real_poles[i].s == *sm.leading_rate_per_s;
      csv += fmt::format("{:.10g},{},0,-1,{:.6g},{:.6g},{},{:.10g},0,0\n", done_speeds[s_i], ++number,
                         r.real_poles[i].amplitude[0] * r.real_poles[i].sign[0], r.fit_residual, critical ? 1 : 0,
                         r.real_poles[i].s);
    }
    if (sm.diverging)
      crit.push_back({done_speeds[s_i], 0.0, -1.0, *sm.leading_rate_per_s, true, std::nullopt});
    else if (pick >= 0)
      crit.push_back({done_speeds[s_i], r.modes[static_cast<std::size_t>(pick)].frequency_hz,
                      r.modes[static_cast<std::size_t>(pick)].damping_ratio,
                      r.modes[static_cast<std::size_t>(pick)].s.real(), false,
                      whirl ? std::optional<double>(sm.mode_whirl[static_cast<std::size_t>(pick)]) : std::nullopt});
  }
  output::write_file_atomic(dir / "sweep.csv", csv);

  nlohmann::json fl;
  if (cross) {
    const double va = done_speeds[*cross - 1], vb = done_speeds[*cross];
    const double w = fa.z / (fa.z - fb.z);
    fl["flutter_speed_mps"] = va + w * (vb - va);
    fl["flutter_frequency_hz"] = fa.f + w * (fb.f - fa.f);
    fl["bracket"] = {va, vb};
    fl["mode"] = fmt::format("{:.3f} Hz (damping ratio {:.5f}) at {} m/s -> {:.3f} Hz ({:.5f}) at {} m/s", fa.f, fa.z,
                             va, fb.f, fb.z, vb);
  } else {
    fl["flutter_speed_mps"] = nullptr;
    fl["flutter_frequency_hz"] = nullptr;
    std::vector<Crit> used;  // the critical modes of the speeds used for flutter
    for (const auto& k : crit)
      if (below > 0 && k.v <= done_speeds[below - 1]) used.push_back(k);
    if (first_div && below == 0)
      fl["reason"] = fmt::format("the static response grows already at the lowest speed, {} m/s (static divergence at or "
                                 "below it)", done_speeds.front());
    else if (used.empty())
      fl["reason"] = done_speeds.empty() ? std::string("no speed gave a usable history")
                                         : std::string("no oscillatory mode found at the speeds used");
    else if (used.front().z < 0)
      fl["reason"] = fmt::format("already unstable at the lowest speed, {} m/s", used.front().v);
    else
      fl["reason"] = fmt::format("no mode's damping turns negative up to {} m/s{}", done_speeds[below - 1],
                                 first_div ? fmt::format(" (the speeds above it, where the static response grows, are "
                                                         "not used: static divergence, see divergence)")
                                           : std::string());
  }
  nlohmann::json div;
  std::optional<double> v_div;
  if (first_div) {
    const std::size_t hi = div_low ? *div_low + 1 : 0;
    div["bracket"] = div_low ? nlohmann::json{done_speeds[*div_low], done_speeds[hi]} : nlohmann::json{nullptr, done_speeds[hi]};
    div["first_diverging_speed_mps"] = done_speeds[*first_div];
    if (div_low) {
      // from the lower end's leading real pole; an offset (rate ~ 0, which hides the slow root) or
      // no real pole counts as 0, so that the estimate is then the lower end: conservative
      const auto& lo = readings[*div_low];
      const double ra = std::min(lo.leading_rate_per_s.value_or(0.0), 0.0), rb = *readings[hi].leading_rate_per_s;
      const double va = done_speeds[*div_low], vb = done_speeds[hi];
      v_div = va + (vb - va) * std::clamp(-ra / (rb - ra), 0.0, 1.0);
      div["divergence_speed_mps"] = *v_div;
      div["estimate"] = ra < 0.0 ? "the leading real pole's rate, linear between the bracket's ends"
                                 : "the bracket's lower end: its leading real pole is an offset or absent (rate 0; refine the speeds)";
    } else {
      div["divergence_speed_mps"] = nullptr;
      div["reason"] = fmt::format("the static response grows already at the lowest speed, {} m/s", done_speeds.front());
    }
    div["leading_rates"] = nlohmann::json::array();
    for (std::size_t i = div_low.value_or(0); i <= *first_div; ++i) {
      const auto& rd = readings[i];
      div["leading_rates"].push_back(
          {{"speed_mps", done_speeds[i]},
           {"leading_real_pole_rate_per_s", rd.leading_rate_per_s ? nlohmann::json(*rd.leading_rate_per_s) : nlohmann::json(nullptr)},
           {"confidence", rd.leading_rate_per_s ? nlohmann::json(rd.leading_confidence) : nlohmann::json(nullptr)},
           {"decaying_real_pole_rate_per_s", rd.decay_rate_per_s ? nlohmann::json(*rd.decay_rate_per_s) : nlohmann::json(nullptr)},
           {"window_s", rd.window_s}});
    }
  } else {
    div = nullptr;
    fl["divergence_reason"] =
        done_speeds.empty() ? std::string("no speed gave a usable history")
                            : fmt::format("no real pole grows by e over the window up to {} m/s{}", done_speeds.back(),
                                          failed.empty() ? std::string()
                                                         : std::string(" (some speeds failed, see failed_speeds: a "
                                                                       "diverging run may have stopped)"));
  }
  fl["divergence_speed_mps"] = v_div ? nlohmann::json(*v_div) : nlohmann::json(nullptr);
  fl["divergence"] = div;
  fl["critical"] = nlohmann::json::array();
  for (const auto& k : crit)
    fl["critical"].push_back({{"speed_mps", k.v}, {"frequency_hz", k.f}, {"damping_ratio", k.z}, {"rate_per_s", k.rate},
                              {"diverging", k.diverging},
                              {"whirl", k.whirl ? nlohmann::json(whirl_name(*k.whirl)) : nlohmann::json(nullptr)},
                              {"whirl_circularity", k.whirl ? nlohmann::json(*k.whirl) : nlohmann::json(nullptr)}});
  fl["failed_speeds"] = failed;
  output::write_file_atomic(dir / "flutter.json", fl.dump(2) + "\n");

  fmt::print("# time-domain flutter sweep of {} (matrix pencil on {} after t = {} s)\n", c.file(),
             fmt::join(cols, ", "), c.real("sweep.t_start"));
  fmt::print("{:>10} {:>14} {:>14}{}\n", "speed_mps", "frequency_hz", "damping_ratio",
             std::any_of(crit.begin(), crit.end(), [](const Crit& k) { return k.whirl.has_value(); }) ? "  whirl" : "");
  for (const auto& k : crit)
    if (k.diverging)
      fmt::print("{:>10.2f} {:>14} {:>14}  diverging: a real pole growing at {:.4g} /s\n", k.v, 0, -1, k.rate);
    else
      fmt::print("{:>10.2f} {:>14.4f} {:>14.5f}{}\n", k.v, k.f, k.z,
                 k.whirl ? fmt::format("  {} ({:+.2f})", whirl_name(*k.whirl), *k.whirl) : std::string());
  if (cross)
    fmt::print("flutter: {:.2f} m/s at {:.3f} Hz\n", fl["flutter_speed_mps"].get<double>(), fl["flutter_frequency_hz"].get<double>());
  else
    fmt::print("flutter: none ({})\n", fl["reason"].get<std::string>());
  if (first_div) {
    if (v_div)
      fmt::print("divergence: {:.2f} m/s (static; between {} and {} m/s, a real pole growing at {:.4g} /s at {} m/s)\n", *v_div,
                 done_speeds[*div_low], done_speeds[*div_low + 1], *readings[*div_low + 1].leading_rate_per_s,
                 done_speeds[*div_low + 1]);
    else
      fmt::print("divergence: at or below the lowest speed, {} m/s\n", done_speeds.front());
  }
  output::RunInfo info;
  info.command_line = s.command_line;
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  info.extra["jobs"] = s.jobs;
  info.extra["flutter"] = fl;
  output::write_run_json(dir, c, info);
  if (!failed.empty())
    throw RunError(fmt::format("{} of {} speeds failed (see flutter.json and each speed's swirl.log)", failed.size(), speeds.size()));
  return 0;
}

}  // namespace swirl::coupling
