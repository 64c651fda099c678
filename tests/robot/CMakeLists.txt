# GoogleTest unit and property tests of exemplar_robot (KDL model, arm IK).
find_package(GTest REQUIRED)
file(GLOB EXEMPLAR_ROBOT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(exemplar-robot-tests ${EXEMPLAR_ROBOT_TESTS})
target_link_libraries(exemplar-robot-tests PRIVATE exemplar_robot GTest::gtest_main)
target_compile_definitions(exemplar-robot-tests PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
include(GoogleTest)
gtest_discover_tests(exemplar-robot-tests TEST_PREFIX "robot." PROPERTIES LABELS fast)
