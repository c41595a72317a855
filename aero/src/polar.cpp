#include "swirl/aero/polar.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

namespace swirl::aero {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

[[noreturn]] void fail(const std::string& where, const std::string& msg) {
  throw PolarError(where + ": " + msg);
}

// Checks one block: finite values, alpha strictly increasing over exactly [-180, 180] deg.
void check_block(const PolarBlock& b, const std::string& where) {
  const std::size_t n = b.alpha_rad.size();
  std::string re = b.reynolds > 0 ? " (reynolds " + std::to_string(b.reynolds) + ")" : "";
  if (n < 2) fail(where, "a block needs at least two rows" + re);
  if (b.cl.size() != n || b.cd.size() != n || b.cm.size() != n)
    fail(where, "alpha, cl, cd and cm have different lengths" + re);
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(b.alpha_rad[i]) || !std::isfinite(b.cl[i]) || !std::isfinite(b.cd[i]) ||
        !std::isfinite(b.cm[i]))
      fail(where, "non-finite value at row " + std::to_string(i + 1) + " of the block" + re);
  const double tol = 1e-9;
  if (std::abs(b.alpha_rad.front() + pi) > tol || std::abs(b.alpha_rad.back() - pi) > tol) {
    std::ostringstream m;
    m << "alpha_deg must span -180 to 180 deg, the block" << re << " covers "
      << b.alpha_rad.front() / deg << " to " << b.alpha_rad.back() / deg << " deg";
    fail(where, m.str());
  }
}

}  // namespace

Polar Polar::read_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw PolarError(path + ": cannot open the polar file");
  return parse_csv(f, path);
}

Polar Polar::parse_csv(std::istream& in, const std::string& name) {
  enum Col { alpha = 0, cl, cd, cm, reynolds, ncols };
  static const std::array<const char*, ncols> names = {"alpha_deg", "cl", "cd", "cm", "reynolds"};
  std::array<int, ncols> index;
  index.fill(-1);
  bool have_header = false;
  std::size_t width = 0;
  std::vector<PolarBlock> blocks;
  std::vector<int> block_line;  // first line of each block, for messages
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = name + ":" + std::to_string(lineno);
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split(t);
    if (!have_header) {
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const auto it = std::find(names.begin(), names.end(), cells[c]);
        if (it == names.end())
          fail(where, "unknown column '" + cells[c] +
                          "' (expected alpha_deg, cl, cd, cm and optionally reynolds)");
        const auto k = static_cast<std::size_t>(it - names.begin());
        if (index[k] >= 0) fail(where, "column '" + cells[c] + "' appears twice");
        index[k] = static_cast<int>(c);
      }
      for (int k = alpha; k <= cm; ++k)
        if (index[static_cast<std::size_t>(k)] < 0)
          fail(where, std::string("missing column '") + names[static_cast<std::size_t>(k)] +
                          "' in the header");
      width = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != width)
      fail(where, "expected " + std::to_string(width) + " values, found " +
                      std::to_string(cells.size()));
    std::array<double, ncols> v{};
    for (std::size_t k = 0; k < ncols; ++k) {
      if (index[k] < 0) continue;
      const std::string& s = cells[static_cast<std::size_t>(index[k])];
      char* end = nullptr;
      errno = 0;
      const double x = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(x))
        fail(where, std::string(names[k]) + ": '" + s + "' is not a finite number");
      v[k] = x;
    }
    if (index[reynolds] >= 0 && !(v[reynolds] > 0))
      fail(where, "reynolds must be > 0");
    if (v[cd] < 0) fail(where, "cd must be >= 0");
    const double re = index[reynolds] >= 0 ? v[reynolds] : 0.0;
    if (blocks.empty() || blocks.back().reynolds != re) {
      if (!blocks.empty() && !(re > blocks.back().reynolds))
        fail(where, "Reynolds blocks must be contiguous and in increasing order (" +
                        std::to_string(re) + " after " + std::to_string(blocks.back().reynolds) +
                        ")");
      blocks.push_back(PolarBlock{re, {}, {}, {}, {}});
      block_line.push_back(lineno);
    }
    PolarBlock& b = blocks.back();
    const double a = v[alpha] * deg;
    if (!b.alpha_rad.empty() && !(a > b.alpha_rad.back()))
      fail(where, "alpha_deg must increase strictly within a block (" +
                      std::to_string(v[alpha]) + " after " +
                      std::to_string(b.alpha_rad.back() / deg) + ")");
    b.alpha_rad.push_back(a);
    b.cl.push_back(v[cl]);
    b.cd.push_back(v[cd]);
    b.cm.push_back(v[cm]);
  }
  if (!have_header) fail(name, "no header line (expected alpha_deg,cl,cd,cm)");
  if (blocks.empty()) fail(name, "no data rows after the header");
  for (std::size_t i = 0; i < blocks.size(); ++i)
    check_block(blocks[i], name + ":" + std::to_string(block_line[i]));
  Polar p;
  p.blocks_ = std::move(blocks);
  p.name_ = name;
  return p;
}

Polar Polar::from_blocks(std::vector<PolarBlock> blocks, const std::string& name) {
  if (blocks.empty()) fail(name, "no blocks");
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    check_block(blocks[i], name + ": block " + std::to_string(i + 1));
    if (i > 0 && !(blocks[i].reynolds > blocks[i - 1].reynolds))
      fail(name, "Reynolds blocks must be in increasing order");
  }
  Polar p;
  p.blocks_ = std::move(blocks);
  p.name_ = name;
  return p;
}

namespace {

// Linear interpolation in alpha within one block; alpha already in [-pi, pi].
PolarCoefficients block_at(const PolarBlock& b, double a) {
  const auto& x = b.alpha_rad;
  auto it = std::upper_bound(x.begin(), x.end(), a);
  std::size_t i = it == x.begin() ? 1 : static_cast<std::size_t>(it - x.begin());
  if (i >= x.size()) i = x.size() - 1;
  const double t = (a - x[i - 1]) / (x[i] - x[i - 1]);
  return {b.cl[i - 1] + t * (b.cl[i] - b.cl[i - 1]), b.cd[i - 1] + t * (b.cd[i] - b.cd[i - 1]),
          b.cm[i - 1] + t * (b.cm[i] - b.cm[i - 1])};
}

}  // namespace

// alpha wrapped: a = alpha - 2 pi round(alpha / (2 pi)), in [-pi, pi].
// Re: w = (ln Re - ln Re_k) / (ln Re_k+1 - ln Re_k), c = (1 - w) c_k + w c_k+1, clamped to the ends.
PolarCoefficients Polar::at(double alpha_rad, double reynolds) const {
  if (!std::isfinite(alpha_rad))
    throw std::invalid_argument("polar " + name_ + ": angle of attack is not finite");
  const double a = alpha_rad - 2.0 * pi * std::round(alpha_rad / (2.0 * pi));
  if (blocks_.size() == 1 || !(reynolds > 0)) {
    if (blocks_.size() > 1)
      throw std::invalid_argument("polar " + name_ +
                                  " has Reynolds blocks: give a Reynolds number > 0");
    return block_at(blocks_.front(), a);
  }
  if (reynolds <= blocks_.front().reynolds) return block_at(blocks_.front(), a);
  if (reynolds >= blocks_.back().reynolds) return block_at(blocks_.back(), a);
  std::size_t k = 1;
  while (blocks_[k].reynolds < reynolds) ++k;
  const PolarBlock& lo = blocks_[k - 1];
  const PolarBlock& hi = blocks_[k];
  const double w = (std::log(reynolds) - std::log(lo.reynolds)) /
                   (std::log(hi.reynolds) - std::log(lo.reynolds));
  const PolarCoefficients c0 = block_at(lo, a), c1 = block_at(hi, a);
  return {(1 - w) * c0.cl + w * c1.cl, (1 - w) * c0.cd + w * c1.cd, (1 - w) * c0.cm + w * c1.cm};
}

std::string shipped_naca0012_polar_path() { return SWIRL_AERO_DATA_DIR "/naca0012.csv"; }

}  // namespace swirl::aero
