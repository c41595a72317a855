#pragma once
// Run-time failures of the aerodynamic models, shared by the lattice, the panels and the rotors.
#include <stdexcept>

namespace swirl::aero {

/// A value became NaN or infinite: what, at which step and where.
class NonFiniteError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// An iterative solve (a lifting line's Newton iteration, a blade element's loss and swirl
/// iteration) did not converge: what, and where.
class ConvergenceError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

}  // namespace swirl::aero
