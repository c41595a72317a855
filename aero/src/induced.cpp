#include "swirl/aero/induced.hpp"
#include "swirl/aero/kernels.hpp"
#include "swirl/aero/particles.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace swirl::aero {

namespace {
constexpr double inv4pi = 0.25 / std::numbers::pi;
constexpr double tiny = 1e-300;
constexpr double on_line2 = 1e-20;  // as kernels.cpp: |r1 x r2| <= 1e-10 |r1||r2| is P on the line
}  // namespace

// ---- ParticleSet ---------------------------------------------------------------------------------

ParticleSet::ParticleSet(std::size_t capacity) : cap_(capacity) {}

std::size_t ParticleSet::add(double px, double py, double pz, double pax, double pay, double paz,
                             double s) {
  if (n_ >= cap_)
    throw CapacityError("the particle container is full (capacity " + std::to_string(cap_) + ")");
  const std::size_t i = n_++;
  x.push_back(px); y.push_back(py); z.push_back(pz);
  ax.push_back(pax); ay.push_back(pay); az.push_back(paz);
  sigma.push_back(s);
  alpha0.push_back(std::sqrt(pax * pax + pay * pay + paz * paz));
  ux.push_back(0.0); uy.push_back(0.0); uz.push_back(0.0);
  dax.push_back(0.0); day.push_back(0.0); daz.push_back(0.0);
  has_prev.push_back(0);
  return i;
}

void ParticleSet::append(const ParticleSet& o) {
  for (std::size_t i = 0; i < o.size(); ++i) {
    const std::size_t k = add(o.x[i], o.y[i], o.z[i], o.ax[i], o.ay[i], o.az[i], o.sigma[i]);
    ux[k] = o.ux[i]; uy[k] = o.uy[i]; uz[k] = o.uz[i];
    dax[k] = o.dax[i]; day[k] = o.day[i]; daz[k] = o.daz[i];
    has_prev[k] = o.has_prev[i];
    alpha0[k] = o.alpha0[i];
  }
}

double max_stretch(const ParticleSet& p) {
  double m = 1.0;
  for (std::size_t i = 0; i < p.size(); ++i) m = std::max(m, p.stretch(i));
  return m;
}

double ParticleSet::stretch(std::size_t p) const {
  const double a = std::sqrt(ax[p] * ax[p] + ay[p] * ay[p] + az[p] * az[p]);
  return alpha0[p] > 0.0 ? a / alpha0[p] : 1.0;
}

void ParticleSet::compact(const std::vector<char>& remove) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    if (remove[i]) continue;
    if (k != i) {
      x[k] = x[i]; y[k] = y[i]; z[k] = z[i];
      ax[k] = ax[i]; ay[k] = ay[i]; az[k] = az[i];
      sigma[k] = sigma[i];
      alpha0[k] = alpha0[i];
      ux[k] = ux[i]; uy[k] = uy[i]; uz[k] = uz[i];
      dax[k] = dax[i]; day[k] = day[i]; daz[k] = daz[i];
      has_prev[k] = has_prev[i];
    }
    ++k;
  }
  n_ = k;
  for (auto* v : {&x, &y, &z, &ax, &ay, &az, &sigma, &alpha0, &ux, &uy, &uz, &dax, &day, &daz}) v->resize(k);
  has_prev.resize(k);
}

// ---- kernels -------------------------------------------------------------------------------------

void segment_velocity(const double P[3], const double A[3], const double B[3], double gamma,
                      double eps, double u[3]) {
  const double ax[1] = {A[0]}, ay[1] = {A[1]}, az[1] = {A[2]}, bx[1] = {B[0]}, by[1] = {B[1]}, bz[1] = {B[2]};
  const double g[1] = {gamma};
  kernels::segments(ax, ay, az, bx, by, bz, g, 1, eps, false, P, u, nullptr);
}

void particle_velocity(const double P[3], const double X[3], const double alpha[3], double sigma,
                       double u[3], double* grad) {
  const double rx = P[0] - X[0], ry = P[1] - X[1], rz = P[2] - X[2];
  const double s2 = sigma * sigma;
  const double s = (rx * rx + ry * ry + rz * rz) / s2;
  const double q = 1.0 / (s + 1.0);
  const double sq = std::sqrt(q);
  const double q52 = q * q * sq;           // (s+1)^(-5/2)
  const double inv = inv4pi / (s2 * sigma);
  const double F = (s + 2.5) * q52 * inv;  // F(s)
  // alpha x r
  const double cx = alpha[1] * rz - alpha[2] * ry;
  const double cy = alpha[2] * rx - alpha[0] * rz;
  const double cz = alpha[0] * ry - alpha[1] * rx;
  u[0] += F * cx;
  u[1] += F * cy;
  u[2] += F * cz;
  if (grad) {
    const double dF = -(1.5 * s + 5.25) * q52 * q * inv;  // F'(s)
    const double g = dF * 2.0 / s2;
    const double r[3] = {rx, ry, rz};
    const double c[3] = {cx, cy, cz};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) grad[3 * i + j] += g * r[j] * c[i];
    // F (alpha x e_j)_i: e_x -> (0, a_z, -a_y), e_y -> (-a_z, 0, a_x), e_z -> (a_y, -a_x, 0)
    grad[1 * 3 + 0] += F * alpha[2];
    grad[2 * 3 + 0] -= F * alpha[1];
    grad[0 * 3 + 1] -= F * alpha[2];
    grad[2 * 3 + 1] += F * alpha[0];
    grad[0 * 3 + 2] += F * alpha[1];
    grad[1 * 3 + 2] -= F * alpha[0];
  }
}

// ---- evaluators ----------------------------------------------------------------------------------

void add_segments(const SegmentSpan& sg, bool mirror_y, const double P[3], double u[3], double* g) {
  const std::size_t ns = sg.size();
  if (ns == 0) return;
  kernels::segments(sg.ax.data(), sg.ay.data(), sg.az.data(), sg.bx.data(), sg.by.data(),
                    sg.bz.data(), sg.gamma.data(), ns, sg.eps, false, P, u, g);
  if (mirror_y)
    kernels::segments(sg.ax.data(), sg.ay.data(), sg.az.data(), sg.bx.data(), sg.by.data(),
                      sg.bz.data(), sg.gamma.data(), ns, sg.eps, true, P, u, g);
}

namespace {

// All sources at one target, in a fixed order: segments, their images, particles, their images.
inline void one_target(const SourceSpan& S, const double P[3], double u[3], double* g) {
  add_segments(S.segments, S.mirror_y, P, u, g);
  for (const SegmentSpan& m : S.more_segments) add_segments(m, S.mirror_y, P, u, g);
  const ParticleSpan& pp = S.particles;
  const std::size_t np = pp.size();
  if (np > 0) {
    kernels::particles(pp.x.data(), pp.y.data(), pp.z.data(), pp.ax.data(), pp.ay.data(),
                       pp.az.data(), pp.sigma.data(), np, false, P, u, g);
    if (S.mirror_y)
      kernels::particles(pp.x.data(), pp.y.data(), pp.z.data(), pp.ax.data(), pp.ay.data(),
                         pp.az.data(), pp.sigma.data(), np, true, P, u, g);
  }
}

void check_sizes(const TargetSpan& T) {
  const std::size_t n = T.size();
  if (T.y.size() != n || T.z.size() != n || T.u.size() != n || T.v.size() != n ||
      T.w.size() != n || (!T.gradient.empty() && T.gradient.size() != 9 * n))
    throw std::logic_error("induced velocity: target arrays of different lengths");
}

}  // namespace

void DirectEvaluator::evaluate(const SourceSpan& S, const TargetSpan& T) const {
  check_sizes(T);
  const long n = static_cast<long>(T.size());
  const bool want_grad = !T.gradient.empty();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    const double P[3] = {T.x[i], T.y[i], T.z[i]};
    double u[3] = {0.0, 0.0, 0.0};
    double g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    one_target(S, P, u, want_grad ? g : nullptr);
    T.u[i] = u[0];
    T.v[i] = u[1];
    T.w[i] = u[2];
    if (want_grad)
      for (int k = 0; k < 9; ++k) T.gradient[9 * i + k] = g[k];
  }
}

// The twin: the same equations written again with Eigen vectors, one thread, no shared code.
void ScalarReferenceEvaluator::evaluate(const SourceSpan& S, const TargetSpan& T) const {
  using V = Eigen::Vector3d;
  check_sizes(T);
  const bool want_grad = !T.gradient.empty();
  // The particles' kernel integrated along the segment, from its antiderivative
  //   F(xi) = u/C + s^2/(2 C^2) (3u - u^3),  u = xi/sqrt(xi^2 + C),  C = h^2 + s^2,
  // u = Gamma/(4 pi) (F(xi_B) - F(xi_A)) t x r1, xi = -(P - end).t; the gradient by the chain rule
  // through xi (dF/dxi: the integrand) and C (dF/dC differentiated from F directly).
  auto seg = [](const V& p, const V& a, const V& b, double gam, double eps, Eigen::Matrix3d* G) -> V {
    const V r0 = b - a, r1 = p - a, r2 = p - b;
    const double l12 = r1.norm() * r2.norm();
    if (r1.squaredNorm() < tiny || r2.squaredNorm() < tiny || r0.squaredNorm() < tiny ||
        r1.cross(r2).squaredNorm() <= on_line2 * l12 * l12)
      return V::Zero();
    const V t = r0.normalized();
    const V c = t.cross(r1);
    const double s2 = eps * eps, C = c.squaredNorm() + s2;
    if (C < tiny) return V::Zero();
    const double x1 = -r1.dot(t), x2 = -r2.dot(t);
    auto F = [&](double x) {
      const double u = x / std::sqrt(x * x + C);
      return u / C + s2 / (2 * C * C) * (3 * u - u * u * u);
    };
    auto Fx = [&](double x) {  // dF/dxi
      const double R2 = x * x + C;
      return std::pow(R2, -1.5) + 1.5 * s2 * std::pow(R2, -2.5);
    };
    auto FC = [&](double x) {  // dF/dC at fixed xi
      const double R2 = x * x + C, u = x / std::sqrt(R2), du = -u / (2 * R2);
      return -u / (C * C) + du / C - s2 * (3 * u - u * u * u) / (C * C * C) +
             s2 / (2 * C * C) * (3 - 3 * u * u) * du;
    };
    const double k = gam / (4.0 * std::numbers::pi);
    const double Phi = F(x2) - F(x1);
    if (G) {
      const V rp = r1 - r1.dot(t) * t;  // dC/dP = 2 rp, dxi/dP = -t
      const V dPhi = -(Fx(x2) - Fx(x1)) * t + 2.0 * (FC(x2) - FC(x1)) * rp;
      Eigen::Matrix3d dc;
      for (int j = 0; j < 3; ++j) dc.col(j) = t.cross(V::Unit(j));
      *G += k * (c * dPhi.transpose() + Phi * dc);
    }
    return k * Phi * c;
  };
  auto part = [](const V& p, const V& x, const V& al, double sig, Eigen::Matrix3d* G) -> V {
    const V r = p - x;
    const double s = r.squaredNorm() / (sig * sig);
    const double F = (s + 2.5) / std::pow(s + 1.0, 2.5) / (4.0 * std::numbers::pi * std::pow(sig, 3));
    if (G) {
      const double dF = -(1.5 * s + 5.25) / std::pow(s + 1.0, 3.5) /
                        (4.0 * std::numbers::pi * std::pow(sig, 3));
      const V c = al.cross(r);
      for (int j = 0; j < 3; ++j) {
        const V ej = V::Unit(j);
        G->col(j) += dF * 2.0 * r(j) / (sig * sig) * c + F * al.cross(ej);
      }
    }
    return F * al.cross(r);
  };
  std::vector<const SegmentSpan*> spans{&S.segments};
  for (const SegmentSpan& m : S.more_segments) spans.push_back(&m);
  const ParticleSpan& pp = S.particles;
  for (std::size_t i = 0; i < T.size(); ++i) {
    const V p(T.x[i], T.y[i], T.z[i]);
    V u = V::Zero();
    Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
    for (const SegmentSpan* sp : spans) {
      const SegmentSpan& sg = *sp;
      for (std::size_t k = 0; k < sg.size(); ++k)
        u += seg(p, V(sg.ax[k], sg.ay[k], sg.az[k]), V(sg.bx[k], sg.by[k], sg.bz[k]), sg.gamma[k], sg.eps,
                 want_grad ? &G : nullptr);
      if (S.mirror_y)
        for (std::size_t k = 0; k < sg.size(); ++k)
          u += seg(p, V(sg.bx[k], -sg.by[k], sg.bz[k]), V(sg.ax[k], -sg.ay[k], sg.az[k]), sg.gamma[k],
                   sg.eps, want_grad ? &G : nullptr);
    }
    for (std::size_t k = 0; k < pp.size(); ++k)
      u += part(p, V(pp.x[k], pp.y[k], pp.z[k]), V(pp.ax[k], pp.ay[k], pp.az[k]), pp.sigma[k],
                want_grad ? &G : nullptr);
    if (S.mirror_y)
      for (std::size_t k = 0; k < pp.size(); ++k)
        u += part(p, V(pp.x[k], -pp.y[k], pp.z[k]), V(-pp.ax[k], pp.ay[k], -pp.az[k]), pp.sigma[k],
                  want_grad ? &G : nullptr);
    T.u[i] = u(0);
    T.v[i] = u(1);
    T.w[i] = u(2);
    if (want_grad)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) T.gradient[9 * i + 3 * a + b] = G(a, b);
  }
}

}  // namespace swirl::aero
