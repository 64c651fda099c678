# GoogleTest suite of the ODE simulator (physics sanity, joint PD, kinematics
# against the planner's KDL model, sensors, scenario files, in-process lockstep).
find_package(GTest REQUIRED)
file(GLOB EXEMPLAR_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(exemplar-sim-tests ${EXEMPLAR_SIM_TESTS})
target_link_libraries(exemplar-sim-tests PRIVATE exemplar_sim GTest::gtest_main)
target_compile_definitions(exemplar-sim-tests PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data"
  EXEMPLAR_SIM_SCENARIOS="${CMAKE_SOURCE_DIR}/sim/scenarios")
include(GoogleTest)
gtest_discover_tests(exemplar-sim-tests TEST_PREFIX "sim.")
