#include "swirl/aero/external.hpp"

#include <stdexcept>

namespace swirl::aero {

using V3 = Eigen::Vector3d;

VortexField::VortexField(std::shared_ptr<const InducedVelocity> evaluator, double core_radius, bool mirror_y)
    : eval_(std::move(evaluator)), eps_(core_radius), mirror_(mirror_y) {
  if (!eval_) eval_ = std::make_shared<DirectEvaluator>();
  if (!(core_radius >= 0.0)) throw std::invalid_argument("VortexField: the core radius must be >= 0");
}

void VortexField::add_segment(const V3& a, const V3& b, double gamma) {
  if (gamma == 0.0) return;
  ax_.push_back(a.x()); ay_.push_back(a.y()); az_.push_back(a.z());
  bx_.push_back(b.x()); by_.push_back(b.y()); bz_.push_back(b.z());
  g_.push_back(gamma);
}

void VortexField::add_particles(const ParticleSet& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    px_.push_back(p.x[i]); py_.push_back(p.y[i]); pz_.push_back(p.z[i]);
    pax_.push_back(p.ax[i]); pay_.push_back(p.ay[i]); paz_.push_back(p.az[i]);
    psig_.push_back(p.sigma[i]);
  }
}

SourceSpan VortexField::sources() const {
  SourceSpan S;
  S.segments = SegmentSpan{ax_, ay_, az_, bx_, by_, bz_, g_, eps_};
  S.particles = ParticleSpan{px_, py_, pz_, pax_, pay_, paz_, psig_};
  S.mirror_y = mirror_;
  return S;
}

bool VortexField::segment_spans(std::vector<SegmentSpan>& out, bool mirror_y) const {
  if (!px_.empty() || mirror_ != mirror_y) return false;
  if (!g_.empty()) out.push_back(SegmentSpan{ax_, ay_, az_, bx_, by_, bz_, g_, eps_});
  return true;
}

void VortexField::add_velocity(const std::vector<V3>& pts, std::vector<V3>& u) const {
  const std::size_t n = pts.size();
  if (u.size() != n) throw std::invalid_argument("VortexField::add_velocity: one velocity per point");
  if (n == 0 || (g_.empty() && px_.empty())) return;
  std::vector<double> x(n), y(n), z(n), U(n), V(n), W(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = pts[i].x();
    y[i] = pts[i].y();
    z[i] = pts[i].z();
  }
  eval_->evaluate(sources(), TargetSpan{x, y, z, U, V, W, {}});
  for (std::size_t i = 0; i < n; ++i) u[i] += V3(U[i], V[i], W[i]);
}

void VortexField::add_rates(const ParticleSet& p, std::vector<V3>& u, std::vector<double>& gradient) const {
  const std::size_t n = p.size();
  if (u.size() != n || gradient.size() != 9 * n)
    throw std::invalid_argument("VortexField::add_rates: one velocity and 9 gradient entries per particle");
  if (n == 0 || (g_.empty() && px_.empty())) return;
  std::vector<double> U(n), V(n), W(n), G(9 * n);
  eval_->evaluate(sources(), TargetSpan{std::span<const double>(p.x.data(), n), std::span<const double>(p.y.data(), n),
                                        std::span<const double>(p.z.data(), n), U, V, W, G});
  for (std::size_t i = 0; i < n; ++i) u[i] += V3(U[i], V[i], W[i]);
  for (std::size_t k = 0; k < 9 * n; ++k) gradient[k] += G[k];
}

FunctionField::FunctionField(Function f, double step) : f_(std::move(f)), h_(step) {
  if (!f_) throw std::invalid_argument("FunctionField: no function");
  if (!(step > 0.0)) throw std::invalid_argument("FunctionField: the difference step must be > 0");
}

void FunctionField::add_velocity(const std::vector<V3>& pts, std::vector<V3>& u) const {
  if (u.size() != pts.size()) throw std::invalid_argument("FunctionField::add_velocity: one velocity per point");
  if (pts.empty()) return;
  const auto v = f_(pts);
  if (v.size() != pts.size()) throw std::logic_error("FunctionField: the function returned the wrong count");
  for (std::size_t i = 0; i < pts.size(); ++i) u[i] += v[i];
}

void FunctionField::add_rates(const ParticleSet& p, std::vector<V3>& u, std::vector<double>& gradient) const {
  const std::size_t n = p.size();
  if (u.size() != n || gradient.size() != 9 * n)
    throw std::invalid_argument("FunctionField::add_rates: one velocity and 9 gradient entries per particle");
  if (n == 0) return;
  // the particles, then each of them displaced by -h and +h along x, y, z (one call)
  std::vector<V3> pts(7 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const V3 x(p.x[i], p.y[i], p.z[i]);
    pts[i] = x;
    for (int j = 0; j < 3; ++j) {
      pts[n * (1 + 2 * j) + i] = x - h_ * V3::Unit(j);
      pts[n * (2 + 2 * j) + i] = x + h_ * V3::Unit(j);
    }
  }
  const auto v = f_(pts);
  if (v.size() != pts.size()) throw std::logic_error("FunctionField: the function returned the wrong count");
  for (std::size_t i = 0; i < n; ++i) {
    u[i] += v[i];
    for (int j = 0; j < 3; ++j) {
      const V3 d = (v[n * (2 + 2 * j) + i] - v[n * (1 + 2 * j) + i]) / (2.0 * h_);
      for (int r = 0; r < 3; ++r) gradient[9 * i + 3 * r + j] += d(r);
    }
  }
}

}  // namespace swirl::aero
