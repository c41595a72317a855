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
# scripts/vectorisation_report.sh prints the compiler's vectorisation report for kernels.cpp and fmm.cpp.
