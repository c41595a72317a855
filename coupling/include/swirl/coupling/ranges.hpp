#pragma once
// Command-line ranges "A:B:STEP" (--rpm, --speeds, --ratios).
#include <string>
#include <vector>

namespace swirl::coupling {

/// "A:B:STEP" -> A, A + STEP, ..., and B itself (the last step is shorter when STEP does not
/// divide B - A). Needs A <= B (A < B unless allow_single), STEP > 0,
/// A >= 0, at most 10000 values; otherwise InputError naming `option` and the unit.
std::vector<double> parse_range(const std::string& text, const std::string& option,
                                const std::string& unit, bool allow_single);

}  // namespace swirl::coupling
