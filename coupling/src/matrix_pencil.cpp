#include "swirl/coupling/matrix_pencil.hpp"

#include "swirl/coupling/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace swirl::stability {
namespace {

using cd = std::complex<double>;

struct Poles {
  std::vector<cd> z;
  std::vector<double> sigma;  // normalised singular values
};

// Poles of the stacked pencil for channels already scaled to unit rms.
// order > 0: that many poles; order == 0: from the singular values, those above both
// threshold * sigma_max and floor_factor * median(sigma) (the noise floor).
Poles pencil_poles(const Eigen::MatrixXd& y, int L, int order, double threshold, double floor_factor) {
  const int N = static_cast<int>(y.rows());
  const int C = static_cast<int>(y.cols());
  const int rows = N - L;
  Eigen::MatrixXd H(static_cast<Eigen::Index>(rows) * C, L + 1);
  for (int c = 0; c < C; ++c)
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j <= L; ++j) H(static_cast<Eigen::Index>(c) * rows + i, j) = y(i + j, c);
  // Right singular vectors and singular values of H from the symmetric eigenproblem of the
  // (L+1) x (L+1) Gram matrix H^T H: one matrix product and a small eigensolve instead of an SVD
  // of the tall stacked matrix (several times faster for long records). Singular values below
  // ~1e-8 sigma_max are then round-off, far under any order threshold used here.
  Eigen::MatrixXd G(L + 1, L + 1);
  G.setZero();
  G.selfadjointView<Eigen::Lower>().rankUpdate(H.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(G.selfadjointView<Eigen::Lower>());
  if (eig.info() != Eigen::Success) throw RunError("matrix pencil: the eigenvalue solver failed");
  // ascending eigenvalues -> descending singular values
  const Eigen::Index nv = eig.eigenvalues().size();
  Eigen::VectorXd sv(nv);
  Eigen::MatrixXd Vall(L + 1, nv);
  for (Eigen::Index i = 0; i < nv; ++i) {
    sv(i) = std::sqrt(std::max(0.0, eig.eigenvalues()(nv - 1 - i)));
    Vall.col(i) = eig.eigenvectors().col(nv - 1 - i);
  }
  Poles p;
  const double smax = sv(0);
  for (Eigen::Index i = 0; i < sv.size(); ++i) p.sigma.push_back(sv(i) / smax);
  int M = 0;
  if (order > 0) {
    M = order;
  } else {
    std::vector<double> sorted = p.sigma;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double cut = std::max(threshold, floor_factor * sorted[sorted.size() / 2]);
    for (double s : p.sigma)
      if (s > cut) ++M;
  }
  M = std::min(M, L);
  if (M < 1) return p;
  const Eigen::MatrixXd V = Vall.leftCols(M);
  const Eigen::MatrixXd V1 = V.topRows(L);
  const Eigen::MatrixXd V2 = V.bottomRows(L);
  const Eigen::MatrixXd A = V1.colPivHouseholderQr().solve(V2);
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) throw RunError("matrix pencil: the eigenvalue solver failed");
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) p.z.push_back(es.eigenvalues()(i));
  return p;
}

cd to_s(cd z, double dt) { return std::log(z) / dt; }

// The Vandermonde matrix of the poles: Z(k, m) = z_m^k, k < N.
Eigen::MatrixXcd vandermonde(const std::vector<cd>& z, Eigen::Index N) {
  const Eigen::Index M = static_cast<Eigen::Index>(z.size());
  Eigen::MatrixXcd Z(N, M);
  for (Eigen::Index m = 0; m < M; ++m) {
    cd p(1.0, 0.0);
    for (Eigen::Index k = 0; k < N; ++k) {
      Z(k, m) = p;
      p *= z[static_cast<std::size_t>(m)];
    }
  }
  return Z;
}

}  // namespace

PencilResult matrix_pencil(const Eigen::MatrixXd& y_in, double dt, const PencilOptions& opt) {
  const int N = static_cast<int>(y_in.rows());
  const int C = static_cast<int>(y_in.cols());
  if (C < 1) throw InputError("matrix pencil: no channel given");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("matrix pencil: the time step must be > 0");
  if (!(opt.pencil_fraction >= 1.0 / 3 - 1e-12 && opt.pencil_fraction <= 0.5 + 1e-12))
    throw InputError("matrix pencil: the pencil fraction must lie in [1/3, 1/2]");
  if (!(opt.floor_factor >= 0.0)) throw InputError("matrix pencil: the noise-floor factor must be >= 0");
  if (!(opt.threshold > 0.0 && opt.threshold < 1.0))
    throw InputError("matrix pencil: the singular-value threshold must lie in (0, 1)");
  if (opt.modes && *opt.modes < 1) throw InputError("matrix pencil: --modes must be >= 1");
  const int order = opt.modes ? 2 * *opt.modes : 0;
  const int min_samples = opt.modes ? std::max(12, 4 * (order + 1)) : 12;
  if (N < min_samples)
    throw InputError(fmt::format("matrix pencil: {} samples are too few{}; at least {} are needed", N,
                                 opt.modes ? fmt::format(" for {} modes", *opt.modes) : "", min_samples));

  Eigen::MatrixXd y = y_in;
  std::vector<double> scale(C);
  for (int c = 0; c < C; ++c) {
    if (!y.col(c).allFinite()) throw InputError(fmt::format("matrix pencil: channel {} has non-finite values", c + 1));
    const double lo = y.col(c).minCoeff(), hi = y.col(c).maxCoeff();
    if (!(hi - lo > 1e-14 * std::max(1.0, std::max(std::fabs(lo), std::fabs(hi)))))
      throw InputError(fmt::format("matrix pencil: channel {} is constant", c + 1));
    scale[c] = std::sqrt(y.col(c).squaredNorm() / N);
    y.col(c) /= scale[c];
  }

  const int L = static_cast<int>(std::lround(opt.pencil_fraction * N));
  const int fixed = opt.modes ? order : 0;
  Poles base = pencil_poles(y, L, fixed, opt.threshold, opt.floor_factor);

  PencilResult out;
  out.pencil = L;
  out.order = static_cast<int>(base.z.size());
  out.singular_values = base.sigma;
  // drop poles at the origin (no continuous-time counterpart)
  std::vector<cd> z;
  for (cd zz : base.z)
    if (std::abs(zz) > 1e-300) z.push_back(zz);
  const int M = static_cast<int>(z.size());
  out.poles_z = z;
  if (M == 0) return out;

  // residues: Z R = y with Z(k, m) = z_m^k, least squares, all channels at once (original units)
  const Eigen::MatrixXcd Z = vandermonde(z, N);
  const Eigen::MatrixXcd Y = y_in.cast<cd>();
  const auto qr = Z.colPivHouseholderQr();
  const Eigen::MatrixXcd R = qr.solve(Y);
  const Eigen::MatrixXd fit = (Z * R).real();
  double res2 = 0.0;
  for (int c = 0; c < C; ++c)
    res2 += (fit.col(c) - y_in.col(c)).squaredNorm() / y_in.col(c).squaredNorm();
  out.fit_residual = std::sqrt(res2 / C);

  // the variants used for the confidence estimate
  std::vector<std::vector<cd>> variants;
  if (opt.estimate_confidence) {
    const int shift = std::max(1, static_cast<int>(std::lround(0.1 * N)));
    const Eigen::MatrixXd tail = y.bottomRows(N - shift);
    const std::vector<std::pair<const Eigen::MatrixXd*, int>> runs = {
        {&y, static_cast<int>(std::lround(N / 3.0))},
        {&y, static_cast<int>(std::lround(N / 2.0))},
        {&tail, static_cast<int>(std::lround(opt.pencil_fraction * (N - shift)))}};
    for (const auto& [data, Lv] : runs) {
      if (Lv == L && data == &y) continue;
      Poles v = pencil_poles(*data, Lv, fixed, opt.threshold, opt.floor_factor);
      variants.push_back(v.z);
    }
  }

  for (int m = 0; m < M; ++m) {
    // real poles: EigenSolver returns a real matrix's real eigenvalues with a zero imaginary part
    if (z[m].imag() == 0.0 && z[m].real() > 0.0) {
      PencilRealPole rp;
      rp.s = std::log(z[m].real()) / dt;
      for (int c = 0; c < C; ++c) {
        rp.amplitude.push_back(std::abs(R(m, c)));
        rp.sign.push_back(R(m, c).real() < 0.0 ? -1.0 : 1.0);
      }
      double spread = 0.0;
      const double scale_s = std::max(std::fabs(rp.s), 1.0 / (N * dt));  // rates below 1/window are offsets
      for (const auto& v : variants) {
        double best = std::numeric_limits<double>::infinity();
        for (cd zv : v)
          if (zv.imag() == 0.0 && zv.real() > 0.0) best = std::min(best, std::fabs(std::log(zv.real()) / dt - rp.s) / scale_s);
        spread = std::max(spread, best);
      }
      rp.pole_spread = spread;
      rp.confidence = std::isfinite(spread) ? std::exp(-spread / 0.01) : 0.0;
      out.real_poles.push_back(std::move(rp));
      continue;
    }
    if (!(z[m].imag() > 0.0)) continue;
    const cd s = to_s(z[m], dt);
    PencilMode mode;
    mode.s = s;
    mode.frequency_hz = std::abs(s) / (2.0 * std::numbers::pi);
    mode.damped_frequency_hz = s.imag() / (2.0 * std::numbers::pi);
    mode.damping_ratio = -s.real() / std::abs(s);
    if (opt.band && (mode.frequency_hz < opt.band->first || mode.frequency_hz > opt.band->second))
      continue;
    for (int c = 0; c < C; ++c) {
      mode.amplitude.push_back(2.0 * std::abs(R(m, c)));
      mode.phase_rad.push_back(std::arg(R(m, c)));
    }
    double spread = 0.0;
    for (const auto& v : variants) {
      double best = std::numeric_limits<double>::infinity();
      for (cd zv : v)
        if (zv.imag() > 0.0) best = std::min(best, std::abs(to_s(zv, dt) - s) / std::abs(s));
      spread = std::max(spread, best);
    }
    mode.pole_spread = spread;
    mode.confidence = std::isfinite(spread) ? std::exp(-spread / 0.01) : 0.0;
    out.modes.push_back(std::move(mode));
  }
  std::sort(out.modes.begin(), out.modes.end(),
            [](const PencilMode& a, const PencilMode& b) { return a.frequency_hz < b.frequency_hz; });
  std::sort(out.real_poles.begin(), out.real_poles.end(),
            [](const PencilRealPole& a, const PencilRealPole& b) { return a.s > b.s; });
  return out;
}

Eigen::MatrixXcd residues_on_poles(const Eigen::MatrixXd& y, const std::vector<std::complex<double>>& z) {
  const Eigen::Index N = y.rows(), M = static_cast<Eigen::Index>(z.size());
  if (M == 0) return Eigen::MatrixXcd(0, y.cols());
  if (N < M) throw InputError(fmt::format("matrix pencil: {} samples are too few for {} poles", N, M));
  if (!y.allFinite()) throw InputError("matrix pencil: a channel has non-finite values");
  return vandermonde(z, N).colPivHouseholderQr().solve(y.cast<cd>());
}

double whirl_circularity(std::complex<double> pitch, std::complex<double> yaw, double spin_x) {
  const double norm = std::norm(pitch) + std::norm(yaw);
  if (!(norm > 0.0) || spin_x == 0.0) return 0.0;
  const double c = 2.0 * (yaw * std::conj(pitch)).imag() / norm;
  return spin_x > 0.0 ? c : -c;
}

void separate_slow_pairs(PencilResult& r, double window_s) {
  std::vector<PencilMode> kept;
  for (const auto& m : r.modes) {
    if (!(m.damped_frequency_hz * window_s < 0.5)) {
      kept.push_back(m);
      continue;
    }
    PencilRealPole rp;
    rp.s = m.s.real();
    for (std::size_t k = 0; k < m.amplitude.size(); ++k) {
      rp.amplitude.push_back(m.amplitude[k] * std::fabs(std::cos(m.phase_rad[k])));
      rp.sign.push_back(std::cos(m.phase_rad[k]) < 0.0 ? -1.0 : 1.0);
    }
    rp.pole_spread = m.pole_spread;
    rp.confidence = m.confidence;
    rp.pair_frequency_hz = m.damped_frequency_hz;
    r.real_poles.push_back(std::move(rp));
  }
  r.modes = std::move(kept);
  std::sort(r.real_poles.begin(), r.real_poles.end(),
            [](const PencilRealPole& p, const PencilRealPole& q) { return p.s > q.s; });
}

}  // namespace swirl::stability
