// External fields (external.hpp): how one aerodynamic model sees another's vorticity in the fully
// coupled interaction. A uniform external velocity is the same flow as the same change of the
// free stream (vortex lattice, surface panels, lifting-line rotor), and the vortex field's
// analytic gradient equals the central differences of its velocity; a field of segments alone is
// summed in the model's own evaluation as it would be added apart.
#include "swirl/aero/external.hpp"
#include "swirl/aero/panels.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/aero/uvlm.hpp"
#include "swirl/aero/wing.hpp"
#include "seed_propeller.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <type_traits>

using namespace swirl::aero;

namespace {
constexpr double pi = std::numbers::pi;

WingSpec wing(bool thick) {
  WingSpec w;
  w.semi_span = 4.0;
  w.chord = 1.0;
  w.symmetric = true;
  w.airfoil = Airfoil::parse(thick ? "NACA0012" : "flat");
  w.chordwise = thick ? 6 : 4;
  w.spanwise = 6;
  w.chord_spacing = Spacing::cosine;
  w.span_spacing = Spacing::cosine;
  return w;
}

std::shared_ptr<const ExternalField> uniform(const Vec3& dv) {
  return std::make_shared<FunctionField>(
      [dv](const std::vector<Vec3>& p) { return std::vector<Vec3>(p.size(), dv); }, 1e-3);
}

// the wing models' options of these tests (UvlmOptions or PanelOptions): 0.02 s steps, 0.2 m
// cores, the box beyond the particles
template <class Options>
Options wing_options(const Vec3& vinf) {
  Options o;
  o.dt = 0.02;
  o.core_radius = 0.2;
  o.box_length = 1e3;
  o.particle_capacity = 20000;
  o.freestream_G = vinf;
  if constexpr (std::is_same_v<Options, PanelOptions>) o.near_wake_length = 0.3;
  return o;
}

double max_particle_distance(const ParticleSet& a, const ParticleSet& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    d = std::max(d, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i], a.z[i] - b.z[i]));
  return d;
}
}  // namespace

TEST_CASE("external field: a uniform external velocity equals the same change of the free stream", "[regression]") {
  // V_inf = (10, 0, 0) with an external (10 cos a - 10, 0, 10 sin a) against V_inf = 10 (cos a, 0,
  // sin a): the same speed, so nothing that scales with |V_inf| (cores, the panels' Kutta panel,
  // Bernoulli's reference) differs; the box is beyond the particles.
  const double a = 4.0 * pi / 180.0, U = 10.0;
  const Vec3 v0(U, 0.0, 0.0), v1 = U * Vec3(std::cos(a), 0.0, std::sin(a));
  const auto ext = uniform(v1 - v0);
  // the two wing models with free stream v0 + the external field, and with free stream v1
  auto compare = [&](const auto& m0, const auto& m1, const char* name) {
    UvlmState s0 = m0.start(FrameMotion{}, 0.0, ext), s1 = m1.start(FrameMotion{});
    for (int k = 0; k < 12; ++k) {
      m0.advance(s0, FrameMotion{});
      m1.advance(s1, FrameMotion{});
    }
    const double dF = (s0.loads.force - s1.loads.force).norm() / s1.loads.force.norm();
    const double dx = max_particle_distance(s0.particles, s1.particles);
    std::printf("%s, external uniform velocity against the free stream (%zu particles): force %.2e relative, "
                "particles %.2e m (limit 1e-10)\n", name, s1.particles.size(), dF, dx);
    REQUIRE(s1.particles.size() > 0);
    REQUIRE(s0.particles.size() == s1.particles.size());
    CHECK(dF <= 1e-10);
    CHECK(dx <= 1e-10);
  };
  SECTION("vortex lattice") {
    const SurfaceGrid g = build_surface(wing(false));
    compare(UvlmModel(g, wing_options<UvlmOptions>(v0)), UvlmModel(g, wing_options<UvlmOptions>(v1)), "lattice");
  }
  SECTION("surface panels") {
    const SurfaceGrid g = build_thick_surface(wing(true));
    compare(PanelModel(g, wing_options<PanelOptions>(v0)), PanelModel(g, wing_options<PanelOptions>(v1)), "panels");
  }
  SECTION("lifting-line rotor") {
    auto polar = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
    const auto rotor = std::make_shared<const Rotor>(seed_propeller_spec(RotationSense::counterclockwise, 8), polar);
    const double omega = 2500.0 * 2 * pi / 60;
    RotorWakeOptions o;
    o.dt = 2 * pi / (omega * 24);
    o.nominal_omega = omega;
    o.freestream_G = v0 * 6.0;
    const LiftingLineRotor m0(rotor, o);
    o.freestream_G = v1 * 6.0;
    const LiftingLineRotor m1(rotor, o);
    RotorPose pose;
    pose.omega = omega;
    pose.collective = 30.0 * pi / 180.0;
    RotorWakeState s0 = m0.start(pose, 0.0, 0.0, uniform(6.0 * (v1 - v0))), s1 = m1.start(pose);
    for (int k = 0; k < 30; ++k) {
      m0.advance(s0, pose);
      m1.advance(s1, pose);
    }
    const double dT = std::fabs(s0.loads.thrust - s1.loads.thrust) / std::fabs(s1.loads.thrust);
    const double dFz = std::fabs(s0.loads.force_G.z() - s1.loads.force_G.z()) / std::fabs(s1.loads.thrust);
    const double dx = max_particle_distance(s0.particles, s1.particles);
    std::printf("rotor, external uniform velocity against the free stream (%zu particles): thrust %.2e, in-plane "
                "force %.2e relative, particles %.2e m (limit 1e-10; thrust %.1f N, F_z %.2f N)\n", s1.particles.size(), dT, dFz,
                dx, s1.loads.thrust, s1.loads.force_G.z());
    REQUIRE(s1.particles.size() > 0);
    REQUIRE(s0.particles.size() == s1.particles.size());
    CHECK(dT <= 1e-10);
    CHECK(dFz <= 1e-10);
    CHECK(dx <= 1e-10);
  }
}

TEST_CASE("vortex field: the analytic velocity gradient equals central differences of its velocity", "[unit]") {
  auto vf = std::make_shared<VortexField>(std::make_shared<DirectEvaluator>(), 0.1, true);
  vf->add_segment(Vec3(0.0, 0.5, 0.0), Vec3(0.0, 1.5, 0.1), 2.0);
  vf->add_segment(Vec3(0.0, 1.5, 0.1), Vec3(1.0, 1.6, 0.1), -1.0);
  ParticleSet src(4);
  src.add(0.5, 0.8, -0.2, 0.01, -0.02, 0.03, 0.15);
  src.add(-0.3, 1.2, 0.4, -0.02, 0.01, 0.01, 0.2);
  vf->add_particles(src);
  const VortexField& f = *vf;
  const FunctionField fd(
      [&f](const std::vector<Vec3>& p) {
        std::vector<Vec3> u(p.size(), Vec3::Zero());
        f.add_velocity(p, u);
        return u;
      },
      1e-5);
  ParticleSet tgt(3);
  tgt.add(0.2, 1.0, 0.3, 0, 0, 0, 0.1);
  tgt.add(0.7, 1.9, -0.1, 0, 0, 0, 0.1);
  tgt.add(-0.5, -1.0, 0.2, 0, 0, 0, 0.1);  // near the mirror images
  std::vector<Vec3> ua(3, Vec3::Zero()), ub(3, Vec3::Zero());
  std::vector<double> ga(27, 0.0), gb(27, 0.0);
  f.add_rates(tgt, ua, ga);
  fd.add_rates(tgt, ub, gb);
  double du = 0.0, dg = 0.0, gmax = 0.0;
  for (int i = 0; i < 3; ++i) du = std::max(du, (ua[i] - ub[i]).norm());
  for (int k = 0; k < 27; ++k) {
    dg = std::max(dg, std::fabs(ga[k] - gb[k]));
    gmax = std::max(gmax, std::fabs(ga[k]));
  }
  std::printf("vortex field: velocity %.2e m/s, gradient %.2e of its largest entry %.3g 1/s (limit 1e-6)\n", du,
              dg / gmax, gmax);
  double umax = 0.0;
  for (int i = 0; i < 3; ++i) umax = std::max(umax, ua[i].norm());
  CHECK(du <= 1e-13 * umax);  // the kernels with and without the gradient: round-off apart
  CHECK(dg <= 1e-6 * gmax);
  CHECK(f.segments() == 2);
  CHECK(f.particles() == 2);
}

TEST_CASE("external field: a field of segments alone is summed in the wing's own evaluation, as the same "
          "field added apart", "[regression]") {
  // A propeller's lines as the wing's wake sees them (VortexField, segments only): the models sum
  // them with their own sources in one evaluation (ExternalField::segment_spans). Beside a zero
  // FunctionField the sum has no segment spans, so the same lines are added apart, as before. With
  // direct summation the two differ by the order of the sums alone.
  // the field's own evaluator counts the evaluations with a gradient (add_rates: the lines at the
  // particles); summed in the wing's evaluation, the field is never asked for them
  struct Counting final : InducedVelocity {
    mutable int with_gradient = 0;
    void evaluate(const SourceSpan& S, const TargetSpan& T) const override {
      if (!T.gradient.empty()) ++with_gradient;
      DirectEvaluator().evaluate(S, T);
    }
  };
  auto counter = std::make_shared<Counting>();
  auto lines = std::make_shared<VortexField>(counter, 0.15, true);
  for (int k = 0; k < 8; ++k) {  // a ring of eight segments ahead of the wing and below it
    const double t0 = 2 * pi * k / 8, t1 = 2 * pi * (k + 1) / 8;
    lines->add_segment(Vec3(-1.0, 2.0 + 0.6 * std::cos(t0), -0.3 + 0.6 * std::sin(t0)),
                       Vec3(-1.0, 2.0 + 0.6 * std::cos(t1), -0.3 + 0.6 * std::sin(t1)), 3.0);
  }
  auto apart = std::make_shared<FieldSum>();
  apart->add(lines);
  apart->add(uniform(Vec3::Zero()));
  std::vector<SegmentSpan> spans;
  CHECK(lines->segment_spans(spans, true));
  CHECK(spans.size() == 1);
  CHECK(!lines->segment_spans(spans, false));  // images not as the model's
  CHECK(!apart->segment_spans(spans, true));
  CHECK(spans.size() == 1);  // nothing appended on false
  auto with_particles = std::make_shared<VortexField>(nullptr, 0.15, true);
  ParticleSet one(1);
  one.add(0.0, 1.0, 0.0, 0.01, 0.0, 0.0, 0.1);
  with_particles->add_particles(one);
  CHECK(!with_particles->segment_spans(spans, true));
  auto compare = [&](const auto& m, const char* name) {
    UvlmState s0 = m.start(FrameMotion{}, 0.0, lines), s1 = m.start(FrameMotion{}, 0.0, apart);
    counter->with_gradient = 0;
    for (int k = 0; k < 12; ++k) m.advance(s0, FrameMotion{});
    const int merged_calls = counter->with_gradient;
    for (int k = 0; k < 12; ++k) m.advance(s1, FrameMotion{});
    const int apart_calls = counter->with_gradient - merged_calls;
    std::printf("%s: the field's own evaluations at the particles: %d merged, %d apart\n", name, merged_calls, apart_calls);
    CHECK(merged_calls == 0);
    CHECK(apart_calls > 0);
    const double dF = (s0.loads.force - s1.loads.force).norm() / s1.loads.force.norm();
    const double dx = max_particle_distance(s0.particles, s1.particles);
    double dn = 0.0;
    for (std::size_t i = 0; i < s1.wake_nodes.size(); ++i) dn = std::max(dn, (s0.wake_nodes[i] - s1.wake_nodes[i]).norm());
    std::printf("%s, propeller lines in the wing's evaluation against added apart (%zu particles): force %.2e "
                "relative, particles %.2e m, wake nodes %.2e m (limit 1e-12)\n", name, s1.particles.size(), dF, dx, dn);
    REQUIRE(s1.particles.size() > 0);
    REQUIRE(s0.particles.size() == s1.particles.size());
    CHECK(dF <= 1e-12);
    CHECK(dx <= 1e-12);
    CHECK(dn <= 1e-12);
  };
  const Vec3 vinf(10.0, 0.0, 0.5);
  SECTION("vortex lattice") { compare(UvlmModel(build_surface(wing(false)), wing_options<UvlmOptions>(vinf)), "lattice"); }
  SECTION("surface panels") { compare(PanelModel(build_thick_surface(wing(true)), wing_options<PanelOptions>(vinf)), "panels"); }
}
