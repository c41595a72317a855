#pragma once
// What `swirl run` asks of a case before it computes anything, in one place, so that
// `swirl check` (its default) and `swirl sweep` (at each of its speeds, before the first run) ask
// the same.
#include <optional>
#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

/// The checks of `swirl run` that go beyond the case's own rules (Case::parse) and that need no
/// model built: the combinations of keys the run's kind cannot fly (InputError naming the key:
/// a trim or an isolated propeller with interaction: none, a rotor at rest flown by blade
/// elements or lifting lines, an airfoil without a shipped polar where lifting lines or blade
/// elements need one, a trim thrust beyond the steady blade elements' largest at that speed,
/// a propeller disc that cuts through the wing), and the capabilities not landed yet (InputError saying so). The kind is
/// the one `swirl run` picks: a flexible wing (wing.structure), a propeller on its pylon excited
/// at the hub, an isolated propeller, or a rigid wing with or without propellers. `speed` in
/// place of flow.speed (a sweep's speeds replace it).
void check_run(const caseio::Case& c, std::optional<double> speed = std::nullopt);

/// The checks of `swirl trim` before it computes: trim.condition not none, a speed > 0, spinning
/// rotors, shipped polars, a reachable thrust, and what the build lacks (trim_missing).
void check_trim(const caseio::Case& c);

}  // namespace swirl::coupling
