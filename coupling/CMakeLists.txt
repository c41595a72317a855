# swirl_coupling: case files, transfer, strong coupling, trim, stability analysis; sees aero
# and multibody. The `swirl` program is built here too.
add_library(swirl_coupling
  src/acceleration.cpp
  src/aero_run.cpp
  src/case.cpp
  src/coupled_run.cpp
  src/fully_coupled.cpp
  src/derivatives_command.cpp
  src/matrix_pencil.cpp
  src/modes_command.cpp
  src/output.cpp
  src/pk.cpp
  src/pk_command.cpp
  src/propeller_derivatives.cpp
  src/propeller_run.cpp
  src/pylon_run.cpp
  src/ranges.cpp
  src/run_check.cpp
  src/schema.cpp
  src/strip_theory.cpp
  src/structure_from_case.cpp
  src/sweep_command.cpp
  src/time_history.cpp
  src/transfer.cpp
  src/vtk.cpp
  src/trim_command.cpp
  ${SWIRL_VERSION_CPP}
)
add_dependencies(swirl_coupling swirl_version_info)
target_include_directories(swirl_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swirl_coupling
  PUBLIC swirl_aero swirl_multibody Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp fmt::fmt)
swirl_warnings(swirl_coupling)

add_executable(swirl app/main.cpp app/bench.cpp)
target_include_directories(swirl PRIVATE ${CMAKE_SOURCE_DIR}/aero/src)  # bench.cpp: panel_detail.hpp's matrices and twin
target_compile_definitions(swirl PRIVATE SWIRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(swirl PRIVATE swirl_coupling CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX)
swirl_warnings(swirl)
