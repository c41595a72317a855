#include "swirl/aero/airfoil.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace swirl::aero {

Airfoil Airfoil::flat() { return Airfoil{}; }

Airfoil Airfoil::naca4(double m, double p, double t, bool closed_trailing_edge) {
  if (!(t >= 0.0 && t < 1.0)) throw std::invalid_argument("thickness must be in [0, 1)");
  if (!(m >= 0.0 && m < 0.1)) throw std::invalid_argument("maximum camber must be in [0, 0.1)");
  if (m > 0.0 && !(p > 0.0 && p < 1.0))
    throw std::invalid_argument("a cambered NACA section needs the camber position in (0, 1)");
  Airfoil a;
  a.m_ = m;
  a.p_ = p;
  a.t_ = t;
  a.a4_ = closed_trailing_edge ? 0.1036 : 0.1015;
  const int digits = static_cast<int>(std::lround(m * 100)) * 1000 +
                     static_cast<int>(std::lround(p * 10)) * 100 +
                     static_cast<int>(std::lround(t * 100));
  char buf[16];
  std::snprintf(buf, sizeof buf, "NACA%04d", digits);
  a.name_ = buf;
  return a;
}

Airfoil Airfoil::parse(std::string_view name) {
  std::string s;
  for (char c : name)
    if (!std::isspace(static_cast<unsigned char>(c)))
      s += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (s == "FLAT") return flat();
  if (s.size() == 8 && s.rfind("NACA", 0) == 0) {
    const std::string d = s.substr(4);
    for (char c : d)
      if (!std::isdigit(static_cast<unsigned char>(c)))
        throw std::invalid_argument("'" + std::string(name) + "' is not a NACA 4-digit name");
    const double m = (d[0] - '0') / 100.0;
    const double p = (d[1] - '0') / 10.0;
    const double t = std::stoi(d.substr(2)) / 100.0;
    if (t <= 0.0) throw std::invalid_argument("NACA thickness must be > 0 (use 'flat')");
    if (m > 0.0 && p == 0.0)
      throw std::invalid_argument("'" + std::string(name) + "': camber without a camber position");
    return naca4(m, p, t);
  }
  throw std::invalid_argument("unknown airfoil '" + std::string(name) +
                              "' (expected NACA followed by 4 digits, or flat)");
}

double Airfoil::thickness(double x) const {
  if (t_ == 0.0 || x <= 0.0) return 0.0;
  const double xc = x > 1.0 ? 1.0 : x;
  return 5.0 * t_ *
         (0.2969 * std::sqrt(xc) - 0.1260 * xc - 0.3516 * xc * xc + 0.2843 * xc * xc * xc -
          a4_ * xc * xc * xc * xc);
}

double Airfoil::camber(double x) const {
  if (m_ == 0.0) return 0.0;
  if (x <= p_) return m_ / (p_ * p_) * (2.0 * p_ * x - x * x);
  return m_ / ((1.0 - p_) * (1.0 - p_)) * ((1.0 - 2.0 * p_) + 2.0 * p_ * x - x * x);
}

double Airfoil::camber_slope(double x) const {
  if (m_ == 0.0) return 0.0;
  if (x <= p_) return 2.0 * m_ / (p_ * p_) * (p_ - x);
  return 2.0 * m_ / ((1.0 - p_) * (1.0 - p_)) * (p_ - x);
}

void Airfoil::surface(double x, bool upper, double& x_out, double& z_out) const {
  const double zt = thickness(x);
  const double theta = std::atan(camber_slope(x));
  const double sign = upper ? 1.0 : -1.0;
  x_out = x - sign * zt * std::sin(theta);
  z_out = camber(x) + sign * zt * std::cos(theta);
}

}  // namespace swirl::aero
