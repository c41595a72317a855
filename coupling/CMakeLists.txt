# swirl_coupling: case files, transfer, strong coupling, trim, stability analysis; sees aero
# and multibody. The `swirl` program is built here too.
add_library(swirl_coupling
  src/aero_run.cpp
  src/case.cpp
  src/matrix_pencil.cpp
  src/output.cpp
  src/schema.cpp
  src/time_history.cpp
  ${SWIRL_VERSION_CPP}
)
add_dependencies(swirl_coupling swirl_version_info)
target_include_directories(swirl_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swirl_coupling
  PUBLIC swirl_aero swirl_multibody Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp fmt::fmt)
swirl_warnings(swirl_coupling)

add_executable(swirl app/main.cpp)
target_link_libraries(swirl PRIVATE swirl_coupling CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX)
swirl_warnings(swirl)
