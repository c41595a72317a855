#pragma once
// Internal to swirl_coupling: the fully coupled interaction (README, "With interaction:
// fully_coupled") shared by `swirl run`/`sweep` (coupled_run.cpp) and `swirl trim`
// (fully_coupled.cpp): a wing model and its lifting-line propellers in one flow, the hand-over of
// the propellers' particles to the wing's wake, and the trim with the wing present.
#include "swirl/aero/external.hpp"
#include "swirl/aero/panels.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/aero/uvlm.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/coupling/transfer.hpp"
#include "swirl/coupling/trim_command.hpp"
#include "swirl/multibody/structure.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace swirl::coupling {

using aero::Vec3;

inline const char* model_name(const aero::UvlmModel& m) { return m.options().polar ? "lifting lines" : "vortex lattice"; }
inline const char* model_name(const aero::PanelModel&) { return "surface panels"; }

// fully_coupled: a wing model and its lifting-line propellers in one flow (README, "With
// interaction: fully_coupled").
template <class Model>
struct Interaction {
  const Model& wing;
  std::vector<std::shared_ptr<const aero::LiftingLineRotor>> ll;
  Vec3 vinf;
  // interaction_paths: both (one flow); propellers_to_wing (the wing sees the propellers and their
  // wakes, each propeller sees only its own blades and wake and their mirror image); none (each
  // propeller in its own wake alone). With other than both, each propeller keeps its own particles
  // (they do not join the wing's wake).
  std::string paths = "both";

  bool wing_reaches_propellers() const { return paths == "both"; }
  // the propellers see each other only in the one flow: with propellers_to_wing each flies as
  // with none, so that the two differ by the wing's view of the propellers alone
  bool propellers_reach_propellers() const { return paths == "both"; }
  bool propellers_reach_wing() const { return paths != "none"; }

  // the wing's vorticity as the propellers see it, from a frozen copy of a wing state
  std::shared_ptr<const aero::ExternalField> wing_field(const aero::UvlmState& s) const {
    if (!wing_reaches_propellers()) return nullptr;
    auto frozen = std::make_shared<const aero::UvlmState>(s);
    const Model* w = &wing;
    const Vec3 v = vinf;
    return std::make_shared<aero::FunctionField>(
        [w, frozen, v](const std::vector<Vec3>& pts) {
          auto u = w->velocity_at(*frozen, pts);
          for (auto& x : u) x -= v;
          return u;
        },
        1e-3 * wing.core_radius());
  }
  // the propellers' vorticity (all but `skip`) as the wing sees it (skip = their count) or
  // another propeller does
  std::shared_ptr<aero::FieldSum> rotors_field(const std::vector<aero::RotorWakeState>& s, std::size_t skip) const {
    auto f = std::make_shared<aero::FieldSum>();
    if (!propellers_reach_wing()) return f;
    for (std::size_t j = 0; j < s.size(); ++j)
      if (j != skip) f->add(ll[j]->vortex_field(s[j]));
    return f;
  }
  // the field propeller i moves in over the step from chk: the wing's wing_n and, in the one flow,
  // the other propellers' at t_n
  std::shared_ptr<aero::FieldSum> field_of(const std::vector<aero::RotorWakeState>& chk, std::size_t i,
                                           const std::shared_ptr<const aero::ExternalField>& wing_n) const {
    auto field = propellers_reach_propellers() ? rotors_field(chk, i) : std::make_shared<aero::FieldSum>();
    field->add(wing_n);
    return field;
  }
  // every propeller's wake convected over the step from chk, in that field: the same for every
  // sub-iteration of the step (it depends on t_n alone), so computed once
  std::vector<aero::ConvectedRotorWake> convect_rotors(const std::vector<aero::RotorWakeState>& chk,
                                                       const std::shared_ptr<const aero::ExternalField>& wing_n) const {
    std::vector<aero::ConvectedRotorWake> out;
    for (std::size_t i = 0; i < ll.size(); ++i) {
      aero::RotorWakeState s = chk[i];
      s.external = field_of(chk, i, wing_n);
      out.push_back(ll[i]->convect_wake(s));
    }
    return out;
  }
  // one step of every propeller from the checkpoints to the poses, each in that field; with the
  // step's convected wakes (convect_rotors) when given, equal bit for bit
  void step_rotors(const std::vector<aero::RotorWakeState>& chk, const std::vector<aero::RotorPose>& poses,
                   const std::shared_ptr<const aero::ExternalField>& wing_n, std::vector<aero::RotorWakeState>& out,
                   const std::vector<aero::ConvectedRotorWake>* convected = nullptr) const {
    out = chk;
    for (std::size_t i = 0; i < ll.size(); ++i) {
      out[i].external = field_of(chk, i, wing_n);
      if (convected)
        ll[i]->advance(out[i], poses[i], (*convected)[i]);
      else
        ll[i]->advance(out[i], poses[i]);
    }
  }
  // the particles the propellers keep in their own wakes (0 with paths both: absorbed)
  static std::size_t own_wake_particles(const std::vector<aero::RotorWakeState>& r) {
    std::size_t n = 0;
    for (const auto& rs : r) n += rs.particles.size();
    return n;
  }
  // the largest particle stretch of those own wakes (1 when they have none)
  static double own_wake_stretch(const std::vector<aero::RotorWakeState>& r) {
    double m = 1.0;
    for (const auto& rs : r) m = std::max(m, aero::max_stretch(rs.particles));
    return m;
  }
  // the propellers' new particles join the wing's wake (with paths other than both they stay
  // with their propeller)
  void absorb(aero::UvlmState& w, std::vector<aero::RotorWakeState>& r) const {
    if (paths != "both") {
      for (auto& rs : r) rs.external.reset();
      w.external.reset();
      return;
    }
    for (auto& rs : r) {
      w.particles.append(rs.particles);
      w.particles_created += static_cast<long>(rs.particles.size());
      rs.particles = aero::ParticleSet(rs.particles.capacity());
      rs.external.reset();
    }
    w.external.reset();
  }
};

// run.json's name of the fully coupled propeller model, by interaction_paths.
inline std::string lines_model(const std::string& paths) {
  if (paths == "propellers_to_wing")
    return "lifting lines in their own particle wakes, seen by the wing, not seeing it (fully_coupled, "
           "interaction_paths: propellers_to_wing)";
  if (paths == "none")
    return "lifting lines in their own particle wakes, no interaction with the wing (fully_coupled, "
           "interaction_paths: none)";
  return "lifting lines in the wing's particle wake (fully_coupled)";
}

// The case's propellers as lifting-line rotors with the wing's wake settings.
// With interaction_paths other than both each keeps its own particles, for `steps` steps.
inline std::vector<std::shared_ptr<const aero::LiftingLineRotor>> lifting_line_rotors(const caseio::Case& c,
                                                                             const aero::UvlmOptions& o, bool mirror,
                                                                             long steps) {
  std::vector<std::shared_ptr<const aero::LiftingLineRotor>> ll;
  for (std::size_t i = 0; i < c.count("propellers"); ++i) {
    auto rotor = std::make_shared<const aero::Rotor>(rotor_from_case(c, i));
    aero::RotorWakeOptions ro = rotor_wake_options(c, i, o.freestream_G);
    ro.mirror_y = mirror;
    // the rotor keeps only the particles of one step: they join the wing's wake
    ro.particle_capacity = static_cast<std::size_t>(rotor->blades() * (rotor->spec().radial_elements + 2) + 16);
    if (c.text("interaction_paths") != "both")
      ro.particle_capacity *= static_cast<std::size_t>(std::max(steps, 0L) + 2);
    ll.push_back(std::make_shared<const aero::LiftingLineRotor>(rotor, ro, induced_evaluator(c)));
  }
  return ll;
}

// Rotations as vectors (axis times angle) and back.
inline Vec3 rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

inline Eigen::Matrix3d from_rotation_vector(const Vec3& phi) {
  const double a = phi.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

// The strong coupling's interface vector (coupled_run.cpp, pylon_run.cpp): 12 per frame,
// [p, phi (the rotation from rest as a vector), v, w].
inline Eigen::VectorXd pack_frames(const std::vector<NodeFrame>& f, const std::vector<NodeFrame>& rest) {
  Eigen::VectorXd z(12 * static_cast<Eigen::Index>(f.size()));
  for (std::size_t k = 0; k < f.size(); ++k) {
    const auto o = static_cast<Eigen::Index>(12 * k);
    z.segment<3>(o) = f[k].p;
    z.segment<3>(o + 3) = rotation_vector(f[k].R * rest[k].R.transpose());
    z.segment<3>(o + 6) = f[k].v;
    z.segment<3>(o + 9) = f[k].w;
  }
  return z;
}

inline std::vector<NodeFrame> unpack_frames(const Eigen::VectorXd& z, const std::vector<NodeFrame>& rest) {
  std::vector<NodeFrame> f(rest.size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    const auto o = static_cast<Eigen::Index>(12 * k);
    f[k].p = z.segment<3>(o);
    f[k].R = from_rotation_vector(z.segment<3>(o + 3)) * rest[k].R;
    f[k].v = z.segment<3>(o + 6);
    f[k].w = z.segment<3>(o + 9);
  }
  return f;
}

// A rotor on a moving hub frame h: the blade elements' inputs and the lifting lines' pose.
inline aero::RotorInputs hub_rotor_inputs(const NodeFrame& h, const Vec3& freestream_G, double omega, double density,
                                          double collective) {
  aero::RotorInputs in;
  in.freestream_G = freestream_G;
  in.R_GH = h.R;
  in.hub_velocity_H = h.R.transpose() * h.v;
  in.hub_angular_velocity_H = h.R.transpose() * h.w;
  in.omega = omega;
  in.density = density;
  in.collective = collective;
  return in;
}

inline aero::RotorPose hub_rotor_pose(const NodeFrame& h, double omega, double collective) {
  aero::RotorPose p;
  p.hub_G = h.p;
  p.R_GH = h.R;
  p.hub_velocity_G = h.v;
  p.pylon_angular_velocity_G = h.w;
  p.omega = omega;
  p.collective = collective;
  return p;
}

// The blended impulse F(t) = F0 (1 - cos(2 pi (t - t0) / T)) / 2 for t0 <= t <= t0 + T, else 0.
inline double blended_impulse(double t, double F0, double t0, double T) {
  if (t < t0 || t > t0 + T) return 0.0;
  return 0.5 * F0 * (1.0 - std::cos(2.0 * std::numbers::pi * (t - t0) / T));
}

// Its mean over the step [ta, tb] (ta < tb), in closed form: what a step under constant loads
// must carry so that the structure receives the impulse F0 T / 2 whatever the step (the mean of
// the two end samples gave 0.75 of it at T = 4/3 dt, and none at T <= dt).
inline double blended_impulse_mean(double ta, double tb, double F0, double t0, double T) {
  const double a = std::max(ta, t0), b = std::min(tb, t0 + T);
  if (!(b > a)) return 0.0;
  const double w = 2.0 * std::numbers::pi / T;
  return 0.5 * F0 * ((b - a) - (std::sin(w * (b - t0)) - std::sin(w * (a - t0))) / w) / (tb - ta);
}

inline NodeFrame frame_of(const multibody::MarkerState& ms) {
  NodeFrame n;
  n.p = ms.p_G;
  n.R = ms.R_GM;
  n.v = ms.v_G;
  n.w = ms.w_G;
  return n;
}

// The hub frames of the structure at rest (hub_i markers).
inline std::vector<NodeFrame> rest_hubs(const caseio::Case& c) {
  const auto model = build_structure(c);
  multibody::Structure s(*model);
  std::vector<NodeFrame> f;
  for (std::size_t i = 0; i < c.count("propellers"); ++i) f.push_back(frame_of(s.marker(model->marker("hub" + std::to_string(i)))));
  return f;
}

// Trim with the wing present (fully_coupled): the rigid wing at rest and the propellers on their
// hubs at rest march together from an impulsive start, at the run's time levels; after two
// revolutions at the starting collectives, each revolution's mean torque (windmilling: 0) or
// thrust (thrusting: trim.thrust) updates the collective of every propeller outside tolerance by
// the secant rule (by the steady blade-element slope first, and whenever the secant is below 1/4
// or above 4 times it: revolution-to-revolution scatter), at most 2 deg a step, until two
// revolutions in a row have every residual within |Q| <= 2e-5 rho n^2 D^5 or |T - T_target| <=
// 1e-4 rho n^2 D^4 (n in rev/s; for the seed propeller 0.8 N m and 2.2 N, about twice that
// scatter at a fixed collective); at most trim_revolutions revolutions, else a RunError. The
// revolution is the slowest propeller's.
struct LinesTrim {
  std::vector<double> collective, thrust, torque;
  int revolutions = 0;
  nlohmann::json log = nlohmann::json::array();
};
inline constexpr int trim_revolutions = 16;

// Steps per trim revolution: the slowest propeller's revolution, at least 4 steps.
inline long trim_steps_per_revolution(double omega_min, double dt) {
  return std::max(4L, std::lround(2.0 * std::numbers::pi / (omega_min * dt)));
}

// The secant iteration of the trim above for lifting-line rotors `rotors` at `poses`:
// march(poses, T, Q) flies one revolution (per_rev steps) at the poses' collectives from where
// the last one ended and sets each propeller's mean thrust T and torque Q over it.
template <class March>
LinesTrim secant_trim_lines(const caseio::Case& c, const std::vector<const aero::Rotor*>& rotors,
                            std::vector<aero::RotorPose> poses, March&& march, bool quiet) {
  const std::string cond = c.text("trim.condition");
  const bool thrust = cond == "thrusting";
  const double rho = c.real("flow.density"), U = c.real("flow.speed");
  const std::size_t np = rotors.size();
  std::vector<double> tol(np), slope(np);
  for (std::size_t i = 0; i < np; ++i) {
    const aero::Rotor& r = *rotors[i];
    const double n = poses[i].omega / (2.0 * std::numbers::pi), D = 2.0 * r.radius();
    tol[i] = thrust ? 1e-4 * rho * n * n * std::pow(D, 4) : 2e-5 * rho * n * n * std::pow(D, 5);
    const double h = 0.25 * std::numbers::pi / 180.0;
    const auto a = aero::solve_bem(r, U, poses[i].omega, rho, poses[i].collective - h);
    const auto b = aero::solve_bem(r, U, poses[i].omega, rho, poses[i].collective + h);
    slope[i] = thrust ? (b.thrust - a.thrust) / (2 * h) : (b.torque - a.torque) / (2 * h);
  }
  LinesTrim out;
  std::vector<double> prev_col(np, 0.0), prev_res(np, 0.0);
  std::vector<char> have_prev(np, 0);
  bool prev_within = false;
  for (int rev = 1; rev <= trim_revolutions; ++rev) {
    std::vector<double> T(np, 0.0), Q(np, 0.0);
    march(poses, T, Q);
    out.revolutions = rev;
    bool within = rev > 2;
    std::vector<double> res(np);
    for (std::size_t i = 0; i < np; ++i) {
      res[i] = thrust ? T[i] - c.real("trim.thrust") : Q[i];
      within = within && std::fabs(res[i]) <= tol[i];
      out.log.push_back({{"revolution", rev}, {"propeller", i}, {"collective_deg", poses[i].collective * 180.0 / std::numbers::pi},
                         {"thrust_N", T[i]}, {"torque_Nm", Q[i]}});
    }
    if (!quiet)
      std::cerr << fmt::format("fully coupled trim: revolution {}: collective {:.4f} deg, thrust {:.2f} N, torque {:.3f} N m\n",
                               rev, poses[0].collective * 180.0 / std::numbers::pi, T[0], Q[0]);
    // converged: two revolutions in a row within tolerance (the second flown at the same
    // collectives, so no transient of an update is accepted)
    const bool done = within && prev_within;
    prev_within = within;
    if (done) {
      for (std::size_t i = 0; i < np; ++i) {
        out.collective.push_back(poses[i].collective);
        out.thrust.push_back(T[i]);
        out.torque.push_back(Q[i]);
      }
      return out;
    }
    if (rev < 2 || within) continue;  // the wake develops at the starting collectives
    for (std::size_t i = 0; i < np; ++i) {
      if (std::fabs(res[i]) <= tol[i]) continue;
      // secant slope, unless noise makes it implausible: then the blade-element slope
      double s = slope[i];
      if (have_prev[i] && poses[i].collective != prev_col[i]) {
        const double sec = (res[i] - prev_res[i]) / (poses[i].collective - prev_col[i]);
        if (sec / slope[i] >= 0.25 && sec / slope[i] <= 4.0) s = sec;
      }
      prev_col[i] = poses[i].collective;
      prev_res[i] = res[i];
      have_prev[i] = true;
      const double max_step = 2.0 * std::numbers::pi / 180.0;
      poses[i].collective -= std::clamp(res[i] / s, -max_step, max_step);
    }
  }
  std::string worst;
  for (const auto& e : out.log) worst = e.dump();
  throw RunError(fmt::format("the fully coupled trim ({}) did not converge in {} revolutions at {} m/s; the last "
                             "revolution: {}", cond, trim_revolutions, U, worst));
}

template <class Model>
LinesTrim trim_lines_impl(const caseio::Case& c, const Interaction<Model>& ia, std::vector<aero::RotorPose> poses,
                          bool quiet) {
  const double dt = c.real("time.dt");
  const std::size_t np = ia.ll.size();
  double omega_min = 1e300;
  for (const auto& p : poses) omega_min = std::min(omega_min, p.omega);
  const long per_rev = trim_steps_per_revolution(omega_min, dt);
  aero::UvlmState w = ia.wing.start(aero::FrameMotion{}, 0.0);
  std::vector<aero::RotorWakeState> r;
  {
    const auto wf = ia.wing_field(w);
    for (std::size_t i = 0; i < np; ++i) r.push_back(ia.ll[i]->start(poses[i], 0.0, 0.0, wf));
    w = ia.wing.start(aero::FrameMotion{}, 0.0, ia.rotors_field(r, np));
  }
  auto march = [&](const std::vector<aero::RotorPose>& at, std::vector<double>& T, std::vector<double>& Q) {
    for (long k = 0; k < per_rev; ++k) {
      // the run's time levels: the propellers in the wing's flow at t_n, the wing's wake in
      // theirs at t_n, the wing's solve in theirs at t_n+1
      std::vector<aero::RotorWakeState> rn;
      ia.step_rotors(r, at, ia.wing_field(w), rn);
      w.external = ia.rotors_field(r, np);
      const aero::ConvectedWake cw = ia.wing.convect_wake(w);
      w.external = ia.rotors_field(rn, np);
      ia.wing.advance(w, aero::FrameMotion{}, cw);
      ia.absorb(w, rn);
      for (std::size_t i = 0; i < np; ++i) {
        // trapezoidal mean over the revolution
        const double wt = (k == per_rev - 1) ? 0.5 : 1.0;
        const double w0 = (k == 0) ? 0.5 : 0.0;
        T[i] += wt * rn[i].loads.thrust + w0 * r[i].loads.thrust;
        Q[i] += wt * rn[i].loads.torque + w0 * r[i].loads.torque;
      }
      r = std::move(rn);
    }
    for (std::size_t i = 0; i < np; ++i) {
      T[i] /= double(per_rev);
      Q[i] /= double(per_rev);
    }
  };
  std::vector<const aero::Rotor*> rotors;
  for (const auto& l : ia.ll) rotors.push_back(&l->rotor());
  return secant_trim_lines(c, rotors, std::move(poses), march, quiet);
}

// An isolated propeller's lifting lines in their own particle wake, trimmed by the same rules
// from an impulsive start at pose (the state kept in place: it is large; moved to *settled at the
// end when given: the wake developed over the trim's revolutions, the last two at the trimmed
// collective).
inline LinesTrim trim_isolated_lines_impl(const caseio::Case& c, const aero::LiftingLineRotor& m, aero::RotorPose pose,
                                          bool quiet, aero::RotorWakeState* settled = nullptr) {
  const long per_rev = trim_steps_per_revolution(pose.omega, c.real("time.dt"));
  aero::RotorWakeState s = m.start(pose);
  auto march = [&](const std::vector<aero::RotorPose>& at, std::vector<double>& T, std::vector<double>& Q) {
    for (long k = 0; k < per_rev; ++k) {
      const double T0 = s.loads.thrust, Q0 = s.loads.torque;
      m.advance(s, at[0]);
      // trapezoidal mean over the revolution
      const double wt = (k == per_rev - 1) ? 0.5 : 1.0;
      const double w0 = (k == 0) ? 0.5 : 0.0;
      T[0] += wt * s.loads.thrust + w0 * T0;
      Q[0] += wt * s.loads.torque + w0 * Q0;
    }
    T[0] /= double(per_rev);
    Q[0] /= double(per_rev);
  };
  LinesTrim out = secant_trim_lines(c, {&m.rotor()}, {pose}, march, quiet);
  if (settled) *settled = std::move(s);
  return out;
}

// An aerodynamic failure during a trim (non-finite, Newton, capacity) as a RunError.
template <class F>
LinesTrim trim_or_fail(F&& trim) {
  try {
    return trim();
  } catch (const aero::NonFiniteError& e) {
    throw RunError(fmt::format("the fully coupled trim failed: {}", e.what()));
  } catch (const aero::ConvergenceError& e) {
    throw RunError(fmt::format("the fully coupled trim failed: {}", e.what()));
  } catch (const aero::CapacityError& e) {
    throw RunError(fmt::format("the fully coupled trim failed: {}", e.what()));
  }
}

// The trim with the wing present, an aerodynamic failure a RunError.
template <class Model>
LinesTrim trim_lines(const caseio::Case& c, const Interaction<Model>& ia, std::vector<aero::RotorPose> poses,
                     bool quiet) {
  return trim_or_fail([&] { return trim_lines_impl(c, ia, std::move(poses), quiet); });
}

// The isolated propeller's trim, an aerodynamic failure a RunError.
inline LinesTrim trim_isolated_lines(const caseio::Case& c, const aero::LiftingLineRotor& m, const aero::RotorPose& pose,
                                     bool quiet, aero::RotorWakeState* settled = nullptr) {
  return trim_or_fail([&] { return trim_isolated_lines_impl(c, m, pose, quiet, settled); });
}

// run.json's record of the lifting lines' own trim before a run (isolated propeller, on a held hub
// or on its pylon): revolutions, the blade elements' starting collective, wall time, history.
inline nlohmann::json lines_trim_facts(const LinesTrim& t, double be_collective_rad, double wall_s) {
  return {{"revolutions", t.revolutions},
          {"blade_element_collective_deg", be_collective_rad * 180.0 / std::numbers::pi},
          {"wall_s", wall_s},
          {"history", t.log}};
}

// An isolated propeller's VTK snapshots (output.vtk_every > 0), for run.json: lifting lines draw
// blades, wake panels and particles; blade elements draw their blades alone (their inflow is a
// state, not a wake). "" when off.
inline std::string propeller_vtk_note(long vtk_every, bool lines, bool pylon = false) {
  if (vtk_every <= 0) return {};
  const std::string structure = pylon ? "the pylon (structure_*.vtk) and " : "";
  if (lines) return fmt::format("{}blades, wake panels and particles every {} steps in vtk/", structure, vtk_every);
  return fmt::format("{}the blade elements (blades_*.vtk; no wake: their inflow is the Pitt-Peters state's) every {} "
                     "steps in vtk/", structure, vtk_every);
}

// A wing run's VTK snapshots, for run.json: what the files hold (vtk.hpp); propellers with
// interaction none have no aerodynamics and are not drawn. "" when off.
inline std::string wing_vtk_note(long vtk_every, bool structure, std::size_t propellers, const std::string& interaction) {
  if (vtk_every <= 0) return {};
  std::string what = structure ? "the wing's surface, wake panels and particles and the structure (beam, pylons)"
                               : "the wing's surface, wake panels and particles";
  if (propellers > 0 && interaction == "fully_coupled") what += ", the propellers' blades and wake panels";
  if (propellers > 0 && interaction == "hybrid") what += ", the propellers' blade elements (no wake)";
  std::string note = fmt::format("{} every {} steps in vtk/", what, vtk_every);
  if (propellers > 0 && interaction == "none") note += "; the propellers not drawn: interaction none gives them no aerodynamics";
  return note;
}

// The message of a strong-coupling step that reached coupling.max_iterations (wing or pylon).
inline std::string coupling_failure_message(long step, double t, double residual, int iterations, double tolerance,
                                            const std::string& acceleration, const std::string& dir) {
  return fmt::format("the coupling did not converge at step {} (t = {} s): relative residual {:.3e} after {} "
                     "iterations (coupling.tolerance {:.1e}, acceleration {}); the output of the last good step is "
                     "in {}", step, t, residual, iterations, tolerance, acceleration, dir);
}

/// The wing's aerodynamic options, with the particle capacity for the propellers' particles of the
/// run and of the trim before it (interaction: fully_coupled).
aero::UvlmOptions fully_coupled_options(const caseio::Case& c, const aero::WingSpec& spec);

// The steps a fully coupled run marches, its trim's included.
long fully_coupled_steps(const caseio::Case& c);

}  // namespace swirl::coupling
