#pragma once
// From a validated case to the structural model of multibody/: the wing beam from
// wing.structure.*, one pylon + rotor per propellers[] entry. Physically invalid input that the
// schema cannot see (section inertia violating the triangle inequality, pylon station outside the
// span, pylon inertia smaller than the rotor's own share, ...) throws InputError naming the key.
#include "swirl/multibody/structure.hpp"

#include <memory>
#include <optional>
#include <string>

namespace swirl::caseio {
class Case;
}

namespace swirl::coupling {

struct StructureOptions {
  bool propellers = true;         ///< false: the wing alone
  std::optional<double> rpm;      ///< replaces every propeller's rpm
};

/// The spec, checked for what the case alone can tell.
multibody::StructureSpec structure_spec(const caseio::Case& c, const StructureOptions& opt = {});

/// Builds the model; a multibody::SpecError becomes an InputError naming the case key.
std::unique_ptr<multibody::StructureModel> build_structure(const caseio::Case& c,
                                                           const StructureOptions& opt = {});

/// The case key behind a SpecError field ("beam.cg" -> "wing.structure.cg").
std::string case_key(const multibody::SpecError& e);

}  // namespace swirl::coupling
