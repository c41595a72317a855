#pragma once
// Airfoil polars: sectional lift, drag and quarter-chord moment coefficients versus angle of
// attack, optionally in Reynolds-number blocks.
//
// File format (CSV, "swirl polar"):
//   - lines whose first non-blank character is '#' are comments; blank lines are ignored;
//   - the first other line is the header: comma-separated column names, any order, from
//       alpha_deg, cl, cd, cm   (required)
//       reynolds                (optional: rows with the same value form one Reynolds block)
//     an unknown or repeated column is an error;
//   - every following line holds one number per column;
//   - within a block alpha_deg is strictly increasing and spans exactly -180 ... 180 deg (so any
//     angle can be looked up); blocks appear in increasing Reynolds number, each contiguous;
//   - cm is about the quarter chord, positive nose up; alpha is the section angle of attack.
// Errors name the file and line ("naca0012.csv:17: cd: 'x' is not a number").
//
// Interpolation: linear in alpha within a block (alpha first wrapped into [-180, 180) deg);
// between blocks linear in log(Re); outside the blocks' Reynolds range the nearest block is used
// (clamped, not extrapolated). A table without a reynolds column has one block and ignores Re.
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace swirl::aero {

/// A malformed polar file or table; what() names the file and line.
class PolarError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct PolarCoefficients {
  double cl = 0, cd = 0, cm = 0;
};

/// One Reynolds block: coefficients at increasing angles (radians inside the code).
struct PolarBlock {
  double reynolds = 0;             ///< 0 when the table has no reynolds column
  std::vector<double> alpha_rad;   ///< strictly increasing, from -pi to pi
  std::vector<double> cl, cd, cm;
};

class Polar {
public:
  /// Reads a polar CSV file (format above). Throws PolarError naming the file and line.
  static Polar read_csv(const std::string& path);
  /// Same from a stream; `name` stands for the file in error messages.
  static Polar parse_csv(std::istream& in, const std::string& name);
  /// From blocks built in code (checked like a file; `name` in errors).
  static Polar from_blocks(std::vector<PolarBlock> blocks, const std::string& name);

  /// Coefficients at angle of attack alpha (rad, any value: wrapped) and Reynolds number.
  PolarCoefficients at(double alpha_rad, double reynolds = 0.0) const;

  const std::vector<PolarBlock>& blocks() const { return blocks_; }
  const std::string& name() const { return name_; }

private:
  std::vector<PolarBlock> blocks_;
  std::string name_;
};

/// The NACA 0012 table shipped in aero/data (its absolute path, fixed at build time).
std::string shipped_naca0012_polar_path();

}  // namespace swirl::aero
