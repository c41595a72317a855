#pragma once
// The vorticity of other components in the same flow: what one aerodynamic model sees of another
// in the fully coupled interaction (a wing and its propellers in one particle wake).
//
// A model whose state carries an external field (UvlmState::external, RotorWakeState::external)
// adds it, as an onset flow, to every velocity it evaluates for itself: at its collocation or
// control points (so it enters the boundary condition: the lattice's Neumann right-hand side,
// the panels' source strengths, the lifting lines' angle of attack), at its load points, at its
// wake nodes and at its particles, with the velocity gradient there for the stretching term. The
// field is frozen while the model advances one step; the caller chooses the instant it stands for.
// A model's own velocity_at() leaves its external field out, so two models that see each other
// through velocity_at() do not see themselves twice.
#include "swirl/aero/induced.hpp"
#include "swirl/aero/particles.hpp"

#include <Eigen/Dense>

#include <functional>
#include <memory>
#include <vector>

namespace swirl::aero {

class ExternalField {
public:
  virtual ~ExternalField() = default;
  /// Adds the induced velocity (no free stream), m/s, at the points (G).
  virtual void add_velocity(const std::vector<Eigen::Vector3d>& points_G, std::vector<Eigen::Vector3d>& u) const = 0;
  /// Adds the velocity (u, one per particle) and its gradient (9 per particle, row-major
  /// du_i/dx_j, 1/s) at the first size() particles of p.
  virtual void add_rates(const ParticleSet& p, std::vector<Eigen::Vector3d>& u, std::vector<double>& gradient) const = 0;
  /// When the field is vortex segments alone (no particles) with images in y = 0 exactly when
  /// mirror_y: appends them (views into this field, valid while it lives) and returns true, so
  /// that a model can sum them in its own evaluation (one fast summation over its targets instead
  /// of two); otherwise returns false and appends nothing.
  virtual bool segment_spans(std::vector<SegmentSpan>& /*out*/, bool /*mirror_y*/) const { return false; }
};

/// Straight vortex segments (one core radius) and vortex particles, with their mirror images in
/// y = 0 when mirror_y, summed through an induced-velocity evaluator (induced.hpp): a lifting-line
/// rotor's blades, blade wakes and particles as a wing sees them.
class VortexField final : public ExternalField {
public:
  VortexField(std::shared_ptr<const InducedVelocity> evaluator, double core_radius, bool mirror_y);
  void add_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double gamma);
  /// copies the particles (positions, strengths, cores)
  void add_particles(const ParticleSet& p);
  std::size_t segments() const { return g_.size(); }
  std::size_t particles() const { return px_.size(); }

  void add_velocity(const std::vector<Eigen::Vector3d>& points_G, std::vector<Eigen::Vector3d>& u) const override;
  void add_rates(const ParticleSet& p, std::vector<Eigen::Vector3d>& u, std::vector<double>& gradient) const override;
  bool segment_spans(std::vector<SegmentSpan>& out, bool mirror_y) const override;

private:
  SourceSpan sources() const;
  std::shared_ptr<const InducedVelocity> eval_;
  double eps_ = 0.0;
  bool mirror_ = false;
  std::vector<double> ax_, ay_, az_, bx_, by_, bz_, g_;
  std::vector<double> px_, py_, pz_, pax_, pay_, paz_, psig_;
};

/// A velocity field given by a function of points (induced velocity, no free stream): what a
/// model induces, from a frozen copy of its state (e.g. the wing as a propeller sees it). The
/// gradient at particles is by central differences, du/dx_j = (u(x + h e_j) - u(x - h e_j)) / 2h
/// with h = step (m), six extra evaluations per particle.
class FunctionField final : public ExternalField {
public:
  using Function = std::function<std::vector<Eigen::Vector3d>(const std::vector<Eigen::Vector3d>&)>;
  FunctionField(Function f, double step);
  void add_velocity(const std::vector<Eigen::Vector3d>& points_G, std::vector<Eigen::Vector3d>& u) const override;
  void add_rates(const ParticleSet& p, std::vector<Eigen::Vector3d>& u, std::vector<double>& gradient) const override;

private:
  Function f_;
  double h_ = 0.0;
};

/// The sum of several fields (several propellers, or a wing and the other propellers).
class FieldSum final : public ExternalField {
public:
  void add(std::shared_ptr<const ExternalField> f) {
    if (f) parts_.push_back(std::move(f));
  }
  bool empty() const { return parts_.empty(); }
  void add_velocity(const std::vector<Eigen::Vector3d>& points_G, std::vector<Eigen::Vector3d>& u) const override {
    for (const auto& f : parts_) f->add_velocity(points_G, u);
  }
  void add_rates(const ParticleSet& p, std::vector<Eigen::Vector3d>& u, std::vector<double>& gradient) const override {
    for (const auto& f : parts_) f->add_rates(p, u, gradient);
  }
  /// every part's, when every part has them
  bool segment_spans(std::vector<SegmentSpan>& out, bool mirror_y) const override {
    std::vector<SegmentSpan> all;
    for (const auto& f : parts_)
      if (!f->segment_spans(all, mirror_y)) return false;
    out.insert(out.end(), all.begin(), all.end());
    return true;
  }

private:
  std::vector<std::shared_ptr<const ExternalField>> parts_;
};

}  // namespace swirl::aero
