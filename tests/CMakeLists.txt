# Catch2 tests. Every TEST_CASE carries one tier tag: [unit] (kernels against closed forms),
# [regression] (equivalent paths, command-line behaviour), [validation] (published or analytic
# cases that print their figure), and [slow] beside [validation] for the long ones.
# Each tag becomes a ctest label of the same name.

# swirl_test(NAME SOURCES ... LIBS ...): one executable, its test cases registered per tier.
function(swirl_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} Catch2::Catch2WithMain)
  target_compile_definitions(${name} PRIVATE
    SWIRL_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SWIRL_BINARY_DIR="${CMAKE_BINARY_DIR}"
    SWIRL_EXE="$<TARGET_FILE:swirl>")
  swirl_warnings(${name})
  catch_discover_tests(${name} TEST_SPEC "[unit]" TEST_PREFIX "${name}:" PROPERTIES LABELS unit)
  catch_discover_tests(${name} TEST_SPEC "[regression]" TEST_PREFIX "${name}:" PROPERTIES LABELS regression)
  catch_discover_tests(${name} TEST_SPEC "[validation]~[slow]" TEST_PREFIX "${name}:" PROPERTIES LABELS validation)
  catch_discover_tests(${name} TEST_SPEC "[slow]" TEST_PREFIX "${name}:" PROPERTIES LABELS "validation;slow")
endfunction()

swirl_test(test_aero SOURCES test_airfoil.cpp LIBS swirl_aero)
swirl_test(test_vlm SOURCES test_vlm.cpp LIBS swirl_aero)

# Module direction: aero never sees Simbody, multibody or coupling; multibody never sees aero or
# coupling. The targets enforce it at link time; this test also checks every #include.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}
         -P ${CMAKE_SOURCE_DIR}/cmake/CheckLayering.cmake)
set_tests_properties(layering PROPERTIES LABELS unit)
swirl_test(test_case SOURCES test_case.cpp test_cli.cpp LIBS swirl_coupling)
add_dependencies(test_case swirl)
swirl_test(test_stability SOURCES test_matrix_pencil.cpp LIBS swirl_coupling)

# The README's key reference is generated from the schema; this fails when it is stale.
add_test(NAME readme_schema COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swirl> -DSRC=${CMAKE_SOURCE_DIR}
         -P ${CMAKE_SOURCE_DIR}/cmake/CheckReadmeSchema.cmake)
set_tests_properties(readme_schema PROPERTIES LABELS regression)
