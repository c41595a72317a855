#pragma once
// `swirl run` for aero-only cases: a wing with the vortex lattice (wing.aero_mesh.model:
// vortex_lattice) or with surface panels (panel, a thick airfoil) and its particle wake, at rest
// or in prescribed pitch and plunge, no structure and no propellers.
//
// Writes into output.dir:
//   history.csv  one row per step: time, forces and moments (G frame; moments about the root
//                quarter-chord point), lift / drag / side force relative to the free stream,
//                coefficients on the modelled half's planform area, particle count, motion
//   loads.csv    sectional loads of the last step, one row per strip
//   run.json     resolved case, version, wall time, threads, and the run's own facts
// A non-finite value stops the run with RunError (exit 1) after writing the output of the last
// good step.
#include "swirl/aero/panels.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/aero/uvlm.hpp"
#include "swirl/aero/wing.hpp"
#include "swirl/aero/fmm.hpp"

#include <nlohmann/json.hpp>

#include <memory>

#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl {

struct AeroRunSettings {
  bool quiet = false;
  std::string command_line;
};

/// The wing geometry and the lattice options of a case (shared with the coupled run).
aero::WingSpec wing_spec(const caseio::Case& c);
/// The mean-surface grid (vortex_lattice) or the closed thick grid (panel).
aero::SurfaceGrid wing_grid(const caseio::Case& c, const aero::WingSpec& spec);
/// The case's free stream at speed U (m/s), global axes: U at flow.alpha in the x-z plane,
/// U (cos alpha, 0, sin alpha). Every run and trim flies this one.
aero::Vec3 freestream(const caseio::Case& c, double U);
aero::UvlmOptions uvlm_options(const caseio::Case& c, long steps, int spanwise);
long step_count(const caseio::Case& c);
/// The lifting-line rotor options of propellers.<i> in free stream `freestream_G`: flow.density,
/// time.dt, wake.panel_rows, wake.core_radius (else the rotor's default), the rpm as the core's
/// nominal speed, flow.kinematic_viscosity; box and capacity are the caller's.
aero::RotorWakeOptions rotor_wake_options(const caseio::Case& c, std::size_t i, const aero::Vec3& freestream_G);
/// The induced-velocity evaluator of a case (wake.summation, wake.fmm_order, wake.fmm_check).
std::shared_ptr<const aero::InducedVelocity> induced_evaluator(const caseio::Case& c);
/// What run.json says of the evaluator: method, settings, last evaluation, sampled check.
nlohmann::json fast_summation_facts(const aero::InducedVelocity& ev);
/// With wake.fmm_check > 0: the sampled error on stderr (unless quiet).
void report_fast_check(const aero::InducedVelocity& ev, bool quiet);
/// The lattice model; a geometry it cannot use becomes an InputError naming the key.
aero::UvlmModel uvlm_model(const caseio::Case& c, const aero::SurfaceGrid& grid, const aero::UvlmOptions& o);

/// The surface-panel model (wing.aero_mesh.model: panel) on the thick grid of wing_grid.
aero::PanelModel panel_model(const caseio::Case& c, const aero::SurfaceGrid& thick, const aero::UvlmOptions& o);

/// Runs the case. Throws InputError (bad geometry, named by key) or RunError.
int run_aero(const caseio::Case& c, const AeroRunSettings& settings);

}  // namespace swirl
