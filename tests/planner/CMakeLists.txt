# GoogleTest unit and property tests of exemplar_planner (regions, hull,
# retiming, contact forces, the plan pipeline; some reach its private headers).
find_package(GTest REQUIRED)
file(GLOB EXEMPLAR_PLANNER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(exemplar-planner-tests ${EXEMPLAR_PLANNER_TESTS})
target_include_directories(exemplar-planner-tests PRIVATE ${CMAKE_SOURCE_DIR}/planner/src)
target_link_libraries(exemplar-planner-tests PRIVATE exemplar_planner GTest::gtest_main)
target_compile_definitions(exemplar-planner-tests PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
include(GoogleTest)
gtest_discover_tests(exemplar-planner-tests TEST_PREFIX "planner." PROPERTIES LABELS fast)
