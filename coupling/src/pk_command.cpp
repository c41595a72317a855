#include "swirl/coupling/pk_command.hpp"
#include "swirl/aero/table.hpp"

#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/derivatives_command.hpp"
#include "swirl/coupling/pk.hpp"
#include "swirl/coupling/propeller_derivatives.hpp"
#include "swirl/coupling/ranges.hpp"
#include "swirl/coupling/strip_theory.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/coupling/trim_command.hpp"
#include "swirl/multibody/structure.hpp"

#include <array>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>

namespace swirl::coupling {
namespace {

using flutter::PropellerDerivatives;
using flutter::PropellerGeometry;
constexpr double kPi = std::numbers::pi;

struct Propeller {
  PropellerGeometry geometry;  // pitch_rad holds the twist relative to 0.75 R (no collective)
  double omega = 0;            // rad/s
  double collective = 0;       // rad, from the case (no trim)
  Eigen::MatrixXd T;           // 4 x n: [y_h, z_h, theta_y, theta_z] per free coordinate
  int pitch_dof = -1, yaw_dof = -1;
  double k_pitch = 0, k_yaw = 0;
};

// The linearised structure in its free coordinates, with the aerodynamic stations.
struct Linear {
  Eigen::MatrixXd M, C, K;
  flutter::StripModes wing;  // shapes per free coordinate
  std::vector<Propeller> props;
  std::vector<multibody::Mode> structural_modes;  // for the descriptions
  std::shared_ptr<const multibody::StructureModel> model;  // for describe_shape
  multibody::Linearization lin;
};

Linear linearise(const caseio::Case& c, const PkArgs& a) {
  StructureOptions so;
  so.propellers = !a.wing_alone;
  const std::shared_ptr<const multibody::StructureModel> model = build_structure(c, so);
  if (model->free_dofs() == 0)
    throw InputError(fmt::format("{}: nothing to analyse: no wing structure and no pylon hinges", c.file()));
  const auto state = model->initial_state();
  const multibody::Linearization lin = multibody::linearize(*model, state);
  Linear L;
  L.M = lin.M;
  L.C = lin.C;
  L.K = lin.K;
  L.structural_modes = multibody::modes(*model, state).modes;
  L.model = model;
  L.lin = lin;
  const int n = model->free_dofs();
  if (c.has("wing.structure")) {
    const int ne = static_cast<int>(c.integer("wing.structure.elements"));
    multibody::Structure st(*model);
    const double b = 0.5 * c.real("wing.chord");
    const double a_ea = 2.0 * c.real("wing.structure.elastic_axis") - 1.0;
    L.wing.heave.resize(ne, n);
    L.wing.pitch.resize(ne, n);
    for (int k = 0; k < ne; ++k) {
      const int m0 = model->marker("node" + std::to_string(k)), m1 = model->marker("node" + std::to_string(k + 1));
      const double y0 = st.marker(m0).p_G.y(), y1 = st.marker(m1).p_G.y();
      L.wing.strips.push_back({0.5 * (y0 + y1), y1 - y0, b, a_ea});
      // segment k is rigid: its mid-point moves as the mean of its end nodes, and it turns as
      // node k + 1's frame (which belongs to segment k)
      L.wing.heave.row(k) = 0.5 * (lin.marker_jacobians[m0].row(2) + lin.marker_jacobians[m1].row(2));
      L.wing.pitch.row(k) = lin.marker_jacobians[m1].row(4);
    }
  }
  if (!a.wing_alone && c.text("interaction") != "none") {
    for (std::size_t i = 0; i < c.count("propellers"); ++i) {
      const std::string p = fmt::format("propellers.{}", i);
      Propeller pr;
      PropellerGeometry& g = pr.geometry;
      g.blades = static_cast<int>(c.integer(p + ".blades"));
      g.radius = c.real(p + ".radius");
      g.hub_radius = c.real(p + ".hub_radius");
      const auto chord = c.table(p + ".chord"), twist = c.table(p + ".twist");
      std::vector<double> tx, tv;
      for (const auto& r : twist) {
        tx.push_back(r[0]);
        tv.push_back(r[1]);
      }
      const double t75 = aero::interpolate_clamped(tx, tv, 0.75);
      std::vector<double> cx, cv;
      for (const auto& r : chord) {
        cx.push_back(r[0]);
        cv.push_back(r[1]);
      }
      for (int k = 0; k <= 40; ++k) {
        const double x = c.real(p + ".hub_radius") / g.radius + (1.0 - c.real(p + ".hub_radius") / g.radius) * k / 40.0;
        g.r_over_R.push_back(x);
        g.chord.push_back(aero::interpolate_clamped(cx, cv, x));
        g.pitch_rad.push_back((aero::interpolate_clamped(tx, tv, x) - t75) * kPi / 180.0);
      }
      g.rotation_sign = c.text(p + ".rotation") == "counterclockwise" ? -1 : 1;
      pr.omega = c.real(p + ".rpm") * 2 * kPi / 60.0;
      pr.collective = c.has(p + ".collective") ? c.radians(p + ".collective") : 0.0;
      const auto& J = lin.marker_jacobians[model->marker("hub" + std::to_string(i))];
      pr.T.resize(4, n);
      pr.T.row(0) = J.row(1);
      pr.T.row(1) = J.row(2);
      pr.T.row(2) = J.row(4);
      pr.T.row(3) = J.row(5);
      const auto& names = model->dof_names();
      for (int j = 0; j < n; ++j) {
        if (names[j] == fmt::format("pylon{}.pitch", i)) pr.pitch_dof = j;
        if (names[j] == fmt::format("pylon{}.yaw", i)) pr.yaw_dof = j;
      }
      if (c.has(p + ".pylon")) {
        pr.k_pitch = c.real(p + ".pylon.pitch_stiffness");
        pr.k_yaw = c.real(p + ".pylon.yaw_stiffness");
      }
      L.props.push_back(std::move(pr));
    }
  }
  return L;
}

// Blade-element trim of one propeller at speed U: the collective (rad) for zero torque
// (windmilling) or the given thrust, by bisection over +-25 deg about the inflow angle at 0.75 R.
double trim_collective(const caseio::Case& c, const Propeller& pr, double rho, double U, std::size_t index) {
  const std::string cond = c.text("trim.condition");
  if (cond == "none") return pr.collective;
  const double phi75 = std::atan2(U, pr.omega * 0.75 * pr.geometry.radius);
  auto eval = [&](double col) {
    PropellerGeometry g = pr.geometry;
    for (double& b : g.pitch_rad) b += col;
    const PropellerDerivatives d = flutter::propeller_derivatives(g, rho, U, pr.omega);
    return cond == "windmilling" ? d.torque : d.thrust - c.real("trim.thrust");
  };
  double lo = phi75 - 25 * kPi / 180, hi = phi75 + 25 * kPi / 180;
  double flo = eval(lo), fhi = eval(hi);
  if (flo * fhi > 0) {
    if (cond == "thrusting")
      c.fail("trim.thrust", fmt::format("{} N is out of reach at {} m/s: blade elements give {:.0f} .. {:.0f} N "
                                        "within 25 deg of the inflow angle (propeller {})",
                                        c.real("trim.thrust"), U, flo + c.real("trim.thrust"),
                                        fhi + c.real("trim.thrust"), index));
    throw RunError(fmt::format("trim of propeller {} at {} m/s did not converge: no zero-torque collective "
                               "within 25 deg of the inflow angle", index, U));
  }
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi), fm = eval(mid);
    if ((fm > 0) == (fhi > 0)) {
      hi = mid;
      fhi = fm;
    } else {
      lo = mid;
    }
  }
  return 0.5 * (lo + hi);
}

// The reduced model: the lowest undamped modes of (K, M) as the basis.
struct Reduced {
  Eigen::MatrixXd Phi, M, C, K;
  flutter::StripModes wing;
  std::vector<Eigen::MatrixXd> T;
};

// The structure in the basis Phi (columns: shapes over the free coordinates).
Reduced project(const Linear& L, const Eigen::MatrixXd& K, Eigen::MatrixXd Phi) {
  Reduced r;
  r.Phi = std::move(Phi);
  const Eigen::Index m = r.Phi.cols();
  r.M = r.Phi.transpose() * L.M * r.Phi;
  r.C = r.Phi.transpose() * L.C * r.Phi;
  r.K = r.Phi.transpose() * K * r.Phi;
  r.wing.strips = L.wing.strips;
  if (!L.wing.strips.empty()) {
    r.wing.heave = L.wing.heave * r.Phi;
    r.wing.pitch = L.wing.pitch * r.Phi;
  } else {
    r.wing.heave.resize(0, m);
    r.wing.pitch.resize(0, m);
  }
  for (const auto& p : L.props) r.T.push_back(p.T * r.Phi);
  return r;
}

Reduced reduce(const Linear& L, const Eigen::MatrixXd& K, int modes) {
  const Eigen::MatrixXd Ms = 0.5 * (L.M + L.M.transpose()), Ks = 0.5 * (K + K.transpose());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Ks, Ms);
  if (es.info() != Eigen::Success) throw RunError("p-k: the structural eigenproblem failed");
  const int n = static_cast<int>(L.M.rows());
  return project(L, K, es.eigenvectors().leftCols(std::min(modes, n)));
}

// The propeller standing alone: its pylon on a rigid support (every coordinate but the hinges'
// pitch and yaw clamped), in the basis of the clamped system's two modes. The wing's strips see
// no motion in this basis, so only the propeller's derivatives act.
Reduced reduce_pylon(const Linear& L, const Eigen::MatrixXd& K, const Propeller& p) {
  const std::array<int, 2> q{p.pitch_dof, p.yaw_dof};
  Eigen::Matrix2d Ms, Ks;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      Ms(i, j) = 0.5 * (L.M(q[i], q[j]) + L.M(q[j], q[i]));
      Ks(i, j) = 0.5 * (K(q[i], q[j]) + K(q[j], q[i]));
    }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> es(Ks, Ms);
  if (es.info() != Eigen::Success) throw RunError("whirl map: the pylon's eigenproblem failed");
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(L.M.rows(), 2);
  for (int i = 0; i < 2; ++i) Phi.row(q[i]) = es.eigenvectors().row(i);
  return project(L, K, std::move(Phi));
}

struct Aero {
  const caseio::Case* c = nullptr;
  const Linear* L = nullptr;
  double rho = 0, lift_slope = 0;
  std::shared_ptr<std::map<double, std::vector<std::pair<double, PropellerDerivatives>>>> cache =
      std::make_shared<std::map<double, std::vector<std::pair<double, PropellerDerivatives>>>>();

  // (collective, derivatives) of every propeller at speed U
  const std::vector<std::pair<double, PropellerDerivatives>>& props(double U) const {
    auto it = cache->find(U);
    if (it != cache->end()) return it->second;
    std::vector<std::pair<double, PropellerDerivatives>> v;
    for (std::size_t i = 0; i < L->props.size(); ++i) {
      const Propeller& p = L->props[i];
      if (bem) {
        v.push_back(bem_derivatives(i, U));
        continue;
      }
      const double col = trim_collective(*c, p, rho, U, i);
      PropellerGeometry g = p.geometry;
      for (double& b : g.pitch_rad) b += col;
      v.emplace_back(col, flutter::propeller_derivatives(g, rho, U, p.omega));
    }
    return cache->emplace(U, std::move(v)).first->second;
  }

  // --derivatives bem: the quasi-steady derivatives with the induced flow by local momentum
  // (propeller_derivatives.hpp), the case's polar, losses and swirl; trimmed at each speed by the
  // steady BEM of the same options
  bool bem = false;
  // the blade-element rotor of propeller i, built from the case once (its polar is read from a file)
  std::shared_ptr<std::map<std::size_t, aero::Rotor>> rotors = std::make_shared<std::map<std::size_t, aero::Rotor>>();
  const aero::Rotor& rotor_of(std::size_t i) const {
    auto it = rotors->find(i);
    if (it == rotors->end()) it = rotors->emplace(i, rotor_from_case(*c, i)).first;
    return it->second;
  }
  std::pair<double, PropellerDerivatives> bem_derivatives(std::size_t i, double U) const {
    const aero::Rotor& rotor = rotor_of(i);
    const aero::BemOptions bo = aero::bem_options(rotor);
    const double omega = L->props[i].omega;
    const std::string cond = c->text("trim.condition");
    double col = L->props[i].collective;
    check_thrust_reachable(*c, rotor, U, omega, rho);  // bad input: exit 2 naming trim.thrust
    try {
      if (cond != "none") {
        aero::TrimTarget target;
        if (cond == "thrusting") {
          target.kind = aero::TrimTarget::Kind::thrust;
          target.thrust = c->real("trim.thrust");
        }
        col = aero::trim_collective_bem(rotor, U, omega, rho, target, bo).collective;
      }
      return {col, flutter::propeller_derivatives_bem(rotor, col, rho, U, omega, bo)};
    } catch (const aero::TrimUnreachableError& e) {
      trim_failed(*c, i, U, e);
    } catch (const std::runtime_error& e) {
      throw RunError(fmt::format("p-k: the BEM of propeller {} at {} m/s failed: {}", i, U, e.what()));
    }
  }

  // --derivatives identified: at each speed of the sweep and for each propeller, the derivatives
  // identified from the blade-element / Pitt-Peters rotor (trimmed at that speed) at the reduced
  // frequencies k_id; between them linear in k and in U (the flutter refinement and the
  // divergence search use speeds between the sweep's)
  bool identified = false;
  std::vector<double> id_speeds;
  std::vector<double> k_id = {0.1, 0.5, 1.0};
  using Table = std::vector<PropellerDerivatives>;  // one per k_id
  std::shared_ptr<std::map<double, std::vector<Table>>> id_cache = std::make_shared<std::map<double, std::vector<Table>>>();

  bool quiet = true;  // else progress of each identification on stderr
  const std::vector<Table>& identified_at(double U) const {
    auto it = id_cache->find(U);
    if (it != id_cache->end()) return it->second;
    std::vector<Table> v;
    for (std::size_t i = 0; i < L->props.size(); ++i) {
      const aero::Rotor& rotor = rotor_of(i);
      aero::RotorState settled;
      const double col = trimmed_collective_axial(*c, i, rotor, settled, U);
      Table t;
      for (double k : k_id) {
        const auto t0 = std::chrono::steady_clock::now();
        t.push_back(identify_derivatives(rotor, settled, col, rho, U, L->props[i].omega, k));
        if (!quiet)
          std::cerr << fmt::format("identified: propeller {} at {} m/s, k = {} ({:.1f} s)\n", i, U, k,
                                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      v.push_back(std::move(t));
    }
    return id_cache->emplace(U, std::move(v)).first->second;
  }

  // K + i w C of propeller i at speed U; identified derivatives are interpolated linearly in
  // k = w R / U between the identification points (held constant outside them)
  Eigen::Matrix4cd hub_operator(std::size_t i, double U, double w) const {
    const std::complex<double> iw(0.0, w);
    if (!identified) {
      const PropellerDerivatives& d = props(U)[i].second;
      return d.K.cast<std::complex<double>>() + iw * d.C.cast<std::complex<double>>();
    }
    // between the sweep's speeds (where the rotor is trimmed and identified) linearly in U
    std::size_t a = 0;
    while (a + 1 < id_speeds.size() && U > id_speeds[a + 1]) ++a;
    const std::size_t b = std::min(a + 1, id_speeds.size() - 1);
    const double g = b == a ? 0.0 : std::clamp((U - id_speeds[a]) / (id_speeds[b] - id_speeds[a]), 0.0, 1.0);
    const double k = std::fabs(w) * L->props[i].geometry.radius / U;
    std::size_t j = 0;
    while (j + 2 < k_id.size() && k > k_id[j + 1]) ++j;
    const double f = std::clamp((k - k_id[j]) / (k_id[j + 1] - k_id[j]), 0.0, 1.0);
    Eigen::Matrix4d K = Eigen::Matrix4d::Zero(), C = Eigen::Matrix4d::Zero();
    for (const auto& [Us, wu] : {std::pair{id_speeds[a], 1.0 - g}, std::pair{id_speeds[b], g}}) {
      const Table& t = identified_at(Us)[i];
      K += wu * ((1 - f) * t[j].K + f * t[j + 1].K);
      C += wu * ((1 - f) * t[j].C + f * t[j + 1].C);
    }
    return K.cast<std::complex<double>>() + iw * C.cast<std::complex<double>>();
  }

  flutter::AeroOperator op(const Reduced& r) const {
    return [this, &r](double U, double w) {
      const Eigen::Index m = r.M.rows();
      Eigen::MatrixXcd Q = Eigen::MatrixXcd::Zero(m, m);
      if (U <= 0.0) return Q;
      if (!r.wing.strips.empty()) Q += flutter::strip_forces(r.wing, rho, U, w, lift_slope);
      for (std::size_t i = 0; i < L->props.size(); ++i) {
        const Eigen::Matrix4cd H = hub_operator(i, U, w);
        Q += r.T[i].transpose() * H * r.T[i];
      }
      return Q;
    };
  }
};

std::string describe(const Linear& L, double f_hz) {
  const multibody::Mode* best = nullptr;
  for (const auto& m : L.structural_modes)
    if (!best || std::fabs(m.frequency_hz - f_hz) < std::fabs(best->frequency_hz - f_hz)) best = &m;
  return best ? best->description : "";
}

// The flutter root's make-up in the structure's terms (multibody::describe_shape): its shape in
// the free coordinates, Phi q, by strain-energy shares and whirl sense.
// pk.json's names of the strain-energy groups (multibody::Mode::energy_share's order).
constexpr const char* kGroupKeys[5] = {"flap_bending", "torsion", "in_plane_bending", "pylon_pitch", "pylon_yaw"};

nlohmann::json makeup(const Linear& L, const Reduced& r, const Eigen::VectorXcd& q) {
  const multibody::ShapeMakeup mk = multibody::describe_shape(*L.model, L.lin, r.Phi.cast<std::complex<double>>() * q);
  nlohmann::json share;
  for (int g = 0; g < 5; ++g) share[kGroupKeys[g]] = mk.energy_share[g];
  return {{"description", mk.description},
          {"strain_energy_share", share},
          {"whirl", mk.whirl > 0 ? "forward" : mk.whirl < 0 ? "backward" : "none"}};
}

std::string makeup_text(const nlohmann::json& m) {
  const char* words[5] = {"flap", "torsion", "in-plane", "pylon pitch", "pylon yaw"};
  std::string s = m["description"].get<std::string>() + " (strain energy:";
  bool first = true;
  for (int g = 0; g < 5; ++g) {
    const double w = m["strain_energy_share"][kGroupKeys[g]].get<double>();
    if (w < 0.005) continue;
    s += fmt::format("{} {} {:.0f} %", first ? "" : ",", words[g], 100 * w);
    first = false;
  }
  return s + ")";
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}

// Static divergence in the range of the sweep: the lowest speed where det(K - Re Q(U, 0)) changes
// sign, sought from the first speed in steps of at most max_step (the p-k's continuation step)
// and refined by bisection. The aerodynamics are asked for at no speed below the first (a
// windmilling propeller has no trim at low speeds); where the determinant at the first speed
// already has the other sign than the structure's at rest, divergence lies below the range.
struct Divergence {
  std::optional<double> speed;
  bool below_first = false;
};
Divergence divergence(const Reduced& r, const flutter::AeroOperator& Q, const std::vector<double>& speeds,
                      double max_step) {
  auto det = [&](double U) { return U > 0 ? (r.K - Q(U, 1e-6).real()).determinant() : r.K.determinant(); };
  Divergence out;
  double prevU = speeds.front(), prev = det(prevU);
  if (speeds.front() > 0 && (prev > 0) != (r.K.determinant() > 0)) {
    out.below_first = true;
    return out;
  }
  for (std::size_t i = 1; i < speeds.size(); ++i) {
    const double from = speeds[i - 1], to = speeds[i];
    const int n = std::max(1, static_cast<int>(std::ceil((to - from) / max_step - 1e-9)));
    for (int k = 1; k <= n; ++k) {
      const double U = k == n ? to : from + (to - from) * k / n;
      const double d = det(U);
      if ((d > 0) != (prev > 0)) {
        double a = prevU, b = U, fa = prev;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (a + b), fm = det(mid);
          if ((fm > 0) == (fa > 0)) {
            a = mid;
            fa = fm;
          } else {
            b = mid;
          }
        }
        out.speed = 0.5 * (a + b);
        return out;
      }
      prevU = U;
      prev = d;
    }
  }
  return out;
}

}  // namespace

int run_pk(const caseio::Case& c, const PkArgs& a) {
  const auto t_start = std::chrono::steady_clock::now();
  if (a.speeds.empty() && !a.whirl_map) throw InputError("swirl pk: give --speeds A:B:STEP (m/s) or --whirl-map");
  const std::vector<double> speeds = a.speeds.empty() ? std::vector<double>{} : parse_range(a.speeds, "--speeds", "m/s", true);
  if (a.modes < 1) throw InputError("--modes must be >= 1");
  // a windmilling rotor turns in a free stream: at 0 m/s no collective gives zero torque (the
  // strip derivatives' torque vanishes for every collective there, and a bisection would return
  // a bound of its bracket)
  if (!speeds.empty() && speeds.front() <= 0 && !a.wing_alone && c.count("propellers") > 0 &&
      c.text("trim.condition") == "windmilling")
    throw InputError(fmt::format("--speeds {}: starts at 0 m/s, where the windmilling propeller (trim.condition: "
                                 "windmilling) has no trim; start the speeds above 0, or give trim.condition: "
                                 "none with a collective", a.speeds));
  if (a.whirl_map) {
    if (a.wing_alone || c.count("propellers") == 0)
      c.fail("propellers", "--whirl-map needs a propeller");
    if (!c.has("propellers.0.pylon"))
      c.fail("propellers.0", "--whirl-map needs the pylon hinges ('propellers.0.pylon')");
    if (c.text("interaction") == "none")
      c.fail("interaction", "--whirl-map needs the propeller aerodynamics (interaction hybrid or fully_coupled)");
  }
  if (!a.wing_alone && c.count("propellers") > 0 && c.text("interaction") != "none")
    for (std::size_t i = 0; i < c.count("propellers"); ++i)
      if (c.real(fmt::format("propellers.{}.rpm", i)) <= 0)
        c.fail(fmt::format("propellers.{}.rpm", i), "whirl derivatives need a spinning rotor (rpm > 0)");

  const Linear L = linearise(c, a);
  const double rho = c.real("flow.density");
  double lift_slope = 2.0 * kPi;
  if (a.finite_span && !L.wing.strips.empty()) {
    // full-span aspect ratio of the planform the half wing stands for
    const double s = c.real("wing.semi_span"), chord = c.real("wing.chord");
    const double AR = c.text("wing.root") == "symmetry" ? 2.0 * s / chord : s / chord;
    lift_slope = 2.0 * kPi * AR / (AR + 2.0);
  }
  Aero aero;
  aero.c = &c;
  aero.L = &L;
  aero.rho = rho;
  aero.lift_slope = lift_slope;
  if (a.derivatives == "identified") {
    // the forced motion's frequency is k U / R: nothing to force at rest
    if (!speeds.empty() && speeds.front() <= 0)
      throw InputError(fmt::format("--speeds {}: --derivatives identified needs speeds above 0 m/s (the forced "
                                   "motion's frequency is k U / R)", a.speeds));
    if (L.props.empty()) c.fail("propellers", "--derivatives identified needs a propeller with its aerodynamics");
    if (a.whirl_map) throw InputError("--derivatives identified is for --speeds (the whirl map uses quasi-steady derivatives)");
    aero.identified = true;
    aero.quiet = a.quiet;
    aero.id_speeds = speeds;
    std::sort(aero.id_speeds.begin(), aero.id_speeds.end());
    if (!a.quiet)
      std::cerr << fmt::format("identifying the whirl derivatives at {} speeds x {} reduced frequencies...\n",
                               speeds.size(), aero.k_id.size());
  } else if (a.derivatives == "bem") {
    if (L.props.empty()) c.fail("propellers", "--derivatives bem needs a propeller with its aerodynamics");
    // the map tracks its roots from a quarter of the case speed, where a windmilling trim by
    // momentum theory enters the turbulent-wake state (outside the BEM's momentum region)
    if (a.whirl_map) throw InputError("--derivatives bem is for --speeds (the whirl map uses quasi-steady derivatives)");
    aero.bem = true;
  } else if (a.derivatives != "quasi-steady") {
    throw InputError(fmt::format("--derivatives {}: expected quasi-steady, bem or identified", a.derivatives));
  }
  const std::filesystem::path dir = c.text("output.dir");
  nlohmann::json summary;
  summary["lift_slope_per_rad"] = lift_slope;
  if (!L.props.empty())
    summary["propeller_derivatives"] =
        aero.identified ? nlohmann::json{{"kind", "identified"},
                                         {"model", "blade elements with Pitt-Peters inflow, trimmed at each speed"},
                                         {"reduced_frequencies", aero.k_id},
                                         {"speeds_mps", aero.id_speeds},
                                         {"between", "linear in k = w R / U and in U, constant outside"}}
                        : aero.bem ? nlohmann::json{{"kind", "bem"},
                                                    {"model", "quasi-steady blade-element momentum (local momentum per "
                                                              "element and azimuth, the case's polar, losses and swirl), "
                                                              "trimmed by the steady BEM at each speed"}}
                        : nlohmann::json{{"kind", "quasi-steady"}, {"model", "blade-element strip theory (Houbolt & Reed)"}};
  summary["structural_modes_kept"] = std::min<long>(a.modes, L.M.rows());

  if (!speeds.empty()) {
    const Reduced r = reduce(L, L.K, a.modes);
    const flutter::AeroOperator Q = aero.op(r);
    flutter::PkOptions po;
    if (!a.quiet) {
      const auto t0 = std::chrono::steady_clock::now();
      po.progress = [t0](const std::string& what) {
        std::cerr << fmt::format("{}  (elapsed {:.1f} s)\n", what,
                                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      };
    }
    const flutter::PkSolver solver(r.M, r.C, r.K, Q, po);
    const flutter::PkResult res = solver.sweep(speeds);
    const auto roots0 = solver.structural_roots();
    std::string csv = "speed_mps,mode,frequency_hz,damping_ratio,reduced_frequency,converged,description\n";
    int unconverged = 0, shared = 0;
    for (const auto& s : res.speeds) shared += s.shared_roots;
    // the reduced frequency on the wing's root semi-chord; a propeller alone, on its radius
    const double bref = !L.wing.strips.empty() ? L.wing.strips.front().b
                        : !L.props.empty()     ? L.props.front().geometry.radius
                                               : 0.0;
    for (const auto& s : res.speeds)
      for (std::size_t m = 0; m < s.modes.size(); ++m) {
        const auto& root = s.modes[m];
        unconverged += !root.converged;
        const double k = s.speed > 0 && bref > 0 ? root.p.imag() * bref / s.speed : 0.0;
        csv += fmt::format("{:.10g},{},{:.10g},{:.10g},{:.6g},{},{}\n", s.speed, m + 1, root.frequency_hz,
                           root.damping_ratio, k, root.converged ? 1 : 0,
                           quoted(describe(L, roots0[m].frequency_hz)));
      }
    output::write_file_atomic(dir / "pk.csv", csv);
    const Divergence div = divergence(r, Q, speeds, flutter::PkOptions{}.max_speed_step);
    nlohmann::json j;
    j["reduced_frequency"] = !L.wing.strips.empty() ? "omega b / U, b the root semi-chord"
                             : !L.props.empty()     ? "omega R / U, R the (first) propeller's tip radius"
                                                    : "0: no reference length";
    j["reduced_frequency_length_m"] = bref;
    if (res.flutter) {
      j["flutter_speed_mps"] = res.flutter->speed_mps;
      j["flutter_frequency_hz"] = res.flutter->frequency_hz;
      j["flutter_mode"] = res.flutter->mode + 1;
      j["flutter_mode_description"] = describe(L, roots0[res.flutter->mode].frequency_hz);
      j["flutter_mode_at_flutter"] = makeup(L, r, res.flutter->shape);
      j["bracket"] = {res.flutter->bracket[0], res.flutter->bracket[1]};
    } else {
      j["flutter_speed_mps"] = nullptr;
      j["flutter_frequency_hz"] = nullptr;
      j["flutter_mode"] = nullptr;
      j["flutter_reason"] = fmt::format("no mode's damping turns negative between {} and {} m/s",
                                        speeds.front(), speeds.back());
      if (res.unstable_at_first_speed) {
        const auto& first = res.speeds.front();
        const auto& root = first.modes[static_cast<std::size_t>(*res.unstable_at_first_speed)];
        j["flutter_reason"] = fmt::format("already unstable at the lowest speed, {} m/s: mode {} ({:.3f} Hz, damping "
                                          "ratio {:.5f}); flutter lies below it",
                                          first.speed, *res.unstable_at_first_speed + 1, root.frequency_hz,
                                          root.damping_ratio);
      }
    }
    const std::string no_divergence =
        div.below_first ? fmt::format("already past a static divergence at the lowest speed, {} m/s (det(K - Re Q) "
                                      "has the other sign than at rest); divergence lies below it", speeds.front())
                        : fmt::format("no static divergence between {} and {} m/s", speeds.front(), speeds.back());
    if (div.speed) {
      j["divergence_speed_mps"] = *div.speed;
    } else {
      j["divergence_speed_mps"] = nullptr;
      j["divergence_reason"] = no_divergence;
    }
    j["lift_slope_per_rad"] = lift_slope;
    if (summary.contains("propeller_derivatives")) j["propeller_derivatives"] = summary["propeller_derivatives"];
    j["structural_modes_kept"] = r.M.rows();
    j["unconverged_roots"] = unconverged;
    j["shared_roots"] = shared;
    if (!L.props.empty()) {
      nlohmann::json trims = nlohmann::json::array();
      for (double U : speeds) {
        nlohmann::json t;
        t["speed_mps"] = U;
        for (const auto& [col, d] : aero.props(U)) {
          t["collective_deg"].push_back(col * 180 / kPi);
          t["thrust_N"].push_back(d.thrust);
          t["torque_Nm"].push_back(d.torque);
        }
        trims.push_back(t);
      }
      j["propellers"] = trims;
    }
    output::write_file_atomic(dir / "pk.json", j.dump(2) + "\n");
    summary["pk"] = j;

    fmt::print("# p-k flutter of {}: {} structural modes, strip theory (lift slope {:.4f} /rad){}\n", c.file(),
               r.M.rows(), lift_slope,
               L.props.empty()   ? ""
               : aero.identified ? ", identified whirl derivatives at the hubs"
               : aero.bem        ? ", quasi-steady blade-element-momentum whirl derivatives at the hubs"
                                 : ", quasi-steady blade-element whirl derivatives at the hubs");
    fmt::print("{:>9} {:>5} {:>13} {:>14}  {}\n", "speed_mps", "mode", "frequency_hz", "damping_ratio",
               "least damped mode");
    for (const auto& s : res.speeds) {
      std::size_t crit = 0;
      for (std::size_t m = 1; m < s.modes.size(); ++m)
        if (s.modes[m].damping_ratio < s.modes[crit].damping_ratio) crit = m;
      fmt::print("{:>9.2f} {:>5} {:>13.4f} {:>14.5f}  {}\n", s.speed, crit + 1, s.modes[crit].frequency_hz,
                 s.modes[crit].damping_ratio, describe(L, roots0[crit].frequency_hz));
    }
    if (res.flutter)
      fmt::print("flutter: {:.2f} m/s at {:.3f} Hz ({:.2f} rad/s), mode {} ({}); at flutter: {}\n",
                 res.flutter->speed_mps, res.flutter->frequency_hz, 2 * kPi * res.flutter->frequency_hz,
                 res.flutter->mode + 1, describe(L, roots0[res.flutter->mode].frequency_hz),
                 makeup_text(j["flutter_mode_at_flutter"]));
    else
      fmt::print("flutter: none: {}\n", j["flutter_reason"].get<std::string>());
    if (div.speed) fmt::print("divergence: {:.2f} m/s\n", *div.speed);
    else fmt::print("divergence: {}\n", no_divergence);
    if (unconverged > 0)
      fmt::print(stderr, "swirl: warning: {} p-k roots did not converge (converged = 0 in pk.csv)\n", unconverged);
    if (shared > 0)
      fmt::print(stderr, "swirl: warning: {} times two tracked modes ended on one p-k root, even after {} halvings "
                         "of the speed step (shared_roots in pk.json)\n", shared, flutter::PkOptions{}.max_step_halvings);
  }

  if (a.whirl_map) {
    const std::vector<double> ratios = parse_range(a.ratios, "--ratios", "yaw/pitch stiffness ratio", true);
    if (ratios.front() <= 0) throw InputError(fmt::format("--ratios {}: ratios must be > 0", a.ratios));
    const Propeller& p0 = L.props.at(0);
    if (p0.pitch_dof < 0 || p0.yaw_dof < 0) throw std::logic_error("pylon coordinates not found");
    const double U = c.real("flow.speed");
    if (!(U > 0)) c.fail("flow.speed", "--whirl-map needs a freestream speed > 0");
    // least damping ratio at U for pitch stiffness kp, yaw stiffness ratio * kp
    auto margin = [&](double kp, double ratio, double& f_crit) {
      Eigen::MatrixXd K = L.K;
      K(p0.pitch_dof, p0.pitch_dof) += kp - p0.k_pitch;
      K(p0.yaw_dof, p0.yaw_dof) += ratio * kp - p0.k_yaw;
      const Reduced r = reduce_pylon(L, K, p0);
      const flutter::PkSolver solver(r.M, r.C, r.K, aero.op(r));
      const auto res = solver.sweep({0.25 * U, 0.5 * U, 0.75 * U, U});
      double zmin = 1e300;
      for (const auto& m : res.speeds.back().modes)
        if (m.damping_ratio < zmin) {
          zmin = m.damping_ratio;
          f_crit = m.frequency_hz;
        }
      return zmin;
    };
    std::string csv = "stiffness_ratio,pitch_stiffness_Nm_per_rad,yaw_stiffness_Nm_per_rad,frequency_hz\n";
    nlohmann::json map = nlohmann::json::array();
    fmt::print("# whirl map of {} at {} m/s: pylon stiffness for neutral stability\n", c.file(), U);
    fmt::print("{:>15} {:>26} {:>24} {:>13}\n", "yaw/pitch", "pitch_stiffness_Nm_per_rad", "yaw_stiffness_Nm_per_rad",
               "frequency_hz");
    for (double ratio : ratios) {
      double f = 0, lo = std::log(1e2), hi = std::log(1e9);
      const bool unstable_low = margin(std::exp(lo), ratio, f) < 0, stable_high = margin(std::exp(hi), ratio, f) >= 0;
      if (!(unstable_low && stable_high)) {
        csv += fmt::format("{:.6g},nan,nan,nan\n", ratio);
        fmt::print("{:>15.4f} {:>26} {:>24} {:>13}\n", ratio, "no crossing in 1e2..1e9", "", "");
        continue;
      }
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (margin(std::exp(mid), ratio, f) < 0) lo = mid;
        else hi = mid;
      }
      const double kp = std::exp(0.5 * (lo + hi));
      margin(kp, ratio, f);
      csv += fmt::format("{:.6g},{:.8g},{:.8g},{:.8g}\n", ratio, kp, ratio * kp, f);
      map.push_back({{"stiffness_ratio", ratio}, {"pitch_stiffness_Nm_per_rad", kp}, {"frequency_hz", f}});
      fmt::print("{:>15.4f} {:>26.1f} {:>24.1f} {:>13.4f}\n", ratio, kp, ratio * kp, f);
    }
    output::write_file_atomic(dir / "whirl_map.csv", csv);
    summary["whirl_map"] = map;
  }

  // an earlier pk's files of the part this one did not compute would sit beside this run.json
  std::vector<std::filesystem::path> stale;
  if (speeds.empty()) stale = {dir / "pk.csv", dir / "pk.json"};
  if (!summary.contains("whirl_map")) stale.push_back(dir / "whirl_map.csv");
  for (const auto& f : stale) {
    std::error_code ec;
    if (!std::filesystem::remove(f, ec) && ec)
      throw RunError(fmt::format("cannot remove the earlier {}: {}", f.string(), ec.message()));
  }

  output::RunInfo info;
  info.command_line = a.command_line;
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  info.extra["pk"] = summary;
  output::write_run_json(dir, c, info);
  return 0;
}

}  // namespace swirl::coupling
