// The `swirl` program: one command line over the whole solver.
//   exit 0  success
//   exit 2  bad input (case file, command line, data file); nothing computed or written
//   exit 1  failure during the run, with what, when and where; or an internal error
#include "bench.hpp"
#include "swirl/aero/errors.hpp"
#include "swirl/aero/wing.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/coupled_run.hpp"
#include "swirl/coupling/derivatives_command.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/matrix_pencil.hpp"
#include "swirl/coupling/modes_command.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/pk_command.hpp"
#include "swirl/coupling/propeller_run.hpp"
#include "swirl/coupling/run_check.hpp"
#include "swirl/coupling/schema.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/coupling/sweep_command.hpp"
#include "swirl/coupling/trim_command.hpp"
#include "swirl/coupling/time_history.hpp"
#include "swirl/coupling/version.hpp"
#include "swirl/multibody/structure.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <new>
#include <optional>
#include <string>
#include <vector>

namespace {


using swirl::InputError;

// glibc serves every block above its mmap threshold (128 KiB at first, adapting upwards) with a
// fresh mmap and returns it with munmap, and gives the top of the heap back above the trim
// threshold. A coupled step allocates and frees tens of such blocks (the FMM's target and gradient
// arrays, the panel system, state copies), and each came back as new pages: zero-filled by the
// kernel and faulted in again, a third of the wall time of a short fully coupled run (measured
// 26.4 / 25.3 s against 17.7 / 17.2 s with the thresholds raised, identical output). Heap blocks
// up to glibc's largest threshold (32 MiB on 64-bit) are reused instead; each arena keeps up to
// its peak heap (free blocks are not given back; nothing calls malloc_trim).
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
#endif
}

// Options shared by the commands that take a case file.
struct CaseArgs {
  std::string file;
  std::vector<std::string> sets;
  std::string out;
  int threads = 0;
  bool quiet = false;
  CLI::Option* out_option = nullptr;

  void attach(CLI::App* cmd) {
    cmd->add_option("CASE", file, "case file (YAML)")->required();
    cmd->add_option("--set", sets, "override one case value: key.path=value (repeatable)");
    out_option = cmd->add_option("--out", out, "output folder (replaces output.dir)");
    cmd->add_option("--threads", threads, "OpenMP threads")->check(CLI::Range(1, 1024));
    cmd->add_flag("-q,--quiet", quiet, "no progress on stderr");
  }

  swirl::caseio::Case load() const {
    std::vector<std::string> all = sets;
    if (out_option && out_option->count() > 0 && out.empty()) throw InputError("--out: has no value (give a folder)");
    if (!out.empty()) all.push_back("output.dir=" + out);
    if (threads > 0) omp_set_num_threads(threads);
    return swirl::caseio::Case::load(file, all);
  }
};

std::pair<double, double> parse_band(const std::string& text) {
  const auto colon = text.find(':');
  double a = 0, b = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t ia = 0, ib = 0;
    a = std::stod(text.substr(0, colon), &ia);
    b = std::stod(text.substr(colon + 1), &ib);
    if (ia != colon || ib != text.size() - colon - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw InputError(fmt::format("--band {}: expected FMIN:FMAX in Hz", text));
  }
  if (!(a >= 0 && b > a)) throw InputError(fmt::format("--band {}: needs 0 <= FMIN < FMAX", text));
  return {a, b};
}

struct MpeArgs {
  std::string file;
  std::vector<std::string> columns;
  std::string time_column;
  std::optional<double> t0, t1;
  std::optional<int> modes;
  std::string band;
  double threshold = 1e-6;
  double floor_factor = 5.0;
  double pencil = 1.0 / 3.0;
  bool json = false;
};

int run_mpe(const MpeArgs& a) {
  for (const auto& [name, v] : {std::pair{"--t0", a.t0}, std::pair{"--t1", a.t1}})
    if (v && !std::isfinite(*v)) throw InputError(fmt::format("{} {}: needs a finite time (s)", name, *v));
  if (a.t0 && a.t1 && !(*a.t1 > *a.t0))
    throw InputError(fmt::format("--t0 {} --t1 {}: needs t0 < t1", *a.t0, *a.t1));
  const swirl::TimeHistory h = swirl::read_csv(a.file);
  const int tcol = a.time_column.empty() ? 0 : h.column(a.time_column, a.file);
  std::vector<int> cols;
  for (const auto& c : a.columns) {
    const int idx = h.column(c, a.file);
    if (idx == tcol) throw InputError(fmt::format("{}: column '{}' is the time column", a.file, c));
    cols.push_back(idx);
  }
  const Eigen::VectorXd t_all = h.data.col(tcol);
  Eigen::Index first = 0, last = t_all.size();
  if (a.t0) while (first < last && t_all(first) < *a.t0 - 1e-12) ++first;
  if (a.t1) while (last > first && t_all(last - 1) > *a.t1 + 1e-12) --last;
  const Eigen::Index n = last - first;
  if (n < 2) throw InputError(fmt::format("{}: no samples between --t0 and --t1", a.file));
  const Eigen::VectorXd t = t_all.segment(first, n);
  const double dt = swirl::uniform_step(t, a.file);
  Eigen::MatrixXd y(n, static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) {
    y.col(static_cast<Eigen::Index>(c)) = h.data.col(cols[c]).segment(first, n);
    const double lo = y.col(static_cast<Eigen::Index>(c)).minCoeff();
    const double hi = y.col(static_cast<Eigen::Index>(c)).maxCoeff();
    if (!(hi - lo > 1e-14 * std::max({1.0, std::fabs(lo), std::fabs(hi)})))
      throw InputError(fmt::format("{}: column '{}' is constant in the window", a.file, a.columns[c]));
  }
  swirl::stability::PencilOptions opt;
  opt.modes = a.modes;
  opt.threshold = a.threshold;
  opt.floor_factor = a.floor_factor;
  opt.pencil_fraction = a.pencil;
  // the band filters the modes after the slow pairs are taken out (as swirl sweep does): a slow
  // pair below fmin is a real pole, not dropped
  std::optional<std::pair<double, double>> band;
  if (!a.band.empty()) band = parse_band(a.band);
  swirl::stability::PencilResult r;
  try {
    r = swirl::stability::matrix_pencil(y, dt, opt);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", a.file, e.what()));
  }
  // a pair with less than half a cycle in the window is a drift, not a mode (as swirl sweep takes it)
  swirl::stability::separate_slow_pairs(r, double(n - 1) * dt);
  if (band)
    std::erase_if(r.modes, [&](const swirl::stability::PencilMode& m) {
      return m.frequency_hz < band->first || m.frequency_hz > band->second;
    });
  if (a.json) {
    nlohmann::json j;
    j["modes"] = nlohmann::json::array();
    for (const auto& m : r.modes) {
      nlohmann::json jm;
      jm["frequency_hz"] = m.frequency_hz;
      jm["damped_frequency_hz"] = m.damped_frequency_hz;
      jm["damping_ratio"] = m.damping_ratio;
      jm["amplitude"] = m.amplitude[0];
      jm["phase_rad"] = m.phase_rad[0];
      jm["confidence"] = m.confidence;
      jm["pole_spread"] = m.pole_spread;
      for (std::size_t c = 0; c < cols.size(); ++c) {
        jm["amplitudes"][a.columns[c]] = m.amplitude[c];
        jm["phases_rad"][a.columns[c]] = m.phase_rad[c];
      }
      j["modes"].push_back(jm);
    }
    j["real_poles"] = nlohmann::json::array();
    for (const auto& rp : r.real_poles) {
      nlohmann::json jr;
      jr["rate_per_s"] = rp.s;
      jr["amplitude"] = rp.amplitude[0] * rp.sign[0];
      jr["confidence"] = rp.confidence;
      jr["pole_spread"] = rp.pole_spread;
      if (rp.pair_frequency_hz > 0) jr["pair_frequency_hz"] = rp.pair_frequency_hz;
      for (std::size_t c = 0; c < cols.size(); ++c) jr["amplitudes"][a.columns[c]] = rp.amplitude[c] * rp.sign[c];
      j["real_poles"].push_back(jr);
    }
    j["fit_residual"] = r.fit_residual;
    j["order"] = r.order;
    j["pencil"] = r.pencil;
    j["samples"] = n;
    j["dt_s"] = dt;
    j["t_first_s"] = t(0);
    j["columns"] = a.columns;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::string names;
  for (const auto& c : a.columns) names += (names.empty() ? "" : ", ") + c;
  fmt::print("# matrix pencil of {} [{}]: {} samples, dt = {:.6g} s, t = {:.6g} .. {:.6g} s\n", a.file,
             names, n, dt, t(0), t(n - 1));
  fmt::print("# order {} poles, pencil parameter {}, fit residual {:.3e}\n", r.order, r.pencil, r.fit_residual);
  fmt::print("# phase at t = {:.6g} s; amplitude in the column's unit\n", t(0));
  fmt::print("{:>4} {:>14} {:>14} {:>14} {:>10}", "mode", "frequency_hz", "damping_ratio",
             "damped_freq_hz", "confidence");
  for (const auto& c : a.columns) fmt::print(" {:>16} {:>12}", "amplitude[" + c + "]", "phase_rad");
  fmt::print("\n");
  int k = 1;
  for (const auto& m : r.modes) {
    fmt::print("{:>4} {:>14.6f} {:>14.6f} {:>14.6f} {:>10.3f}", k++, m.frequency_hz, m.damping_ratio,
               m.damped_frequency_hz, m.confidence);
    for (std::size_t c = 0; c < cols.size(); ++c) fmt::print(" {:>16.6e} {:>12.6f}", m.amplitude[c], m.phase_rad[c]);
    fmt::print("\n");
  }
  if (r.modes.empty()) fmt::print("# no oscillatory mode found\n");
  if (!r.real_poles.empty()) {
    fmt::print("# real poles (offsets, drifts, static divergence), y = A exp(rate (t - {:.6g} s)); rate > 0 grows;\n"
               "# pair_hz > 0: a pair with less than half a cycle in the window, taken as a real pole (A: its value "
               "at the start)\n", t(0));
    fmt::print("{:>4} {:>14} {:>10} {:>12}", "pole", "rate_per_s", "confidence", "pair_hz");
    for (const auto& c : a.columns) fmt::print(" {:>16}", "amplitude[" + c + "]");
    fmt::print("\n");
    int q = 1;
    for (const auto& rp : r.real_poles) {
      fmt::print("{:>4} {:>14.6f} {:>10.3f} {:>12.6g}", q++, rp.s, rp.confidence, rp.pair_frequency_hz);
      for (std::size_t c = 0; c < cols.size(); ++c) fmt::print(" {:>16.6e}", rp.amplitude[c] * rp.sign[c]);
      fmt::print("\n");
    }
  }
  return 0;
}

// A command that fails (exit 1, not bad input) leaves no earlier run standing for it in its output
// folder: the results it owns that an earlier run wrote are removed, and the earlier run.json is
// replaced by one saying this run failed (output.hpp). What it wrote itself before failing stays.
template <class F>
int guarded(const swirl::caseio::Case& c, const std::vector<std::string>& results, F&& command) {
  const std::filesystem::path dir = c.text("output.dir");
  const auto earlier = swirl::output::earlier_run_json(dir);
  const auto earlier_results = swirl::output::earlier_results(dir, results);
  try {
    return command();
  } catch (const swirl::InputError&) {
    throw;
  } catch (...) {
    const auto removed = swirl::output::remove_earlier_results(dir, earlier_results);
    swirl::output::replace_stale_run_json(dir, c.to_json(), earlier, removed);
    throw;
  }
}

// `swirl run`: the kind of run the case describes.
int run_one(const swirl::caseio::Case& c, bool quiet, const std::string& command_line) {
  // each run checks what swirl check asks too (coupling::check_run)
  if (c.has("wing.structure")) {
    swirl::coupling::CoupledRunSettings cs;
    cs.quiet = quiet;
    cs.command_line = command_line;
    return swirl::coupling::run_coupled(c, cs);
  }
  if (!c.has("wing") && c.has("excitation")) {
    swirl::coupling::PropellerRunSettings ps;
    ps.quiet = quiet;
    ps.command_line = command_line;
    return swirl::coupling::run_pylon(c, ps);
  }
  if (!c.has("wing") && c.count("propellers") > 0) {
    swirl::coupling::PropellerRunSettings ps;
    ps.quiet = quiet;
    ps.command_line = command_line;
    return swirl::coupling::run_propeller(c, ps);
  }
  // Case::parse holds a case to a wing or propellers: what is left is a rigid wing
  swirl::AeroRunSettings settings;
  settings.quiet = quiet;
  settings.command_line = command_line;
  return swirl::run_aero(c, settings);
}

int run(int argc, char** argv) {
  CLI::App app{"Swirl: mid-fidelity aeroelastic solver for wing-propeller systems.\n"
               "Exit codes: 0 success, 2 bad input (nothing computed), 1 failure during the run."};
  // a flag takes no value: --check-fast=3 or --quiet=no is an error, not a silent true or false
  app.option_defaults()->disable_flag_override();
  app.set_version_flag("--version", fmt::format("swirl {} (commit {})", swirl::version(), swirl::git_commit()));
  app.get_help_ptr()->disable_flag_override();
  app.require_subcommand(1);

  CaseArgs run_a, modes_a, trim_a, sweep_a, pk_a, check_a;
  auto* run_cmd = app.add_subcommand("run", "one time-domain simulation -> history.csv, loads.csv, run.json");
  run_a.attach(run_cmd);
  bool check_fast = false;
  run_cmd->add_flag("--check-fast", check_fast,
                    "also sum 64 targets of every fast-summation evaluation directly and report the "
                    "rms and largest error (sets wake.fmm_check = 64)");
  auto* modes_cmd = app.add_subcommand("modes", "structural modes with rotor spin -> modes.csv");
  modes_a.attach(modes_cmd);
  std::string rpm_range;
  auto* rpm_opt = modes_cmd->add_option("--rpm", rpm_range, "A:B:STEP rotor speeds for a Campbell diagram -> campbell.csv");
  auto* trim_cmd = app.add_subcommand("trim", "propeller collective for the trim condition -> trim.json");
  trim_a.attach(trim_cmd);
  auto* sweep_cmd = app.add_subcommand("sweep", "flutter sweep over speed -> sweep.csv, flutter.json");
  sweep_a.attach(sweep_cmd);
  int jobs = 1;
  sweep_cmd->add_option("-j,--jobs", jobs, "speeds run in parallel processes")->check(CLI::Range(1, 256));
  auto* pk_cmd = app.add_subcommand("pk", "frequency-domain p-k flutter -> pk.csv, pk.json");
  pk_a.attach(pk_cmd);
  swirl::coupling::PkArgs pk;
  pk_cmd->add_option("--speeds", pk.speeds, "A:B:STEP speeds in m/s");
  pk_cmd->add_option("--modes", pk.modes, "structural modes kept (default 12)")->check(CLI::Range(1, 1000));
  pk_cmd->add_flag("--finite-span", pk.finite_span, "lift slope 2 pi AR/(AR + 2) instead of 2 pi");
  pk_cmd->add_flag("--wing-alone", pk.wing_alone, "leave the propellers out (mass and aerodynamics)");
  pk_cmd->add_option("--derivatives", pk.derivatives,
                     "propeller whirl derivatives: quasi-steady (blade-element strip theory, default), bem "
                     "(quasi-steady blade-element momentum: induced flow, polar, losses, swirl) or identified "
                     "(forced motion of the blade-element / Pitt-Peters rotor at k = 0.1, 0.5, 1 at each speed)")
      ->check(CLI::IsMember({"quasi-steady", "bem", "identified"}));
  pk_cmd->add_flag("--whirl-map", pk.whirl_map, "pylon stiffness for neutral whirl stability -> whirl_map.csv");
  auto* ratios_opt = pk_cmd->add_option("--ratios", pk.ratios, "A:B:STEP yaw/pitch stiffness ratios for --whirl-map (default 0.2:2.0:0.1)");
  CaseArgs der_a;
  auto* der_cmd = app.add_subcommand("derivatives", "propeller whirl derivatives identified by forced harmonic motion -> derivatives.csv");
  der_a.attach(der_cmd);
  std::string der_k = "0.05:0.45:0.2";
  der_cmd->add_option("--k", der_k, "A:B:STEP reduced frequencies w R / U (default 0.05:0.45:0.2)");
  auto* check_cmd = app.add_subcommand("check", "validate a case file and print the resolved case (JSON)");
  check_a.attach(check_cmd);
  std::string check_for = "run";
  check_cmd->add_option("--for", check_for, "the command the case is for: run (default), sweep (run and the "
                                            "sweep's window), trim, or modes / pk / derivatives (the case's rules)")
      ->check(CLI::IsMember({"run", "sweep", "trim", "modes", "pk", "derivatives"}));

  MpeArgs mpe;
  auto* mpe_cmd = app.add_subcommand("mpe", "matrix pencil on a time history (CSV) -> table on stdout");
  mpe_cmd->add_option("FILE", mpe.file, "CSV file with a header row")->required();
  mpe_cmd->add_option("--column", mpe.columns, "channel(s) to analyse; several share the poles")->required();
  mpe_cmd->add_option("--time", mpe.time_column, "time column (default: the first column)");
  mpe_cmd->add_option("--t0", mpe.t0, "skip samples before this time (s)");
  mpe_cmd->add_option("--t1", mpe.t1, "skip samples after this time (s)");
  mpe_cmd->add_option("--modes", mpe.modes, "number of modes K to fit (order 2K); default: from the singular values")
      ->check(CLI::Range(1, 500));
  mpe_cmd->add_option("--band", mpe.band, "FMIN:FMAX in Hz: report modes in this band only");
  mpe_cmd->add_option("--threshold", mpe.threshold,
                      "automatic order: keep singular values above this fraction of the largest (default 1e-6)")
      ->check(CLI::Range(1e-15, 0.999));
  mpe_cmd->add_option("--floor", mpe.floor_factor,
                      "automatic order: and above this multiple of their median, the noise floor (default 5; 0: off)")
      ->check(CLI::Range(0.0, 1e6));
  mpe_cmd->add_option("--pencil", mpe.pencil, "pencil parameter as a fraction of the samples, 1/3 .. 1/2")
      ->check(CLI::Range(1.0 / 3.0 - 1e-9, 0.5 + 1e-9));
  mpe_cmd->add_flag("--json", mpe.json, "print JSON instead of a table");

  bool markdown = false;
  auto* schema_cmd = app.add_subcommand("schema", "every case key with type, unit, default and meaning");
  schema_cmd->add_flag("--markdown", markdown, "as a Markdown table");
  bool bench_json = false;
  auto* bench_cmd = app.add_subcommand("bench", "kernel, fast-summation and end-to-end benchmarks");
  bench_cmd->add_flag("--json", bench_json, "print JSON");
  std::string bench_case = SWIRL_SOURCE_DIR "/examples/wing_propeller.yaml";
  bench_cmd->add_option("--case", bench_case, "case for the structure benchmark (default: the seed example)");
  std::size_t bench_max = 1000000;
  bench_cmd->add_option("--max-particles", bench_max, "largest fast-summation case (default 1e6)")
      ->check(CLI::Range(std::size_t(10000), std::size_t(100000000)));
  bool bench_no_e2e = false;
  bench_cmd->add_flag("--no-end-to-end", bench_no_e2e, "skip the examples/wing_ar8.yaml run");

  // the subcommands' --help flags were made before the defaults reached them
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    if (CLI::Option* h = sub->get_help_ptr()) h->disable_flag_override();

  // an unknown command, named (CLI11 would only say that a subcommand is required)
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end())
      throw InputError(fmt::format("unknown command '{}'; expected one of: {}", argv[1], fmt::join(names, ", ")));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    // CLI11 says "quiet was given a disallowed flag override": name the flag as it is typed
    const std::string what = e.what();
    if (const auto at = what.find(" was given a disallowed flag override"); at != std::string::npos)
      throw InputError(fmt::format("--{} is a flag and takes no value (drop the '=...')", what.substr(0, at)));
    throw InputError(what);
  }

  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  if (*mpe_cmd) return run_mpe(mpe);
  if (*schema_cmd) {
    std::cout << (markdown ? swirl::caseio::schema_markdown() : swirl::caseio::schema_text());
    return 0;
  }
  if (*check_cmd) {
    const auto c = check_a.load();
    // the structure's own rules (section inertia, segment frequency scales, pylon inertia, ...),
    // for the cases whose run builds one, so that a case that passes the check starts
    if (c.has("wing.structure") || (!c.has("wing") && c.has("excitation"))) (void)swirl::coupling::build_structure(c);
    // and the wing's aerodynamic grid (degenerate panels, a thick body without a tip chord, ...)
    if (c.has("wing")) (void)swirl::wing_grid(c, swirl::wing_spec(c));
    // and what the command asks before it starts: a sweep runs `swirl run` at every speed
    if (check_for == "run") swirl::coupling::check_run(c);
    if (check_for == "sweep") swirl::coupling::check_sweep(c);  // and the matrix pencil's window
    if (check_for == "trim") swirl::coupling::check_trim(c);
    std::cout << c.to_json().dump(2) << "\n";
    return 0;
  }
  if (*bench_cmd) return swirl::app::run_bench(bench_json, bench_case, bench_max, !bench_no_e2e);
  if (*der_cmd) {
    const auto c = der_a.load();
    return guarded(c, {"derivatives.csv"}, [&] { return swirl::coupling::run_derivatives(c, der_k, command_line, der_a.quiet); });
  }
  if (*run_cmd) {
    if (check_fast) run_a.sets.push_back("wake.fmm_check=64");
    const auto c = run_a.load();
    return guarded(c, {"history.csv", "loads.csv"}, [&] { return run_one(c, run_a.quiet, command_line); });
  }
  if (*modes_cmd) {
    if (rpm_opt->count() > 0 && rpm_range.empty()) throw swirl::InputError("--rpm: has no value (give A:B:STEP)");
    const auto c = modes_a.load();
    return guarded(c, {"modes.csv", "campbell.csv"},
                   [&] { return swirl::coupling::run_modes(c, rpm_range, command_line, modes_a.quiet); });
  }
  if (*trim_cmd) {
    const auto c = trim_a.load();
    return guarded(c, {"trim.json"}, [&] { return swirl::coupling::run_trim(c, command_line, trim_a.quiet); });
  }
  if (*sweep_cmd) {
    const auto c = sweep_a.load();
    swirl::coupling::SweepSettings ss;
    ss.jobs = jobs;
    ss.threads = sweep_a.threads;
    ss.case_file = sweep_a.file;
    ss.sets = sweep_a.sets;
    if (!sweep_a.out.empty()) ss.sets.push_back("output.dir=" + sweep_a.out);
    ss.command_line = command_line;
    ss.quiet = sweep_a.quiet;
    return swirl::coupling::run_sweep(c, ss);
  }
  if (*pk_cmd) {
    if (ratios_opt->count() > 0 && !pk.whirl_map)
      throw swirl::InputError("--ratios is for --whirl-map (the yaw/pitch stiffness ratios of the whirl map)");
    const auto c = pk_a.load();
    pk.command_line = command_line;
    pk.quiet = pk_a.quiet;
    return guarded(c, {"pk.csv", "pk.json", "whirl_map.csv"}, [&] { return swirl::coupling::run_pk(c, pk); });
  }
  throw std::logic_error("no command handled");
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory();
  try {
    return run(argc, argv);
  } catch (const swirl::InputError& e) {
    std::fflush(stdout);
    std::cerr << "swirl: error: " << e.what() << "\n";
    return 2;
  } catch (const swirl::RunError& e) {
    std::fflush(stdout);
    std::cerr << "swirl: error: " << e.what() << "\n";
    return 1;
  } catch (const swirl::aero::NonFiniteError& e) {  // a model failure no command caught itself
    std::fflush(stdout);
    std::cerr << "swirl: error: " << e.what() << "\n";
    return 1;
  } catch (const swirl::multibody::SolveError& e) {
    std::fflush(stdout);
    std::cerr << "swirl: error: " << e.what() << "\n";
    return 1;
  } catch (const swirl::aero::ConvergenceError& e) {
    std::fflush(stdout);
    std::cerr << "swirl: error: " << e.what() << "\n";
    return 1;
  } catch (const swirl::aero::GeometryError& e) {  // the surface degenerate during the run (its wake)
    std::fflush(stdout);
    std::cerr << "swirl: error: during the run: " << e.what() << " (key '" << e.key() << "')\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::fflush(stdout);
    std::cerr << "swirl: error: out of memory: the case needs more memory than this machine gives the run (a "
                 "coarser mesh, fewer steps or particles, or a larger machine); outputs written before are kept\n";
    return 1;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::cerr << "swirl: internal error: " << e.what() << " (this is a bug in swirl; please report it)\n";
    return 1;
  }
}
