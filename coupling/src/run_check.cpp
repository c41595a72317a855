#include "swirl/coupling/run_check.hpp"

#include "swirl/aero/wing.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/propeller_run.hpp"
#include "swirl/coupling/trim_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <unistd.h>

namespace swirl::coupling {

namespace {

[[noreturn]] void not_landed(const std::string& command, const std::string& what) {
  throw InputError(fmt::format("'swirl {}' is not available yet: it needs {}, which this build does "
                               "not have (the case file itself is valid)", command, what));
}

// The propellers of a case as `swirl run` flies them: with interaction: none as masses (and
// gyroscopics) only, nothing to trim; otherwise by blade elements or lifting lines, which need a
// spinning rotor and a polar; a thrust trim, a thrust the blade elements can give at speed U.
void check_propellers_flown(const caseio::Case& c, double U) {
  const std::string inter = c.text("interaction"), trim = c.text("trim.condition");
  const std::size_t n = c.count("propellers");
  if (n == 0) return;
  if (inter == "none") {
    if (trim != "none")
      c.fail("trim.condition", fmt::format("is {}, but interaction: none flies no propeller aerodynamics to trim "
                                           "(interaction: hybrid or fully_coupled, or trim.condition: none)", trim));
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::string p = fmt::format("propellers.{}", i);
    if (!(c.real(p + ".rpm") > 0))
      c.fail(p + ".rpm", fmt::format("must be > 0: interaction: {} flies the propeller by its aerodynamics, "
                                     "which needs a spinning rotor", inter));
    (void)shipped_polar(c, p + ".airfoil");
    if (trim == "thrusting")
      check_thrust_reachable(c, rotor_from_case(c, i), U, c.real(p + ".rpm") * 2.0 * std::numbers::pi / 60.0,
                             c.real("flow.density"));
  }
}

// A flown propeller's disc at rest, the blades' largest chord thick, may not cut through the wing. The
// hub as structure_spec places it: pivot_ahead ahead of the elastic axis (a flexible wing) or of
// the section's quarter chord (a rigid one), the rotor plane hub_ahead further ahead, the shaft
// along x.
void check_discs_clear_wing(const caseio::Case& c) {
  // propellers as masses and gyroscopics only (interaction: none) have no blades in the flow
  if (c.count("propellers") == 0 || c.text("interaction") == "none") return;
  const aero::WingSpec spec = wing_spec(c);
  const double b = c.real("wing.semi_span");
  for (std::size_t i = 0; i < c.count("propellers"); ++i) {
    const std::string p = fmt::format("propellers.{}", i);
    const double yh = c.real(p + ".span_fraction") * b, R = c.real(p + ".radius");
    double xp = 0.0, zh = 0.0;
    const aero::WingSection sh = aero::section_at(spec, yh);
    if (c.has("wing.structure")) {
      // (the beam's own rules, a constant chord among them, come when the structure is built)
      xp = sh.x_le + c.real("wing.structure.elastic_axis") * sh.chord;
    } else {
      xp = sh.x_le + 0.25 * sh.chord * std::cos(sh.twist_rad);
      zh = sh.z_le - 0.25 * sh.chord * std::sin(sh.twist_rad);
    }
    const double xh = xp - c.real(p + ".pivot_ahead") - c.real(p + ".hub_ahead");
    double half = 0.0;  // the blades' axial half-thickness, at most half their chord
    for (const auto& row : c.table(p + ".chord")) half = std::max(half, 0.5 * row[1]);
    const double y0 = std::max(0.0, yh - R), y1 = std::min(b, yh + R);
    constexpr int samples = 64;
    for (int k = 0; k <= samples && y0 <= y1; ++k) {
      const double y = y0 + (y1 - y0) * k / samples;
      const aero::WingSection s = aero::section_at(spec, y);
      const double xle = s.x_le, xte = s.x_le + s.chord * std::cos(s.twist_rad);
      const double za = s.z_le, zb = s.z_le - s.chord * std::sin(s.twist_rad);
      const double dz = std::sqrt(std::max(0.0, R * R - (y - yh) * (y - yh)));
      const bool in_x = xh + half > std::min(xle, xte) && xh - half < std::max(xle, xte);
      const bool in_z = std::max(za, zb) > zh - dz && std::min(za, zb) < zh + dz;
      if (in_x && in_z)
        c.fail(p + ".hub_ahead",
               fmt::format("the rotor disc (plane x = {:.4g} m, radius {} m, blades {} m thick) cuts through the wing at "
                           "y = {:.4g} m, whose chord spans x = {:.4g} to {:.4g} m: move the rotor plane ahead of the "
                           "leading edge (pivot_ahead, hub_ahead)",
                           xh, R, 2.0 * half, y, std::min(xle, xte), std::max(xle, xte)));
    }
  }
}

// A wing's aerodynamics, rigid or flexible, at speed U: a free stream, and the lifting lines' polar.
void check_wing_flown(const caseio::Case& c, double U) {
  if (!(U > 0)) c.fail("flow.speed", "an aerodynamic run needs a positive free-stream speed");
  // the coefficients divide by the dynamic pressure: it must not underflow to zero
  const double q = 0.5 * c.real("flow.density") * U * U;
  if (!(q >= std::numeric_limits<double>::min()))
    c.fail("flow.speed", fmt::format("{} m/s gives a dynamic pressure 0.5 rho U^2 = {} Pa that underflows the "
                                     "arithmetic (the coefficients divide by it)", U, q));
  // a step's free-stream travel beyond the particle box sheds the wake straight out of it (and at
  // time.dt = 1e300 left the wake panels non-finite: a singular surface system at step 0)
  const double travel = U * c.real("time.dt");
  if (c.boolean("wake.particles") && !(travel < c.real("wake.box_length")))
    c.fail("time.dt", fmt::format("{} s at {} m/s is {:.4g} m of free-stream travel a step, not less than "
                                  "wake.box_length = {} m, beyond which the wake is deleted: take a smaller time.dt",
                                  c.real("time.dt"), U, travel, c.real("wake.box_length")));
  const std::string model = c.text("wing.aero_mesh.model");
  if (model == "lifting_line") (void)shipped_polar(c, "wing.airfoil");
  // the surface's dense influence matrix and its factorisation (panels: the sources' matrix too),
  // a lower bound of the memory the run takes, against the machine's
  if (model != "lifting_line") {
    const double n = double(c.integer("wing.aero_mesh.spanwise")) * double(c.integer("wing.aero_mesh.chordwise")) *
                     (model == "panel" ? 2.0 : 1.0);
    const double need = (model == "panel" ? 3.0 : 2.0) * n * n * sizeof(double);
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && page > 0 && need > double(pages) * double(page))
      c.fail("wing.aero_mesh.spanwise",
             fmt::format("{:.0f} {} and their dense influence matrices need at least {:.1f} GiB, more than this "
                         "machine's {:.1f} GiB of memory: take fewer spanwise or chordwise panels", n,
                         model == "panel" ? "panels" : "lattice rings", need / 1073741824.0,
                         double(pages) * double(page) / 1073741824.0));
  }
}

}  // namespace

void check_run(const caseio::Case& c, std::optional<double> speed) {
  const double U = speed ? *speed : c.real("flow.speed");
  if (c.has("wing.structure")) {  // a flexible wing, its propellers on their pylons
    check_wing_flown(c, U);
    check_discs_clear_wing(c);
    check_propellers_flown(c, U);
    return;
  }
  if (!c.has("wing")) {
    // a propeller on its pylon excited at the hub: Case::parse holds it to one propeller with its
    // hinges and a propeller model
    if (!c.has("excitation")) {
      const std::string why = propeller_run_missing(c);
      if (!why.empty()) not_landed("run", why);
      if (c.text("interaction") == "none")
        c.fail("interaction", "is none: an isolated propeller is flown by blade elements with Pitt-Peters inflow "
                              "(hybrid) or by lifting lines with their particle wake (fully_coupled)");
    }
    check_propellers_flown(c, U);
    return;
  }
  // a rigid wing, and its propellers on their hubs at rest
  check_wing_flown(c, U);
  check_discs_clear_wing(c);
  check_propellers_flown(c, U);
  if (c.count("propellers") > 0 && c.text("interaction") != "none" &&
      (c.has("wing.motion.pitch") || c.has("wing.motion.plunge")))
    c.fail("wing.motion", "a prescribed wing motion with propellers: in an aero-only run the propellers stay on "
                          "their hubs at rest (give the wing a structure, or leave the motion out)");
}

void check_trim(const caseio::Case& c) {
  const std::string cond = c.text("trim.condition");
  if (cond == "none") c.fail("trim.condition", "is none: there is nothing to trim (windmilling or thrusting)");
  const std::string why = trim_missing(c);
  if (!why.empty()) not_landed("trim", why);
  if (!(c.real("flow.speed") > 0)) c.fail("flow.speed", "trim needs a freestream speed > 0");
  for (std::size_t i = 0; i < c.count("propellers"); ++i) {
    const std::string p = fmt::format("propellers.{}", i);
    if (!(c.real(p + ".rpm") > 0)) c.fail(p + ".rpm", "trim needs a spinning rotor");
    (void)shipped_polar(c, p + ".airfoil");
    check_thrust_reachable(c, rotor_from_case(c, i), c.real("flow.speed"), c.real(p + ".rpm") * 2.0 * std::numbers::pi / 60.0,
                           c.real("flow.density"));
  }
  // lifting lines trimmed in the wing's particle wake
  if (c.text("interaction") == "fully_coupled" && c.has("wing")) check_wing_flown(c, c.real("flow.speed"));
  if (c.has("wing")) check_discs_clear_wing(c);
}

}  // namespace swirl::coupling
