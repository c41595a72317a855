# Swirl: mid-fidelity aeroelastic solver for wing-propeller systems.
cmake_minimum_required(VERSION 3.25)
project(swirl VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(Simbody REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

include(cmake/SwirlTargets.cmake)

add_subdirectory(aero)
add_subdirectory(multibody)
add_subdirectory(coupling)

include(CTest)
if(BUILD_TESTING)
  find_package(Catch2 2.13 REQUIRED)
  include(Catch)
  add_subdirectory(tests)
endif()
