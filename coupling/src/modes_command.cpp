#include "swirl/coupling/modes_command.hpp"

#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/ranges.hpp"
#include "swirl/coupling/structure_from_case.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace swirl::coupling {

namespace {

constexpr std::size_t kTableModes = 12;  // modes printed, and per rpm in campbell.csv

std::string csv_text(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

}  // namespace

int run_modes(const caseio::Case& c, const std::string& rpm_range, const std::string& command_line, bool quiet) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> rpms = rpm_range.empty() ? std::vector<double>{} : parse_range(rpm_range, "--rpm", "rev/min", true);
  if (!rpms.empty() && c.count("propellers") == 0)
    throw InputError(fmt::format("{}: --rpm needs at least one propeller in the case", c.file()));
  const auto model = build_structure(c);
  if (model->free_dofs() == 0)
    throw InputError(fmt::format("{}: nothing to analyse: no wing structure and no pylon hinges", c.file()));
  const multibody::ModesResult r = multibody::modes(*model, model->initial_state());
  const std::filesystem::path dir = c.text("output.dir");

  std::string csv = "mode,frequency_hz,damping_ratio,description\n";
  for (std::size_t i = 0; i < r.modes.size(); ++i)
    csv += fmt::format("{},{:.10g},{:.10g},{}\n", i + 1, r.modes[i].frequency_hz, r.modes[i].damping_ratio,
                       csv_text(r.modes[i].description));
  output::write_file_atomic(dir / "modes.csv", csv);

  const double dt = c.real("time.dt");
  fmt::print("# structural modes of {} about the undeformed state, rotors spinning at the case rpm\n", c.file());
  fmt::print("# {} free coordinates; {} oscillatory modes ({} overdamped left out); highest undamped "
             "frequency without spin {:.1f} Hz (what sizes the sub-steps); stepping: {} fixed sub-steps of {:.3g} us per time step of {:g} s\n",
             model->free_dofs(), r.modes.size(), r.overdamped, model->omega_max() / (2 * M_PI),
             model->substeps(dt), 1e6 * dt / model->substeps(dt), dt);
  fmt::print("{:>4}  {:>12}  {:>13}  {}\n", "mode", "frequency_hz", "damping_ratio", "description");
  for (std::size_t i = 0; i < std::min(kTableModes, r.modes.size()); ++i)
    fmt::print("{:>4}  {:>12.4f}  {:>13.5f}  {}\n", i + 1, r.modes[i].frequency_hz, r.modes[i].damping_ratio,
               r.modes[i].description);
  if (r.modes.size() > kTableModes)
    fmt::print("# {} more modes in {}\n", r.modes.size() - kTableModes, (dir / "modes.csv").string());

  if (!rpms.empty()) {
    std::string camp = "rpm,mode,frequency_hz,damping_ratio,description\n";
    for (const double rpm : rpms) {
      StructureOptions opt;
      opt.rpm = rpm;
      const auto m = build_structure(c, opt);
      const multibody::ModesResult rr = multibody::modes(*m, m->initial_state());
      for (std::size_t i = 0; i < std::min(kTableModes, rr.modes.size()); ++i)
        camp += fmt::format("{:g},{},{:.10g},{:.10g},{}\n", rpm, i + 1, rr.modes[i].frequency_hz,
                            rr.modes[i].damping_ratio, csv_text(rr.modes[i].description));
      if (!quiet) fmt::print(stderr, "swirl modes: {:g} rpm done\n", rpm);
    }
    output::write_file_atomic(dir / "campbell.csv", camp);
    fmt::print("# Campbell data ({} speeds, first {} modes each) in {}\n", rpms.size(), kTableModes,
               (dir / "campbell.csv").string());
  }

  if (rpms.empty()) {
    // an earlier --rpm's Campbell data would sit beside this run.json
    std::error_code ec;
    if (!std::filesystem::remove(dir / "campbell.csv", ec) && ec)
      throw RunError(fmt::format("cannot remove the earlier {}: {}", (dir / "campbell.csv").string(), ec.message()));
  }

  output::RunInfo info;
  info.command_line = command_line;
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.extra["command"] = "modes";
  info.extra["free_coordinates"] = model->free_dofs();
  info.extra["omega_max_rad_s"] = model->omega_max();
  info.extra["substeps_per_time_step"] = model->substeps(dt);
  info.extra["substep_s"] = dt / model->substeps(dt);
  info.extra["modes"] = r.modes.size();
  if (!rpms.empty()) info.extra["rpm"] = rpms;
  output::write_run_json(dir, c, info);
  return 0;
}

}  // namespace swirl::coupling
