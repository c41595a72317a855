# Project-wide helpers: warnings and the build rules of shared/design/DEPENDENCIES.md.

# -Wall -Wextra on the project's own code; dependencies come in as SYSTEM includes.
function(swirl_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()

# Translation units that include Simbody: C++17 (Simbody 3.7 headers do not compile as C++20
# with g++ 12) and NDEBUG undefined (Debian's Simbody was built without it and some of its
# classes change layout under NDEBUG). Eigen's own asserts stay off for speed.
function(swirl_simbody_unit target)
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17)
  target_compile_options(${target} PRIVATE -UNDEBUG)
  target_compile_definitions(${target} PRIVATE EIGEN_NO_DEBUG)
endfunction()

# Version information regenerated at every build so run.json names the commit it came from.
set(SWIRL_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version_info.cpp)
add_custom_target(swirl_version_info
  COMMAND ${CMAKE_COMMAND} -DOUT=${SWIRL_VERSION_CPP} -DSRC=${CMAKE_SOURCE_DIR}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${SWIRL_VERSION_CPP}
  COMMENT "Recording the git commit")
