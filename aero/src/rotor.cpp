#include "swirl/aero/rotor.hpp"
#include "swirl/aero/table.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace swirl::aero {
namespace {

constexpr double pi = std::numbers::pi;

void check_table(const std::vector<double>& x, const std::vector<double>& y, const char* what) {
  if (x.empty() || x.size() != y.size())
    throw std::invalid_argument(std::string("rotor: ") + what +
                                " table needs r/R stations and as many values");
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw std::invalid_argument(std::string("rotor: ") + what + " table has a non-finite value");
    if (i > 0 && !(x[i] > x[i - 1]))
      throw std::invalid_argument(std::string("rotor: ") + what +
                                  " table: r/R must increase strictly");
  }
}

// One element's loads. u_p, u_t in m/s; returns dT, dF per unit radius (N/m) and alpha.
struct ElementLoads {
  double dT, dF, alpha;
};
ElementLoads element_loads(const Polar& polar, double rho, double c, double beta, double u_p,
                           double u_t) {
  const double W2 = u_p * u_p + u_t * u_t, W = std::sqrt(W2);
  const double phi = std::atan2(u_p, u_t), alpha = beta - phi;
  const PolarCoefficients k = polar.at(alpha, rho * W * c / air_dynamic_viscosity);
  const double q = 0.5 * rho * W2 * c;
  const double cp = W > 0 ? u_t / W : 1.0, sp = W > 0 ? u_p / W : 0.0;
  return {q * (k.cl * cp - k.cd * sp), q * (k.cl * sp + k.cd * cp), alpha};
}

}  // namespace

double prandtl_loss(int N, double r, double R, double r_hub, double phi, bool tip, bool hub) {
  const double sp = std::max(std::abs(std::sin(phi)), 1e-9);
  double F = 1.0;
  if (tip) F *= 2 / pi * std::acos(std::min(1.0, std::exp(-N * (R - r) / (2 * r * sp))));
  if (hub && r_hub > 0) F *= 2 / pi * std::acos(std::min(1.0, std::exp(-N * (r - r_hub) / (2 * r_hub * sp))));
  return std::max(F, 1e-3);
}

RotorSpec a8_hover_rotor_spec(int radial) {
  RotorSpec sp;
  sp.blades = 2;
  sp.radius = 1.143;
  sp.hub_radius = 0.2 * sp.radius;
  sp.chord_r_over_R = {0.0, 1.0};
  sp.chord_m = {0.1905, 0.1905};
  sp.twist_r_over_R = {0.0, 1.0};
  sp.twist_rad = {0.0, 0.0};
  sp.radial_elements = radial;
  return sp;
}

Rotor::Rotor(RotorSpec spec, std::shared_ptr<const Polar> polar)
    : spec_(std::move(spec)), polar_(std::move(polar)) {
  if (!polar_) throw std::invalid_argument("rotor: no polar");
  if (spec_.blades < 1) throw std::invalid_argument("rotor: blades must be >= 1");
  if (!(spec_.radius > 0)) throw std::invalid_argument("rotor: radius must be > 0");
  if (!(spec_.hub_radius >= 0 && spec_.hub_radius < spec_.radius))
    throw std::invalid_argument("rotor: hub_radius must be in [0, radius)");
  if (spec_.radial_elements < 2) throw std::invalid_argument("rotor: radial_elements must be >= 2");
  check_table(spec_.chord_r_over_R, spec_.chord_m, "chord");
  check_table(spec_.twist_r_over_R, spec_.twist_rad, "twist");
  for (double c : spec_.chord_m)
    if (!(c > 0)) throw std::invalid_argument("rotor: chord values must be > 0");
  sense_ = spec_.rotation == RotationSense::clockwise ? 1 : -1;
  const int n = spec_.radial_elements;
  const double w = (spec_.radius - spec_.hub_radius) / n;
  const double tw75 = interpolate_clamped(spec_.twist_r_over_R, spec_.twist_rad, 0.75);
  auto station = [&](double r, std::vector<double>& rs, std::vector<double>& cs, std::vector<double>& ts) {
    rs.push_back(r);
    cs.push_back(interpolate_clamped(spec_.chord_r_over_R, spec_.chord_m, r / spec_.radius));
    ts.push_back(interpolate_clamped(spec_.twist_r_over_R, spec_.twist_rad, r / spec_.radius) - tw75);
  };
  for (int i = 0; i < n; ++i) {
    station(spec_.hub_radius + (i + 0.5) * w, r_, c_, tw_);
    dr_.push_back(w);
  }
  for (int i = 0; i <= n; ++i) station(spec_.hub_radius + i * w, node_r_, node_c_, node_tw_);
}

double Rotor::disc_area() const { return pi * spec_.radius * spec_.radius; }

// Loads: see the header for the element kinematics and the hub-load sums.
RotorLoads calc_rotor_loads(const Rotor& rotor, const RotorState& st, const RotorInputs& in,
                            const RotorOptions& opt) {
  if (!(in.omega > 0)) throw std::invalid_argument("rotor loads: rotor speed must be > 0");
  if (!(in.density > 0)) throw std::invalid_argument("rotor loads: density must be > 0");
  const double s = rotor.sense(), R = rotor.radius(), Om = in.omega, OmR = Om * R;
  const Eigen::Vector3d Va = in.R_GH.transpose() * in.freestream_G - in.hub_velocity_H;
  const Eigen::Vector3d& w = in.hub_angular_velocity_H;
  const int N = rotor.blades();
  const bool avg = opt.sampling == BladeSampling::revolution_average;
  if (avg && opt.azimuths < 3) throw std::invalid_argument("rotor loads: azimuths must be >= 3");
  const int nb = avg ? 1 : N;        // blades evaluated
  const int naz = avg ? opt.azimuths : 1;
  const double weight = avg ? double(N) / naz : 1.0;
  const std::size_t ne = rotor.r().size();
  RotorLoads out;
  out.blades.resize(static_cast<std::size_t>(nb));
  const bool tip_loss = rotor.spec().tip_loss, swirl = rotor.spec().swirl, losses = tip_loss || swirl;
  constexpr std::size_t slot = 7;  // F, u_t, the Jacobian (4), whether it is set
  if (losses && st.loss_guess.size() != slot * ne * static_cast<std::size_t>(nb * naz)) {
    st.loss_guess.assign(slot * ne * static_cast<std::size_t>(nb * naz), 0.0);
    for (std::size_t q = 0; q < st.loss_guess.size(); q += slot) st.loss_guess[q] = 1.0;
  }
  double excess_sum = 0.0, area_sum = 0.0;  // sums of r dr (1/F - 1) and r dr over the elements
  for (int b = 0; b < nb; ++b) {
    BladeLoads& bl = out.blades[static_cast<std::size_t>(b)];
    bl.azimuth = avg ? 0.0 : st.azimuth + s * 2.0 * pi * b / N;
    bl.alpha.assign(ne, 0.0);
    bl.dT_dr.assign(ne, 0.0);
    bl.dF_dr.assign(ne, 0.0);
    for (int k = 0; k < naz; ++k) {
      const double th = avg ? 2.0 * pi * (k + 0.5) / naz : bl.azimuth;
      const double sn = std::sin(th), cs = std::cos(th);
      const Eigen::Vector3d er(0, cs, sn), eth(0, -sn, cs);
      for (std::size_t i = 0; i < ne; ++i) {
        const double r = rotor.r()[i];
        const Eigen::Vector3d rel = Va - w.cross(r * er);
        const double vi = OmR * (st.lambda(0) + r / R * (st.lambda(1) * sn + st.lambda(2) * cs));
        const double up0 = rel.x(), ut0 = Om * r - s * rel.dot(eth);
        const double c = rotor.chord()[i], beta = rotor.pitch(i, in.collective);
        ElementLoads e{};
        // the element's loss F at its converged flow angle (1 without tip loss): the mean of 1/F
        // over the bladed disc sets the mass flow of the Pitt-Peters state (see the header)
        double F_el = 1.0;
        if (!losses) {
          e = element_loads(rotor.polar(), in.density, c, beta, up0 + vi, ut0);
        } else {
          double* guess = &st.loss_guess[slot * ((static_cast<std::size_t>(b * naz + k)) * ne + i)];
          // unknowns x = (v, u_t): v = v_i / F and u_t = N dF / (4 pi r rho F |U_P|) at this
          // element's own flow angle; damped Newton from the last solve's F and u_t (from
          // (v_i, 0) the first time), Jacobian by differences
          auto residual = [&](double v, double uts, double out[2], ElementLoads& el) {
            const double up = up0 + v, ut = ut0 - uts;
            el = element_loads(rotor.polar(), in.density, c, beta, up, ut);
            const double F = tip_loss ? prandtl_loss(N, r, R, rotor.hub_radius(), std::atan2(up, ut)) : 1.0;
            out[0] = v - vi / F;
            // the annulus' mass flow carries the swirl, |U_P|, smoothed below 0.02 Omega R (hover's
            // first steps, the windmill brake): no pole where the flow through the disc stops
            const double eps = 0.02 * OmR, inv_up = 1.0 / std::sqrt(up * up + eps * eps);
            out[1] = swirl ? uts - N * el.dF * inv_up / (4 * pi * r * in.density * F) : uts;
          };
          const double tol = 1e-10 * OmR, h = 1e-7 * OmR;
          double x0 = vi / guess[0], x1 = guess[1], f[2];
          residual(x0, x1, f, e);
          double norm = std::abs(f[0]) + std::abs(f[1]);
          double J[4] = {guess[2], guess[3], guess[4], guess[5]};
          bool fresh = false;  // J evaluated at the current x
          auto jacobian = [&]() {
            double fa[2], fb[2];
            ElementLoads scratch;
            residual(x0 + h, x1, fa, scratch);
            residual(x0, x1 + h, fb, scratch);
            J[0] = (fa[0] - f[0]) / h;
            J[2] = (fa[1] - f[1]) / h;
            J[1] = (fb[0] - f[0]) / h;
            J[3] = (fb[1] - f[1]) / h;
            fresh = true;
          };
          if (guess[6] == 0.0 && norm > tol) jacobian();
          for (int it = 0; it < 60 && norm > tol; ++it) {
            const double det = J[0] * J[3] - J[1] * J[2];
            double d0 = -f[0], d1 = -f[1];  // a plain fixed-point step when the Jacobian is singular
            if (std::abs(det) > 1e-12) {
              d0 = -(J[3] * f[0] - J[1] * f[1]) / det;
              d1 = -(J[0] * f[1] - J[2] * f[0]) / det;
            }
            double g[2];
            ElementLoads eg;
            residual(x0 + d0, x1 + d1, g, eg);
            double gn = std::abs(g[0]) + std::abs(g[1]);
            if (gn >= 0.5 * norm) {
              if (!fresh) {  // the last solve's Jacobian is stale here: a new one, then retry
                jacobian();
                continue;
              }
              double lam = 1.0;  // Newton with a fresh Jacobian: backtrack until the residual falls
              for (int k2 = 0; k2 < 30 && gn >= norm; ++k2) {
                lam *= 0.5;
                residual(x0 + lam * d0, x1 + lam * d1, g, eg);
                gn = std::abs(g[0]) + std::abs(g[1]);
              }
              if (gn >= norm) break;  // no descent: fails below
              d0 *= lam;
              d1 *= lam;
            }
            x0 += d0;
            x1 += d1;
            f[0] = g[0];
            f[1] = g[1];
            e = eg;
            norm = gn;
            fresh = false;
          }
          // Newton stalled (a kink of the polar table): relaxed fixed-point steps from where it is
          for (int it = 0; it < 400 && !(norm <= tol) && std::isfinite(norm); ++it) {
            x0 -= 0.3 * f[0];
            x1 -= 0.3 * f[1];
            residual(x0, x1, f, e);
            norm = std::abs(f[0]) + std::abs(f[1]);
          }
          if (!(norm <= tol))
            throw ConvergenceError("blade element at r = " + std::to_string(r) + " m, azimuth " +
                                   std::to_string(th) + " rad (U_P " + std::to_string(up0 + x0) +
                                   " m/s): the tip-loss and swirl iteration did not converge (residual " +
                                   std::to_string(norm) + " m/s)");
          const double Fc = std::abs(x0) > 1e-12 * OmR ? vi / x0 : guess[0];
          guess[0] = std::isfinite(Fc) && Fc > 1e-3 && Fc <= 1.0 + 1e-9 ? Fc : 1.0;
          guess[1] = x1;
          for (int q = 0; q < 4; ++q) guess[2 + q] = J[q];
          guess[6] = 1.0;
          if (tip_loss) F_el = prandtl_loss(N, r, R, rotor.hub_radius(), std::atan2(up0 + x0, ut0 - x1));
        }
        const double dr = rotor.dr()[i] * weight;
        excess_sum += r * dr * (1.0 / F_el - 1.0);
        area_sum += r * dr;
        out.thrust += e.dT * dr;
        out.torque += r * e.dF * dr;
        const Eigen::Vector3d f = (-e.dT * Eigen::Vector3d::UnitX() - s * e.dF * eth) * dr;
        out.force_H += f;
        out.moment_H += (r * er).cross(f);
        bl.alpha[i] += e.alpha / naz;
        bl.dT_dr[i] += e.dT / naz;
        bl.dF_dr[i] += e.dF / naz;
      }
    }
  }
  out.power = out.torque * Om;
  // over the whole disc A = pi R^2 of the Pitt-Peters forcing, the hub's disc (no blades) at F = 1:
  // the elements' r dr sum to (R^2 - r_hub^2) / 2 per blade, the disc's to R^2 / 2
  const double Rh = rotor.hub_radius();
  out.mean_inverse_loss = area_sum > 0 ? 1.0 + excess_sum / (area_sum * R * R / (R * R - Rh * Rh)) : 1.0;
  out.force_G = in.R_GH * out.force_H;
  out.moment_G = in.R_GH * out.moment_H;
  const double norm = in.density * rotor.disc_area() * OmR * OmR;
  out.forcing = Eigen::Vector3d(out.thrust / norm, -out.moment_H(1) / (norm * R),
                                out.moment_H(2) / (norm * R));
  return out;
}

PittPeters calc_pitt_peters(const Rotor& rotor, const RotorState& st, const RotorInputs& in,
                            double mean_inverse_loss) {
  if (!(mean_inverse_loss >= 1.0 - 1e-12) || !std::isfinite(mean_inverse_loss))
    throw std::invalid_argument("Pitt-Peters: the mean of 1/F must be finite and >= 1");
  const double OmR = in.omega * rotor.radius();
  const Eigen::Vector3d Va = in.R_GH.transpose() * in.freestream_G - in.hub_velocity_H;
  const double mu_z = Va.x() / OmR, mu = std::hypot(Va.y(), Va.z()) / OmR;
  // the disc's mean through-flow: the elements see l0 / F, so the mean is mu_z + <1/F> l0
  const double l0 = mean_inverse_loss * st.lambda(0), lam = mu_z + l0;
  PittPeters pp;
  pp.V_T = std::sqrt(mu * mu + lam * lam);
  pp.V = pp.V_T > 0 ? (mu * mu + lam * (lam + l0)) / pp.V_T : 0.0;
  pp.chi = std::atan2(mu, std::abs(lam));
  const double X = std::tan(pp.chi / 2), cchi = std::cos(pp.chi);
  pp.M = Eigen::Vector3d(8.0 / (3 * pi), 16.0 / (45 * pi), 16.0 / (45 * pi)).asDiagonal();
  // wind axes (l0, l_perp, l_par): L^-1 = diag(V_T, V, V) Lt^-1
  Eigen::Matrix3d Lt;
  Lt << 0.5, 0, 15 * pi * X / 64, 0, 4 / (1 + cchi), 0, 15 * pi * X / 64, 0, 4 * cchi / (1 + cchi);
  const Eigen::Matrix3d Linv_w = Eigen::Vector3d(pp.V_T, pp.V, pp.V).asDiagonal() * Lt.inverse();
  // hub (l0, ls, lc) -> wind: l_par = lc cos(tw) + ls sin(tw), l_perp = ls cos(tw) - lc sin(tw),
  // tw the direction of the in-plane air velocity from +y_H toward +z_H
  const double tw = mu > 0 ? std::atan2(Va.z(), Va.y()) : 0.0;
  Eigen::Matrix3d T;
  T << 1, 0, 0, 0, std::cos(tw), -std::sin(tw), 0, std::sin(tw), std::cos(tw);
  pp.L_inv = T.transpose() * Linv_w * T;
  return pp;
}

Eigen::Vector3d calc_inflow_rate(const Rotor& rotor, const RotorState& st, const RotorInputs& in,
                                 const RotorOptions& opt) {
  const RotorLoads l = calc_rotor_loads(rotor, st, in, opt);
  const PittPeters pp = calc_pitt_peters(rotor, st, in, l.mean_inverse_loss);
  return in.omega * pp.M.diagonal().cwiseInverse().cwiseProduct(l.forcing - pp.L_inv * st.lambda);
}

RotorLoads step_rotor(const Rotor& rotor, RotorState& st, const RotorInputs& in, double dt,
                      const RotorOptions& opt) {
  if (!(dt > 0)) throw std::invalid_argument("rotor step: dt must be > 0");
  const double spin = rotor.sense() * in.omega;  // d(theta_0)/dt
  auto at = [&](const RotorState& base, const Eigen::Vector3d& dl, double h) {
    RotorState x = base;
    x.lambda += dl;
    x.azimuth += spin * h;
    return x;
  };
  const Eigen::Vector3d k1 = calc_inflow_rate(rotor, st, in, opt);
  const Eigen::Vector3d k2 = calc_inflow_rate(rotor, at(st, 0.5 * dt * k1, 0.5 * dt), in, opt);
  const Eigen::Vector3d k3 = calc_inflow_rate(rotor, at(st, 0.5 * dt * k2, 0.5 * dt), in, opt);
  const Eigen::Vector3d k4 = calc_inflow_rate(rotor, at(st, dt * k3, dt), in, opt);
  st.lambda += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  st.azimuth = std::remainder(st.azimuth + spin * dt, 2 * pi);
  st.time += dt;
  if (!st.lambda.allFinite()) {
    std::ostringstream m;
    m << "rotor step: the inflow became non-finite at t = " << st.time << " s (dt = " << dt << " s)";
    throw NonFiniteError(m.str());
  }
  return calc_rotor_loads(rotor, st, in, opt);
}

MeanLoads march_revolutions(const Rotor& rotor, RotorState& st, const RotorInputs& in,
                            int revolutions, int steps, const RotorOptions& opt) {
  if (revolutions < 1 || steps < 4)
    throw std::invalid_argument("march_revolutions: revolutions >= 1 and steps >= 4 needed");
  const double dt = 2 * pi / in.omega / steps;
  MeanLoads m;
  RotorLoads prev = calc_rotor_loads(rotor, st, in, opt);
  for (int rev = 0; rev < revolutions; ++rev) {
    m = MeanLoads{};
    for (int k = 0; k < steps; ++k) {
      const RotorLoads l = step_rotor(rotor, st, in, dt, opt);
      // trapezoidal mean over the revolution
      m.thrust += 0.5 * (prev.thrust + l.thrust) / steps;
      m.torque += 0.5 * (prev.torque + l.torque) / steps;
      m.force_H += 0.5 * (prev.force_H + l.force_H) / steps;
      m.moment_H += 0.5 * (prev.moment_H + l.moment_H) / steps;
      prev = l;
    }
  }
  m.power = m.torque * in.omega;
  return m;
}

// ---------------------------------------------------------------------------------------------
BemElement solve_bem_element(const Rotor& rotor, std::size_t i, double V, double Or, double rho,
                             double collective, const BemOptions& opt) {
  const int N = rotor.blades();
  const double R = rotor.radius(), rh = rotor.hub_radius();
  const double r = rotor.r()[i], c = rotor.chord()[i], beta = rotor.pitch(i, collective);
  // loss factor, C_n, C_t at flow angle phi
  auto loss = [&](double phi) { return prandtl_loss(N, r, R, rh, phi, opt.tip_loss, opt.hub_loss); };
  auto coeffs = [&](double phi, double W, double& Cn, double& Ct) {
    const PolarCoefficients k = rotor.polar().at(beta - phi, rho * W * c / air_dynamic_viscosity);
    Cn = k.cl * std::cos(phi) - k.cd * std::sin(phi);
    Ct = k.cl * std::sin(phi) + k.cd * std::cos(phi);
  };
  // The Reynolds number needs W; use the geometric W = sqrt(V^2 + (Omega r)^2) for the polar
  // lookup in the residual (exact for single-block polars, which ignore it).
  const double Wg = std::hypot(V, Or);
  auto residual = [&](double phi) {
    double Cn, Ct;
    coeffs(phi, Wg, Cn, Ct);
    const double kappa = N * c / (8 * pi * r * loss(phi));
    const double swirl = opt.swirl ? kappa * Ct : 0.0;
    return Or * (std::sin(phi) * std::sin(phi) - kappa * Cn) - V * (std::sin(phi) * std::cos(phi) + swirl);
  };
  // bracket: the first sign change on a grid over (0, pi/2]
  const int ng = 400;
  double a = 1e-6, fa = residual(a), b = a, fb = fa;
  bool found = false;
  for (int k = 1; k <= ng; ++k) {
    b = 1e-6 + (pi / 2 - 1e-6) * k / ng;
    fb = residual(b);
    if ((fa <= 0) != (fb <= 0)) {
      found = true;
      break;
    }
    a = b;
    fa = fb;
  }
  if (!found) {
    std::ostringstream m;
    m << "BEM: no flow angle in (0, 90] deg balances element " << i << " (r = " << r
      << " m) at collective " << collective * 180 / pi << " deg, V = " << V << " m/s";
    throw BemRegionError(m.str());
  }
  for (int it = 0; it < 200 && b - a > 1e-13; ++it) {
    const double m = 0.5 * (a + b), fm = residual(m);
    if ((fa <= 0) == (fm <= 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  BemElement e;
  e.phi = 0.5 * (a + b);
  e.F = loss(e.phi);
  double Cn, Ct;
  coeffs(e.phi, Wg, Cn, Ct);
  const double kappa = N * c / (8 * pi * r * e.F);
  const double swirl = opt.swirl ? kappa * Ct / std::sin(e.phi) : 0.0;
  e.up = Or * std::sin(e.phi) / (std::cos(e.phi) + swirl);
  e.ut = e.up / std::tan(e.phi);
  const double W2 = e.up * e.up + e.ut * e.ut;
  e.alpha = beta - e.phi;
  e.v = e.up - V;
  e.u_t = Or - e.ut;
  if (V > 0 && e.v / V < -0.4) {
    std::ostringstream m;
    m << "BEM: element " << i << " (r = " << r << " m) is beyond the momentum region (v/V = "
      << e.v / V << " < -0.4, turbulent windmill state) at collective " << collective * 180 / pi << " deg";
    throw BemRegionError(m.str());
  }
  e.dT_dr = 0.5 * rho * W2 * c * Cn;
  e.dF_dr = 0.5 * rho * W2 * c * Ct;
  return e;
}

BemResult solve_bem(const Rotor& rotor, double V, double omega, double rho, double collective,
                    const BemOptions& opt) {
  if (!(omega > 0) || !(rho > 0) || !std::isfinite(V) || V < 0)
    throw std::invalid_argument("BEM: needs omega > 0, density > 0 and axial speed >= 0");
  const int N = rotor.blades();
  const std::size_t ne = rotor.r().size();
  BemResult res;
  for (auto* v : {&res.v, &res.u_t, &res.phi, &res.alpha, &res.F, &res.dT_dr, &res.dQ_dr})
    v->assign(ne, 0.0);
  double area = 0;
  for (std::size_t i = 0; i < ne; ++i) {
    const double r = rotor.r()[i];
    const BemElement e = solve_bem_element(rotor, i, V, omega * r, rho, collective, opt);
    res.phi[i] = e.phi;
    res.alpha[i] = e.alpha;
    res.F[i] = e.F;
    res.v[i] = e.v;
    res.u_t[i] = e.u_t;
    res.dT_dr[i] = N * e.dT_dr;
    res.dQ_dr[i] = N * e.dF_dr * r;
    res.thrust += res.dT_dr[i] * rotor.dr()[i];
    res.torque += res.dQ_dr[i] * rotor.dr()[i];
    res.mean_v += res.v[i] * r * rotor.dr()[i];
    area += r * rotor.dr()[i];
  }
  res.mean_v /= area;
  res.power = res.torque * omega;
  return res;
}

// ---------------------------------------------------------------------------------------------
namespace detail {

TrimResult find_collective(const std::function<TrimEval(double)>& eval, double start, double tol,
                           const TrimOptions& o, const char* what) {
  using Eval = TrimEval;
  if (!(o.collective_max > o.collective_min) || !(o.scan_step > 0) || !(tol > 0))
    throw std::invalid_argument("trim: needs collective_max > collective_min, scan_step > 0, tolerance > 0");
  int n = 0;
  auto ev = [&](double x) {
    ++n;
    return eval(x);
  };
  // one evaluation; a failure is recorded (the first message, and whether the model failed, not
  // only had no solution there: means that did not settle, any other failure than BemRegionError)
  std::string failure;
  bool unsettled = false, failed = false;
  auto step = [&](double x, Eval& e) {
    try {
      e = ev(x);
      return true;
    } catch (const std::runtime_error& err) {
      if (failure.empty()) failure = err.what();
      if (dynamic_cast<const UnsettledError*>(&err)) unsettled = true;
      else if (!dynamic_cast<const BemRegionError*>(&err)) failed = true;
      return false;
    }
  };
  double x0 = std::min(std::max(start, o.collective_min), o.collective_max);
  // the walk starts at the start or, where that evaluation fails (steady BEM in the turbulent
  // windmill state at a high advance ratio), at the nearest collective of the scan that does not
  Eval e0{};
  {
    std::vector<double> tries = {x0};
    for (double d = o.scan_step; x0 + d <= o.collective_max || x0 - d >= o.collective_min; d += o.scan_step) {
      if (x0 + d <= o.collective_max) tries.push_back(x0 + d);
      if (x0 - d >= o.collective_min) tries.push_back(x0 - d);
    }
    bool ok = false;
    for (const double x : tries)
      if ((ok = step(x, e0))) {
        x0 = x;
        break;
      }
    if (!ok) {
      const std::string m = "trim: no collective in the search range can be evaluated: " + failure;
      if (unsettled) throw UnsettledError(m);
      if (failed) throw ConvergenceError(m);
      throw std::runtime_error(m);
    }
    // the walk meets again the collectives that failed near the start and records them then
    failure.clear();
    unsettled = failed = false;
  }
  double fmin = e0.f, fmax = e0.f;
  if (std::abs(e0.f) <= tol) return {x0, e0.thrust, e0.torque, e0.power, n};
  // walk both ways alternately until the sign changes; a side whose evaluation fails (steady BEM
  // outside the momentum region, revolution means that do not settle) ends there, for good (a
  // region beyond it is not sought), and the walk goes on along the other side
  struct Side {
    double x;
    Eval e;
    double dir;  // +1 up, -1 down
    bool open;
  };
  Side up{x0, e0, +1.0, true}, down{x0, e0, -1.0, true};
  double a = x0, b = x0;  // the bracket, a < b
  Eval ea = e0, eb = e0;
  auto can_go = [&](const Side& s) { return s.open && (s.dir > 0 ? s.x < o.collective_max : s.x > o.collective_min); };
  // one step along a side; true when it brackets the root
  auto advance = [&](Side& s) {
    const double x = s.dir > 0 ? std::min(s.x + o.scan_step, o.collective_max)
                               : std::max(s.x - o.scan_step, o.collective_min);
    Eval e{};
    if (!step(x, e)) {
      s.open = false;
      return false;
    }
    fmin = std::min(fmin, e.f);
    fmax = std::max(fmax, e.f);
    if ((e.f <= 0) != (s.e.f <= 0)) {
      if (s.dir > 0) a = s.x, ea = s.e, b = x, eb = e;
      else a = x, ea = e, b = s.x, eb = s.e;
      return true;
    }
    s.x = x, s.e = e;
    return false;
  };
  bool found = false;
  while (!found && (can_go(up) || can_go(down))) {
    if (can_go(up)) found = advance(up);
    if (!found && can_go(down)) found = advance(down);
  }
  if (!found) {
    std::ostringstream m;
    m << "trim: no collective in [" << down.x * 180 / pi << ", " << up.x * 180 / pi << "] deg reaches the target "
      << what << " (the residual ranges from " << fmin << " to " << fmax << ")";
    if (!failure.empty()) m << "; beyond that range: " << failure;
    // a search cut short where the model failed has not shown the target out of reach
    if (unsettled) throw UnsettledError(m.str());
    if (failed) throw ConvergenceError(m.str());
    throw TrimUnreachableError(m.str());
  }
  int side = 0;
  for (int it = 0; it < o.max_iterations; ++it) {
    const double x = (a * eb.f - b * ea.f) / (eb.f - ea.f);
    const Eval e = ev(x);
    if (std::abs(e.f) <= tol) return {x, e.thrust, e.torque, e.power, n};
    if ((e.f <= 0) == (eb.f <= 0)) {
      b = x, eb = e;
      if (side == -1) ea.f *= 0.5;
      side = -1;
    } else {
      a = x, ea = e;
      if (side == +1) eb.f *= 0.5;
      side = +1;
    }
  }
  std::ostringstream m;
  m << "trim: did not converge in " << o.max_iterations << " iterations (collective bracket ["
    << a * 180 / pi << ", " << b * 180 / pi << "] deg, residuals " << ea.f << ", " << eb.f
    << ", tolerance " << tol << ")";
  throw std::runtime_error(m.str());
}

}  // namespace detail

TrimResult trim_collective_bem(const Rotor& rotor, double V, double omega, double rho,
                               const TrimTarget& target, const BemOptions& bem,
                               const TrimOptions& opt) {
  const bool wm = target.kind == TrimTarget::Kind::windmilling;
  auto eval = [&](double x) {
    const BemResult r = solve_bem(rotor, V, omega, rho, x, bem);
    return detail::TrimEval{wm ? r.torque : r.thrust - target.thrust, r.thrust, r.torque, r.power};
  };
  const double start = 0.5 * (opt.collective_min + opt.collective_max);
  return detail::find_collective(eval, start, wm ? opt.torque_tolerance : opt.thrust_tolerance, opt,
                         wm ? "torque 0" : "thrust");
}

TrimResult trim_collective(const Rotor& rotor, RotorState& state, const RotorInputs& in,
                           const TrimTarget& target, const RotorOptions& ro,
                           const TrimOptions& opt) {
  const bool wm = target.kind == TrimTarget::Kind::windmilling;
  const double tol = wm ? opt.torque_tolerance : opt.thrust_tolerance;
  RotorState settled = state;
  auto eval = [&](double x) {
    RotorInputs ix = in;
    ix.collective = x;
    RotorState s = state;
    MeanLoads prev = march_revolutions(rotor, s, ix, 1, opt.steps_per_revolution, ro);
    for (int rev = 1; rev < opt.max_revolutions; ++rev) {
      const MeanLoads m = march_revolutions(rotor, s, ix, 1, opt.steps_per_revolution, ro);
      const double change = wm ? std::abs(m.torque - prev.torque) : std::abs(m.thrust - prev.thrust);
      prev = m;
      if (change < opt.settle_fraction * tol) {
        settled = s;
        return detail::TrimEval{wm ? m.torque : m.thrust - target.thrust, m.thrust, m.torque, m.power};
      }
    }
    std::ostringstream msg;
    msg << "trim: the revolution means did not settle in " << opt.max_revolutions
        << " revolutions at collective " << x * 180 / pi << " deg";
    throw UnsettledError(msg.str());
  };
  const TrimResult r = detail::find_collective(eval, in.collective, tol, opt, wm ? "torque 0" : "thrust");
  state = settled;
  return r;
}

}  // namespace swirl::aero
