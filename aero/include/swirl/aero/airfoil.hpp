#pragma once
// Airfoil section shapes: NACA 4-digit thickness and camber, or a flat plate.
//
// Coordinates are chord fractions: x from the leading edge (0) to the trailing edge (1), z up.
// NACA 4-digit "NACA MPTT": maximum camber M % of chord at P tenths of chord, thickness TT %.
//   thickness  z_t(x) = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - a4 x^4)
//              a4 = 0.1015 (the original definition, trailing edge left open)
//              or 0.1036 (closed trailing edge, the default: panel meshes need a closed body)
//   camber     z_c(x) = m/p^2 (2 p x - x^2)             for x <= p
//              z_c(x) = m/(1-p)^2 ((1 - 2p) + 2 p x - x^2) for x >  p
//   surfaces   x_u,l = x -/+ z_t sin(theta), z_u,l = z_c +/- z_t cos(theta), theta = atan(dz_c/dx)
#include <string>
#include <string_view>

namespace swirl::aero {

class Airfoil {
public:
  /// Parses "NACA0012", "naca 2412" or "flat". Throws std::invalid_argument with the reason.
  static Airfoil parse(std::string_view name);

  /// A zero-thickness, uncambered section.
  static Airfoil flat();

  /// NACA 4-digit from its parameters: max camber m and its position p (chord fractions), thickness t.
  static Airfoil naca4(double m, double p, double t, bool closed_trailing_edge = true);

  double thickness(double x) const;      ///< half thickness z_t at chord fraction x
  double camber(double x) const;         ///< mean-line height z_c
  double camber_slope(double x) const;   ///< dz_c/dx

  /// Upper (upper = true) or lower surface point at the mean-line station x.
  void surface(double x, bool upper, double& x_out, double& z_out) const;

  bool is_flat() const { return t_ == 0.0 && m_ == 0.0; }
  double max_thickness() const { return t_; }
  const std::string& name() const { return name_; }

private:
  double m_ = 0.0, p_ = 0.0, t_ = 0.0;
  double a4_ = 0.1036;
  std::string name_ = "flat";
};

}  // namespace swirl::aero
