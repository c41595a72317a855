#pragma once
// Run-time failures of the aerodynamic models, shared by the lattice, the panels and the rotors.
#include <stdexcept>

namespace swirl::aero {

/// A value became NaN or infinite: what, at which step and where.
class NonFiniteError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A vortex particle's strength grew by stretching to more than the run's limit times the strength
/// it was created with (ParticleSet::stretch): the stretching instability of a particle method, a
/// blow-up that ends later in non-finite values or a failed solve (the hover rotor of README's A8:
/// 46 steps later at 5 deg steps, 209 at 10 deg). Which particle, where, at which step. A NonFiniteError, so that every run stops on it as on one (exit 1, the last good output
/// kept); failure_kind() names it.
class BlowUpError : public NonFiniteError {
public:
  using NonFiniteError::NonFiniteError;
};

/// "particle blow-up" for a BlowUpError, else `otherwise` (the status line of a stopped run).
inline const char* failure_kind(const NonFiniteError& e, const char* otherwise = "non-finite value") {
  return dynamic_cast<const BlowUpError*>(&e) ? "particle blow-up" : otherwise;
}

/// An iterative solve (a lifting line's Newton iteration, a blade element's loss and swirl
/// iteration) did not converge: what, and where.
class ConvergenceError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// The steady blade-element momentum theory has no solution at this collective and speed (no
/// flow angle balances an element, or an element is beyond the momentum region): the model's
/// limit, not a failure of a run. A trim's walk stops on that side and goes on along the other.
class BemRegionError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A trim's revolution means did not settle at one of the collectives it tried (the model's
/// failure, not the target's).
class UnsettledError : public ConvergenceError {
public:
  using ConvergenceError::ConvergenceError;
};

/// A trim found no collective in its range that reaches the target, having evaluated every
/// collective it walked through or stopped only where the model has no solution (BemRegionError):
/// the target is out of reach, bad input rather than a failed run. A search cut short by any
/// other failure (means that did not settle: UnsettledError; a blade element's iteration, a
/// non-finite inflow: ConvergenceError) throws that kind instead.
class TrimUnreachableError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

}  // namespace swirl::aero
