# Catch2 tests. Every TEST_CASE carries one tier tag: [unit] (kernels against closed forms),
# [regression] (equivalent paths, command-line behaviour), [validation] (published or analytic
# cases that print their figure), and [slow] beside [validation] for the long ones.
# Each tag becomes a ctest label of the same name.

# swirl_test(NAME SOURCES ... LIBS ... TIERS ...): one executable, its test cases registered per
# tier it holds (TIERS: unit regression validation slow). The `tiers` test below fails when an
# executable holds a test of an undeclared tier or a test without a tier, so none is left out.
function(swirl_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;TIERS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} Catch2::Catch2WithMain)
  target_compile_definitions(${name} PRIVATE
    SWIRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SWIRL_BINARY_DIR="${CMAKE_BINARY_DIR}"
    SWIRL_EXE="$<TARGET_FILE:swirl>")
  swirl_warnings(${name})
  foreach(tier ${T_TIERS})
    if(tier STREQUAL "validation")
      catch_discover_tests(${name} TEST_SPEC "[validation]~[slow]" TEST_PREFIX "${name}:" PROPERTIES LABELS validation)
    elseif(tier STREQUAL "slow")
      # both labels: set after discovery by SlowLabels.cmake (a list cannot pass through PROPERTIES)
      catch_discover_tests(${name} TEST_SPEC "[slow]" TEST_PREFIX "${name}:" TEST_LIST ${name}_SLOW_TESTS)
      set_property(GLOBAL APPEND PROPERTY SWIRL_SLOW_LISTS ${name}_SLOW_TESTS)
    elseif(tier MATCHES "^(unit|regression)$")
      catch_discover_tests(${name} TEST_SPEC "[${tier}]" TEST_PREFIX "${name}:" PROPERTIES LABELS ${tier})
    else()
      message(FATAL_ERROR "swirl_test(${name}): unknown tier '${tier}'")
    endif()
  endforeach()
  string(JOIN "," tiers_csv ${T_TIERS})
  set_property(GLOBAL APPEND PROPERTY SWIRL_TEST_EXES "$<TARGET_FILE:${name}>=${tiers_csv}")
endfunction()

swirl_test(test_aero SOURCES test_airfoil.cpp test_polar.cpp LIBS swirl_aero TIERS unit validation)
swirl_test(test_lifting_line SOURCES test_lifting_line.cpp LIBS swirl_aero TIERS unit validation)
swirl_test(test_rotor SOURCES test_rotor.cpp LIBS swirl_aero TIERS unit validation)
swirl_test(test_rotor_wake SOURCES test_rotor_wake.cpp LIBS swirl_aero TIERS unit regression validation)
swirl_test(test_panels SOURCES test_panels.cpp LIBS swirl_aero TIERS unit regression validation)
swirl_test(test_panel_kernels SOURCES test_panel_kernels.cpp LIBS swirl_aero TIERS unit)
target_include_directories(test_panel_kernels PRIVATE ${CMAKE_SOURCE_DIR}/aero/src)  # panel_detail.hpp's twin
swirl_test(test_external SOURCES test_external.cpp LIBS swirl_aero TIERS unit regression)
swirl_test(test_multibody SOURCES test_multibody.cpp LIBS swirl_multibody TIERS unit regression validation)
swirl_test(test_structure_case SOURCES test_structure_case.cpp LIBS swirl_coupling TIERS regression validation)
swirl_test(test_vlm SOURCES test_vlm.cpp LIBS swirl_aero TIERS unit regression validation slow)
swirl_test(test_fmm SOURCES test_fmm.cpp LIBS swirl_aero TIERS unit regression validation)
target_include_directories(test_fmm PRIVATE ${CMAKE_SOURCE_DIR}/aero/src)  # fmm_tree.hpp: the trees' shape

# Module direction: aero never sees Simbody, multibody or coupling; multibody never sees aero or
# coupling. The targets enforce it at link time; this test also checks every #include.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}
         -P ${CMAKE_SOURCE_DIR}/cmake/CheckLayering.cmake)
set_tests_properties(layering PROPERTIES LABELS unit)
swirl_test(test_case SOURCES test_case.cpp test_cli.cpp LIBS swirl_coupling TIERS unit regression)
add_dependencies(test_case swirl)
swirl_test(test_stability SOURCES test_matrix_pencil.cpp LIBS swirl_coupling TIERS unit validation)

# The README's key reference is generated from the schema; this fails when it is stale.
add_test(NAME readme_schema COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swirl> -DSRC=${CMAKE_SOURCE_DIR}
         -P ${CMAKE_SOURCE_DIR}/cmake/CheckReadmeSchema.cmake)
set_tests_properties(readme_schema PROPERTIES LABELS regression)
swirl_test(test_flutter SOURCES test_pk.cpp LIBS swirl_coupling TIERS unit validation)
swirl_test(test_coupling SOURCES test_coupling.cpp LIBS swirl_coupling TIERS unit)
swirl_test(test_coupled SOURCES test_coupled.cpp LIBS swirl_coupling TIERS regression)
add_dependencies(test_coupled swirl)
swirl_test(test_sweep SOURCES test_sweep.cpp LIBS swirl_coupling TIERS regression slow)
add_dependencies(test_sweep swirl)
swirl_test(test_pk_command SOURCES test_pk_command.cpp LIBS swirl_coupling TIERS regression validation slow)
add_dependencies(test_pk_command swirl)

# Every test case belongs to a registered tier (see swirl_test).
get_property(exes GLOBAL PROPERTY SWIRL_TEST_EXES)
string(REPLACE ";" "|" exes_arg "${exes}")
add_test(NAME tiers COMMAND ${CMAKE_COMMAND} "-DEXES=${exes_arg}" -P ${CMAKE_SOURCE_DIR}/cmake/CheckTiers.cmake)
set_tests_properties(tiers PROPERTIES LABELS unit)

# Slow validation cases carry both labels, validation and slow, and a cost, so that `ctest -j` on
# a fresh build (no CTestCostData.txt yet) starts them first and the short tests fill the gaps;
# in declaration order the long sweeps came last and ran on one core at the end.
get_property(slow_lists GLOBAL PROPERTY SWIRL_SLOW_LISTS)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/SlowLabels.cmake "foreach(list ${slow_lists})\n  foreach(t \${\${list}})\n    set_tests_properties(\"\${t}\" PROPERTIES LABELS \"validation;slow\" COST 1000)\n  endforeach()\nendforeach()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/SlowLabels.cmake)
