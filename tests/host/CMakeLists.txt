# GoogleTest unit and property tests of the host planner library.
find_package(GTest REQUIRED)
file(GLOB EXEMPLAR_HOST_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(exemplar-host-tests ${EXEMPLAR_HOST_TESTS})
target_include_directories(exemplar-host-tests PRIVATE ${CMAKE_SOURCE_DIR}/host/src)
target_link_libraries(exemplar-host-tests PRIVATE exemplar_host GTest::gtest_main)
target_compile_definitions(exemplar-host-tests PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
include(GoogleTest)
# PlanTableFixture only writes fixture files for the Python reader test, which runs it.
gtest_discover_tests(exemplar-host-tests TEST_FILTER "-PlanTableFixture.*")
