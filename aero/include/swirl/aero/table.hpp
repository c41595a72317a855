#pragma once
// Tabulated functions: linear interpolation, clamped to the end values outside the table.
#include <cstddef>
#include <vector>

namespace swirl::aero {

/// y(xi) from the table (x strictly increasing, same size as y, not empty), linear between the
/// points and constant beyond the ends.
inline double interpolate_clamped(const std::vector<double>& x, const std::vector<double>& y, double xi) {
  if (xi <= x.front()) return y.front();
  if (xi >= x.back()) return y.back();
  std::size_t i = 1;
  while (x[i] < xi) ++i;
  const double t = (xi - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + t * (y[i] - y[i - 1]);
}

}  // namespace swirl::aero
