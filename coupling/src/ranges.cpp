#include "swirl/coupling/ranges.hpp"

#include "swirl/coupling/errors.hpp"

#include <fmt/format.h>

#include <cmath>

namespace swirl::coupling {

std::vector<double> parse_range(const std::string& text, const std::string& option,
                                const std::string& unit, bool allow_single) {
  double v[3] = {0, 0, 0};
  std::size_t start = 0;
  const std::string expected = fmt::format("{} {}: expected A:B:STEP in {}", option, text, unit);
  for (int k = 0; k < 3; ++k) {
    const std::size_t colon = k < 2 ? text.find(':', start) : text.size();
    if (colon == std::string::npos) throw InputError(expected);
    const std::string part = text.substr(start, colon - start);
    std::size_t used = 0;
    try {
      v[k] = std::stod(part, &used);
    } catch (const std::exception&) {
      used = std::string::npos;
    }
    if (part.empty() || used != part.size() || !std::isfinite(v[k])) throw InputError(expected);
    start = colon + 1;
  }
  if (!(v[0] >= 0 && (allow_single ? v[1] >= v[0] : v[1] > v[0]) && v[2] > 0))
    throw InputError(fmt::format("{} {}: needs 0 <= A {} B and STEP > 0 ({} must increase)", option, text,
                                 allow_single ? "<=" : "<", unit));
  if ((v[1] - v[0]) / v[2] > 10000) throw InputError(fmt::format("{} {}: more than 10000 values", option, text));
  std::vector<double> r;
  const double tol = 1e-12 * (std::abs(v[1]) + v[2]);
  for (int i = 0; v[0] + i * v[2] <= v[1] + tol; ++i) r.push_back(v[0] + i * v[2]);
  // the range ends at B: a STEP that does not divide B - A ends with a shorter last step
  if (r.back() < v[1] - tol) r.push_back(v[1]);
  return r;
}

}  // namespace swirl::coupling
