#pragma once
// Time histories in CSV: a header row of column names, then one row of numbers per sample.
// Lines starting with '#' are comments.
#include <Eigen/Dense>

#include <string>
#include <vector>

namespace swirl {

struct TimeHistory {
  std::vector<std::string> names;
  Eigen::MatrixXd data;  ///< samples x columns

  /// Index of a column; throws InputError listing the columns when it is missing.
  int column(const std::string& name, const std::string& origin) const;
};

/// Reads a CSV file; errors (unreadable, ragged rows, non-numbers, NaN) name the file and line.
TimeHistory read_csv(const std::string& file);

/// Checks that `time` is strictly increasing and uniformly sampled (every step within 1 % of the
/// mean step) and returns the step. Throws InputError naming the first offending sample.
double uniform_step(const Eigen::VectorXd& time, const std::string& origin);

}  // namespace swirl
