# GoogleTest unit and property tests of exemplar_common (plan-table codec and its
# conformance corpus, objects).
find_package(GTest REQUIRED)
file(GLOB EXEMPLAR_COMMON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(exemplar-common-tests ${EXEMPLAR_COMMON_TESTS})
target_link_libraries(exemplar-common-tests PRIVATE exemplar_common GTest::gtest_main)
target_compile_definitions(exemplar-common-tests PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data"
  EXEMPLAR_TESTS_DATA="${CMAKE_SOURCE_DIR}/tests/data")
include(GoogleTest)
# PlanTableFixture only writes fixture files for the Python reader test, which runs it.
gtest_discover_tests(exemplar-common-tests TEST_PREFIX "common." TEST_FILTER "-PlanTableFixture.*"
  PROPERTIES LABELS fast)
