#pragma once
// What the structural library was built against, recorded in every run.json.
#include <string>

namespace swirl::multibody {

/// Version of the Simbody library linked at run time, "major.minor.build".
std::string simbody_version();

}  // namespace swirl::multibody
