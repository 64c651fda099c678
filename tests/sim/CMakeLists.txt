# GoogleTest suite of the ODE simulator (physics sanity, joint PD, kinematics
# against the planner's KDL model, sensors, scenario files, in-process lockstep).
find_package(GTest REQUIRED)
file(GLOB EXEMPLAR_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(exemplar-sim-tests ${EXEMPLAR_SIM_TESTS})
# The tests compare the ODE model with the planner's KDL model and hold plans.
target_link_libraries(exemplar-sim-tests PRIVATE exemplar_sim exemplar_planner GTest::gtest_main)
target_compile_definitions(exemplar-sim-tests PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data"
  EXEMPLAR_SIM_SCENARIOS="${CMAKE_SOURCE_DIR}/sim/scenarios")
include(GoogleTest)
gtest_discover_tests(exemplar-sim-tests TEST_PREFIX "sim." PROPERTIES LABELS fast)

# The simulator links exemplar_common only: no NLopt, Qhull or KDL symbol or
# library in exemplar-sim (nm, ldd); the negative control proves the same check
# finds them in exemplar-plan.
add_test(NAME sim.links_common_only
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_no_planner_deps.sh absent $<TARGET_FILE:exemplar-sim>)
add_test(NAME sim.links_check_finds_planner_deps
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_no_planner_deps.sh present $<TARGET_FILE:exemplar-plan>)
set_tests_properties(sim.links_common_only sim.links_check_finds_planner_deps PROPERTIES LABELS fast)

# The firmware stand-in of the simulator's CAN tests (tests/python/test_sim_can_vcan.py).
add_executable(exemplar-sim-can-standin can_fw_standin.c)
set_target_properties(exemplar-sim-can-standin PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(exemplar-sim-can-standin PRIVATE -Wall -Wextra -Werror)
target_link_libraries(exemplar-sim-can-standin PRIVATE exemplar_can_c)
