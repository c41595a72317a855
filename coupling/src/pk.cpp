#include "swirl/coupling/pk.hpp"

#include "swirl/coupling/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace swirl::flutter {
namespace {

using cd = std::complex<double>;

double mac(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  const double num = std::norm(a.dot(b));
  const double den = a.squaredNorm() * b.squaredNorm();
  return den > 0 ? num / den : 0.0;
}

struct Roots {
  Eigen::VectorXcd p;
  Eigen::MatrixXcd shapes;  // n x 2n, unit columns
};

// Roots of p^2 M + p C + K = 0 through the state matrix [[0, I], [-M^-1 K, -M^-1 C]].
Roots state_roots(const Eigen::MatrixXd& M, const Eigen::MatrixXd& C, const Eigen::MatrixXd& K) {
  const Eigen::Index n = M.rows();
  const auto lu = M.partialPivLu();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -lu.solve(K);
  A.bottomRightCorner(n, n) = -lu.solve(C);
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, true);
  if (es.info() != Eigen::Success) throw RunError("p-k: the eigenvalue solver failed");
  Roots r;
  r.p = es.eigenvalues();
  r.shapes = es.eigenvectors().topRows(n);
  for (Eigen::Index j = 0; j < r.shapes.cols(); ++j) r.shapes.col(j).normalize();
  return r;
}

PkRoot make_root(cd p, const Eigen::VectorXcd& shape) {
  PkRoot r;
  r.p = p;
  r.frequency_hz = p.imag() / (2.0 * std::numbers::pi);
  r.damping_ratio = std::abs(p) > 0 ? -p.real() / std::abs(p) : 0.0;
  r.shape = shape;
  return r;
}

}  // namespace

PkSolver::PkSolver(Eigen::MatrixXd M, Eigen::MatrixXd C, Eigen::MatrixXd K, AeroOperator Q,
                   PkOptions options)
    : M_(std::move(M)), C_(std::move(C)), K_(std::move(K)), Q_(std::move(Q)), opt_(options) {
  const Eigen::Index n = M_.rows();
  if (n == 0 || M_.cols() != n || C_.rows() != n || C_.cols() != n || K_.rows() != n || K_.cols() != n)
    throw std::logic_error("p-k: M, C and K must be square and of one size");
}

std::vector<PkRoot> PkSolver::structural_roots() const {
  const Roots r = state_roots(M_, C_, K_);
  std::vector<PkRoot> out;
  for (Eigen::Index j = 0; j < r.p.size(); ++j)
    if (r.p(j).imag() > 0)
      out.push_back(make_root(r.p(j), r.shapes.col(j)));
  std::sort(out.begin(), out.end(), [](const PkRoot& a, const PkRoot& b) { return a.p.imag() < b.p.imag(); });
  for (auto& r0 : out) r0.converged = true;
  return out;
}

PkRoot PkSolver::solve(double U, const PkRoot& start) const { return solve_scaled(U, 1.0, start); }

PkRoot PkSolver::solve_scaled(double U, double scale, const PkRoot& start) const {
  double w = std::max(start.p.imag(), opt_.omega_floor);
  Eigen::VectorXcd ref = start.shape;
  PkRoot best;
  for (int it = 1; it <= opt_.max_iterations; ++it) {
    const Eigen::MatrixXcd Q = scale == 1.0 ? Q_(U, w) : Eigen::MatrixXcd(scale * Q_(U, w));
    const Eigen::MatrixXd Keff = K_ - Q.real();
    const Eigen::MatrixXd Ceff = C_ - Q.imag() / w;
    const Roots r = state_roots(M_, Ceff, Keff);
    // the root of this mode: upper half plane (or real), most like the reference shape; among
    // nearly equal shapes the one nearest the current frequency
    double best_score = -1.0;
    Eigen::Index pick = -1;
    for (Eigen::Index j = 0; j < r.p.size(); ++j) {
      if (r.p(j).imag() < 0) continue;
      const double score = mac(r.shapes.col(j), ref) - 1e-3 * std::fabs(r.p(j).imag() - w) / std::max(w, 1.0);
      if (score > best_score) {
        best_score = score;
        pick = j;
      }
    }
    if (pick < 0) throw RunError(fmt::format("p-k: no root found at {} m/s", U));
    best = make_root(r.p(pick), r.shapes.col(pick));
    best.iterations = it;
    const double w_new = std::max(r.p(pick).imag(), opt_.omega_floor);
    if (std::fabs(w_new - w) <= opt_.tolerance * std::max(w, 1.0)) {
      best.converged = true;
      return best;
    }
    w = w_new;
    ref = best.shape;
  }
  return best;  // not converged: the caller reports it
}

namespace {
// Pairs of modes on one oscillatory root (above 10 omega_floor): the same eigenvalue and the same
// shape (MAC above 0.99; a true double root, as of an isotropic pylon at rest, has two shapes).
// Past static divergence two modes may both end on one real root, where the p-k iteration takes
// the aerodynamics at omega_floor: no halving parts them, and they are not counted.
int shared_pairs(const std::vector<PkRoot>& m, double omega_floor) {
  int n = 0;
  for (std::size_t i = 0; i < m.size(); ++i)
    for (std::size_t j = i + 1; j < m.size(); ++j)
      if (m[i].p.imag() > 10 * omega_floor &&
          std::abs(m[i].p - m[j].p) <= 1e-6 * std::max({std::abs(m[i].p), std::abs(m[j].p), 1.0}) &&
          mac(m[i].shape, m[j].shape) > 0.99)
        ++n;
  return n;
}
}  // namespace

std::vector<PkRoot> PkSolver::carry(double from, double to, std::vector<PkRoot> modes, int* shared) const {
  if (to == 0.0) {
    if (shared) *shared = 0;
    return structural_roots();
  }
  // the path: from rest, the density (the aerodynamic operator's scale) grows as s^2 at the
  // speed `to` (dynamic pressure as at speed s to), so that no aerodynamics is asked for at a
  // speed the user did not give (a windmilling propeller cannot be trimmed at 5 m/s); between
  // two speeds, the speed itself
  const bool from_rest = from == 0.0;
  const double span = from_rest ? std::fabs(to) : std::fabs(to - from);
  auto at = [&](double s, const PkRoot& m) {
    return from_rest ? solve_scaled(to, s * s, m) : solve(from + s * (to - from), m);
  };
  const double h_max = std::min(1.0, std::max(opt_.max_speed_step, 1e-9) / span);
  const double h_min = h_max * std::ldexp(1.0, -opt_.max_step_halvings);
  double u = 0.0, h = h_max;
  int left = 0;
  while (u < 1.0) {
    const double next = 1.0 - u <= h ? 1.0 : u + h;
    std::vector<PkRoot> trial;
    trial.reserve(modes.size());
    for (const auto& m : modes) trial.push_back(at(next, m));
    // only a pair that the step makes counts: one carried in from the start of the step (two
    // modes that met at a shorter step, or before) does not part by halving
    const int n = shared_pairs(trial, opt_.omega_floor);
    if (n > shared_pairs(modes, opt_.omega_floor) && h > h_min) {
      h *= 0.5;  // a root was lost: a shorter step
      continue;
    }
    if (next == 1.0) left = n;
    modes = std::move(trial);
    u = next;
    h = std::min(h_max, 2.0 * h);
  }
  if (shared) *shared = left;
  return modes;
}

PkResult PkSolver::sweep(const std::vector<double>& speeds) const {
  PkResult out;
  std::vector<PkRoot> current = structural_roots();
  double at = 0.0;
  for (double U : speeds) {
    PkSpeed s;
    s.speed = U;
    if (opt_.progress)
      opt_.progress(fmt::format("p-k: {} m/s ({} of {}), {} modes", U, out.speeds.size() + 1, speeds.size(),
                                current.size()));
    s.modes = carry(at, U, current, &s.shared_roots);
    at = U;
    current = s.modes;
    out.speeds.push_back(std::move(s));
  }
  // flutter: the lowest speed where an oscillatory mode's damping goes from >= 0 to < 0
  for (std::size_t i = 1; i < out.speeds.size(); ++i) {
    std::optional<Crossing> first;
    for (std::size_t m = 0; m < out.speeds[i].modes.size(); ++m) {
      const PkRoot& lo = out.speeds[i - 1].modes[m];
      const PkRoot& hi = out.speeds[i].modes[m];
      // a crossing from stable to unstable; a mode with no damping at all (no aerodynamics
      // reaches it, e.g. in-plane bending) only jitters about zero and is not flutter
      if (!(lo.damping_ratio >= -opt_.neutral_damping && hi.damping_ratio < -opt_.neutral_damping)) continue;
      if (hi.p.imag() <= opt_.omega_floor * 10) continue;  // aperiodic: divergence, not flutter
      // bisection, every mode carried to each midpoint from the bracket's stable end (by the
      // same continuation, so the mode stays the tracked one)
      double a = out.speeds[i - 1].speed, b = out.speeds[i].speed;
      if (opt_.progress) opt_.progress(fmt::format("p-k: mode {} crosses between {} and {} m/s: refining", m + 1, a, b));
      std::vector<PkRoot> set_a = out.speeds[i - 1].modes;
      PkRoot ra = lo, rb = hi;
      for (int it = 0; it < opt_.refine_iterations && b - a > 1e-9 * b; ++it) {
        const double mid = 0.5 * (a + b);
        std::vector<PkRoot> set_m = carry(a, mid, set_a);
        const PkRoot& rm = set_m[m];
        if (rm.damping_ratio >= -opt_.neutral_damping) {
          a = mid;
          ra = rm;
          set_a = std::move(set_m);
        } else {
          b = mid;
          rb = rm;
        }
      }
      Crossing c;
      c.speed_mps = 0.5 * (a + b);
      c.frequency_hz = 0.5 * (ra.frequency_hz + rb.frequency_hz);
      c.mode = static_cast<int>(m);
      c.shape = rb.shape;
      c.bracket[0] = out.speeds[i - 1].speed;
      c.bracket[1] = out.speeds[i].speed;
      if (!first || c.speed_mps < first->speed_mps) first = c;
    }
    if (first) {
      out.flutter = first;
      break;
    }
  }
  if (!out.flutter && !out.speeds.empty() && out.speeds.front().speed > 0) {
    const auto& m0 = out.speeds.front().modes;
    for (std::size_t m = 0; m < m0.size() && !out.unstable_at_first_speed; ++m)
      if (m0[m].damping_ratio < -opt_.neutral_damping && m0[m].p.imag() > opt_.omega_floor * 10)
        out.unstable_at_first_speed = static_cast<int>(m);
  }
  return out;
}

std::optional<double> divergence_speed(const Eigen::MatrixXd& K, const Eigen::MatrixXd& A0, double rho) {
  // K v = q A0 v  <=>  (K^-1 A0) v = (1/q) v: the largest positive real 1/q gives the lowest q
  Eigen::EigenSolver<Eigen::MatrixXd> es(K.partialPivLu().solve(A0), false);
  if (es.info() != Eigen::Success) throw RunError("divergence: the eigenvalue solver failed");
  double best = 0.0;
  for (Eigen::Index j = 0; j < es.eigenvalues().size(); ++j) {
    const cd mu = es.eigenvalues()(j);
    if (std::fabs(mu.imag()) <= 1e-9 * std::abs(mu) && mu.real() > best) best = mu.real();
  }
  if (best <= 0.0) return std::nullopt;
  return std::sqrt(2.0 / (rho * best));
}

}  // namespace swirl::flutter
