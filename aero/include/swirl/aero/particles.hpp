#pragma once
// Vortex particles as a structure of arrays with an explicit capacity.
//
// Particle p carries a position x_p (m, global frame G), a vector strength alpha_p = int omega dV
// (m^3/s, circulation times length) and a core radius sigma_p (m). The vorticity it represents is
//   omega(x) = sum_p alpha_p zeta_sigma(x - x_p),   zeta_sigma(r) = zeta(|r| / sigma) / sigma^3.
// The layout is defined here once; capacity is fixed at construction and adding beyond it throws
// CapacityError (no reallocation in the middle of a step). The previous rates (u_prev, dalpha_prev)
// belong to the time integrator (Adams-Bashforth 2) and travel with each particle, as does the
// strength |alpha_p| the particle was created with: |alpha_p| / alpha0_p is its stretch, the
// growth of its strength by vortex stretching since it was shed, by which a run detects the
// stretching instability of a particle method (blow-up, wake_detail.hpp).
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace swirl::aero {

/// The default limit on a particle's stretch (|alpha| over its strength at creation) beyond which
/// a run stops as blown up (the models' max_stretch options, the case key wake.max_stretch).
inline constexpr double kDefaultMaxStretch = 100.0;

class CapacityError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct ParticleSet {
  explicit ParticleSet(std::size_t capacity = 0);

  std::size_t size() const { return n_; }
  std::size_t capacity() const { return cap_; }

  /// Appends one particle (previous rates unknown: the integrator starts it with Euler), created
  /// with its strength now. Throws CapacityError when full.
  std::size_t add(double x, double y, double z, double ax, double ay, double az, double sigma);

  /// Appends every particle of `other` with its previous rates and creation strengths. Throws
  /// CapacityError when full.
  void append(const ParticleSet& other);

  /// |alpha_p| / alpha0_p (1 for a particle created with zero strength).
  double stretch(std::size_t p) const;

  /// Removes every particle p with remove[p] != 0, keeping the order of the others.
  void compact(const std::vector<char>& remove);

  // Storage: each array holds the size() live particles (so a copy of the set copies only them);
  // capacity() is the most the set may hold.
  std::vector<double> x, y, z;        ///< position, m (G)
  std::vector<double> ax, ay, az;     ///< vector strength alpha, m^3/s (G)
  std::vector<double> sigma;          ///< core radius, m
  std::vector<double> alpha0;         ///< |alpha| when the particle was created, m^3/s
  std::vector<double> ux, uy, uz;     ///< velocity of the previous step, m/s (AB2 history)
  std::vector<double> dax, day, daz;  ///< d alpha/dt of the previous step, m^3/s^2
  std::vector<char> has_prev;         ///< 1 once the previous rates are valid

private:
  std::size_t n_ = 0, cap_ = 0;
};

/// The largest stretch (ParticleSet::stretch) of the particles of a set; 1 for an empty set.
double max_stretch(const ParticleSet& p);

}  // namespace swirl::aero
