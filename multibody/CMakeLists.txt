# swirl_multibody: the structure (wing beam, pylon, rotor) on Simbody. Never includes aero/ or
# coupling/ headers; its public headers carry no Simbody types, so C++20 code can include them.
add_library(swirl_multibody
  src/modes.cpp
  src/simbody_info.cpp
  src/structure.cpp
)
target_include_directories(swirl_multibody PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swirl_multibody
  PUBLIC Eigen3::Eigen
  PRIVATE SimTKsimbody SimTKmath SimTKcommon)
swirl_simbody_unit(swirl_multibody)
swirl_warnings(swirl_multibody)
