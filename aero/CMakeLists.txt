# swirl_aero: geometry, panels, lattices, lifting lines, particle wake. Depends on Eigen and
# OpenMP only: it never includes Simbody, multibody/ or coupling/ headers.
add_library(swirl_aero
  src/airfoil.cpp
  src/induced.cpp
  src/lifting_line.cpp
  src/polar.cpp
  src/rotor.cpp
  src/uvlm.cpp
  src/wing.cpp
)
target_include_directories(swirl_aero PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swirl_aero PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
swirl_warnings(swirl_aero)
# the shipped polar tables (aero/data), found by shipped_naca0012_polar_path()
target_compile_definitions(swirl_aero PRIVATE SWIRL_AERO_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
