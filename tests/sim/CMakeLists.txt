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

# The firmware stand-in of the simulator's CAN tests (tests/python/test_sim_can_vcan.py).
add_executable(exemplar-sim-can-standin can_fw_standin.c)
set_target_properties(exemplar-sim-can-standin PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(exemplar-sim-can-standin PRIVATE -Wall -Wextra -Werror)
target_link_libraries(exemplar-sim-can-standin PRIVATE exemplar_can_c)
