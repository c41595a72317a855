#include "swirl/coupling/run_check.hpp"

#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/propeller_run.hpp"
#include "swirl/coupling/trim_command.hpp"

#include <fmt/format.h>

#include <optional>

namespace swirl::coupling {

namespace {

[[noreturn]] void not_landed(const std::string& command, const std::string& what) {
  throw InputError(fmt::format("'swirl {}' is not available yet: it needs {}, which this build does "
                               "not have (the case file itself is valid)", command, what));
}

// The propellers of a case as `swirl run` flies them: with interaction: none as masses (and
// gyroscopics) only, nothing to trim; otherwise by blade elements or lifting lines, which need a
// spinning rotor and a polar.
void check_propellers_flown(const caseio::Case& c) {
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
  }
}

// A wing's aerodynamics, rigid or flexible, at speed U: a free stream, and the lifting lines' polar.
void check_wing_flown(const caseio::Case& c, double U) {
  if (!(U > 0)) c.fail("flow.speed", "an aerodynamic run needs a positive free-stream speed");
  if (c.text("wing.aero_mesh.model") == "lifting_line") (void)shipped_polar(c, "wing.airfoil");
}

}  // namespace

void check_run(const caseio::Case& c, std::optional<double> speed) {
  const double U = speed ? *speed : c.real("flow.speed");
  if (c.has("wing.structure")) {  // a flexible wing, its propellers on their pylons
    check_wing_flown(c, U);
    check_propellers_flown(c);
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
    check_propellers_flown(c);
    return;
  }
  // a rigid wing, and its propellers on their hubs at rest
  check_wing_flown(c, U);
  check_propellers_flown(c);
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
  }
  // lifting lines trimmed in the wing's particle wake
  if (c.text("interaction") == "fully_coupled" && c.has("wing")) check_wing_flown(c, c.real("flow.speed"));
}

}  // namespace swirl::coupling
