# swirl_aero: geometry, panels, lattices, lifting lines, particle wake. Depends on Eigen and
# OpenMP only: it never includes Simbody, multibody/ or coupling/ headers.
add_library(swirl_aero
  src/airfoil.cpp
  src/external.cpp
  src/induced.cpp
  src/kernels.cpp
  src/lifting_line.cpp
  src/panel_influence.cpp
  src/panels.cpp
  src/polar.cpp
  src/rotor.cpp
  src/rotor_wake.cpp
  src/source_tree.cpp
  src/fmm.cpp
  src/fmm_evaluator.cpp
  src/fmm_sources.cpp
  src/fmm_inputs.cpp
  src/fmm_tree.cpp
  src/uvlm.cpp
  src/wing.cpp
)
target_include_directories(swirl_aero PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swirl_aero PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
swirl_warnings(swirl_aero)
# the shipped polar tables (aero/data), found by shipped_naca0012_polar_path()
target_compile_definitions(swirl_aero PRIVATE SWIRL_AERO_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The induced-velocity kernels and the trees (particles' FMM, point sources) are built for the host's vector instructions
# (SWIRL_NATIVE, on by default: the build runs where it is used). The rest of the library keeps
# the portable baseline so that its numbers do not depend on the machine's instruction set.
# These files must not include Eigen: its types would then have a different layout and
# alignment in them than in the rest of the library.
option(SWIRL_NATIVE "build the induced-velocity kernels with -march=native" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native SWIRL_HAS_MARCH_NATIVE)
if(SWIRL_NATIVE AND SWIRL_HAS_MARCH_NATIVE)
  set_source_files_properties(src/kernels.cpp src/fmm.cpp src/fmm_evaluator.cpp src/fmm_sources.cpp src/fmm_inputs.cpp src/fmm_tree.cpp src/source_tree.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-fno-math-errno")
else()
  set_source_files_properties(src/kernels.cpp src/fmm.cpp src/fmm_evaluator.cpp src/fmm_sources.cpp src/fmm_inputs.cpp src/fmm_tree.cpp src/source_tree.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
endif()
# The panels' kernels call the C library's vector atan2 and log (glibc's libmvec) where a loop
# that needs them links with the kernels' own flags; otherwise they keep the scalar functions.
include(CheckCXXSourceCompiles)
if(SWIRL_NATIVE AND SWIRL_HAS_MARCH_NATIVE)
  set(CMAKE_REQUIRED_FLAGS "-O3 -fopenmp-simd -fno-math-errno -march=native")
else()
  set(CMAKE_REQUIRED_FLAGS "-O3 -fopenmp-simd -fno-math-errno")
endif()
check_cxx_source_compiles([=[
#include <cmath>
extern "C" {
#pragma omp declare simd notinbranch
double atan2(double, double) noexcept;
#pragma omp declare simd notinbranch
double log(double) noexcept;
}
int main(int argc, char**) {
  double y[64], x[64], o[64];
  for (int i = 0; i < 64; ++i) { y[i] = argc * i; x[i] = 1.0 + i; }
#pragma omp simd
  for (int i = 0; i < 64; ++i) o[i] = atan2(y[i], x[i]) + log(x[i]);
  return o[3] > 0.0 ? 0 : 1;
}
]=] SWIRL_HAVE_LIBMVEC)
unset(CMAKE_REQUIRED_FLAGS)
if(SWIRL_HAVE_LIBMVEC)
  target_compile_definitions(swirl_aero PRIVATE SWIRL_HAVE_LIBMVEC=1)
endif()
# scripts/vectorisation_report.sh prints the compiler's vectorisation report for kernels.cpp and fmm.cpp.
