#include "swirl/coupling/strip_theory.hpp"

#include <cmath>
#include <numbers>

namespace swirl::flutter {

std::complex<double> theodorsen(double k) {
  if (k < 1e-12) return {1.0, 0.0};
  // H_n^(2)(k) = J_n(k) - i Y_n(k)
  const std::complex<double> h0(std::cyl_bessel_j(0.0, k), -std::cyl_neumann(0.0, k));
  const std::complex<double> h1(std::cyl_bessel_j(1.0, k), -std::cyl_neumann(1.0, k));
  return h1 / (h1 + std::complex<double>(0.0, 1.0) * h0);
}

Eigen::MatrixXcd strip_forces(const StripModes& m, double rho, double U, double omega,
                              double lift_slope) {
  using cd = std::complex<double>;
  const Eigen::Index n = m.heave.cols();
  Eigen::MatrixXcd Q = Eigen::MatrixXcd::Zero(n, n);
  const double pi = std::numbers::pi;
  const cd s(0.0, omega);  // d/dt
  const double circ = lift_slope / (2.0 * pi);
  for (std::size_t k = 0; k < m.strips.size(); ++k) {
    const Strip& st = m.strips[k];
    const double b = st.b, a = st.a;
    const cd C = U > 0 ? theodorsen(omega * b / U) * circ : cd(circ, 0.0);
    for (Eigen::Index j = 0; j < n; ++j) {
      const cd h = -m.heave(static_cast<Eigen::Index>(k), j);  // plunge positive down
      const cd al = m.pitch(static_cast<Eigen::Index>(k), j);
      const cd q3 = s * h + U * al + b * (0.5 - a) * s * al;
      const cd L = pi * rho * b * b * (s * s * h + U * s * al - b * a * s * s * al) +
                   2.0 * pi * rho * U * b * C * q3;
      const cd M = pi * rho * b * b * (b * a * s * s * h - U * b * (0.5 - a) * s * al -
                                       b * b * (0.125 + a * a) * s * s * al) +
                   2.0 * pi * rho * U * b * b * (a + 0.5) * C * q3;
      for (Eigen::Index i = 0; i < n; ++i)
        Q(i, j) += st.width * (m.heave(static_cast<Eigen::Index>(k), i) * L +
                               m.pitch(static_cast<Eigen::Index>(k), i) * M);
    }
  }
  return Q;
}

Eigen::MatrixXd strip_steady_stiffness(const StripModes& m, double lift_slope) {
  // w = 0: L = q_dyn lift_slope 2b alpha, M = q_dyn lift_slope 2b^2 (a + 1/2) alpha; q_dyn = rho U^2/2
  const Eigen::Index n = m.heave.cols();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < m.strips.size(); ++k) {
    const Strip& st = m.strips[k];
    const auto r = static_cast<Eigen::Index>(k);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double L = lift_slope * 2.0 * st.b * m.pitch(r, j);
      const double M = lift_slope * 2.0 * st.b * st.b * (st.a + 0.5) * m.pitch(r, j);
      for (Eigen::Index i = 0; i < n; ++i) A(i, j) += st.width * (m.heave(r, i) * L + m.pitch(r, i) * M);
    }
  }
  return A;
}

}  // namespace swirl::flutter
