#pragma once
// Acceleration of the fixed-point iteration x = H(x) of a strongly coupled time step
// (x: the interface motion, H: aerodynamics then structure from the step's checkpoint).
// Residual r = H(x) - x. Schemes (coupling.acceleration):
//   constant   x+ = x + omega r                        (omega = coupling.relaxation)
//   aitken     x+ = x + omega_k r_k,  omega_k = -omega_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2
//              (Irons & Tuck; the first iteration of each step uses omega)
//   iqn-ils    interface quasi-Newton with an inverse Jacobian from least squares
//              (Degroote et al. 2009): V = [r_k - r_i], W = [H(x_k) - H(x_i)] over the iterations
//              of this step and of the last `reuse` steps; c = argmin |V c + r_k|;
//              x+ = H(x_k) + W c. The first iteration without columns uses omega.
// Columns whose QR diagonal falls below 1e-10 of the largest are dropped (filtering).
#include <Eigen/Dense>

#include <deque>
#include <string>

namespace swirl::coupling {

enum class Acceleration { Constant, Aitken, IqnIls };

Acceleration parse_acceleration(const std::string& name);

class Accelerator {
public:
  Accelerator(Acceleration scheme, double relaxation, int reuse_steps = 2);

  /// Start of a time step (the previous step's columns are kept for IQN-ILS reuse).
  void begin_step();
  /// Next iterate from the current iterate x and its image Hx = H(x).
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& Hx);
  /// End of a converged step.
  void end_step();

private:
  Acceleration scheme_;
  double omega0_, omega_ = 0;
  int reuse_;
  bool first_ = true;
  Eigen::VectorXd r_prev_, Hx_prev_;
  // IQN-ILS columns of the current step, then of the previous steps
  std::deque<Eigen::VectorXd> V_, W_;
  std::deque<int> owner_;  // step age of each column (0 = this step)
};

}  // namespace swirl::coupling
