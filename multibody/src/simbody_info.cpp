// Every translation unit of swirl_multibody that includes Simbody starts with this guard.
#ifdef NDEBUG
#error "Simbody translation units must be compiled without NDEBUG (see DEPENDENCIES.md)"
#endif
#include "swirl/multibody/simbody_info.hpp"

#include <SimTKcommon.h>

#include <string>

namespace swirl::multibody {

std::string simbody_version() {
  int major = 0, minor = 0, build = 0;
  SimTK_version_SimTKcommon(&major, &minor, &build);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(build);
}

}  // namespace swirl::multibody
