# planner/: exemplar_planner, the offline planner (see planner/README.md):
# contact regions (Qhull), retiming, contact forces (NLopt), the plan pipeline,
# sweeps and the plan report; the exemplar-plan CLI and the benchmarks.
find_package(CLI11 2.1 REQUIRED)
find_package(NLopt REQUIRED)
find_library(QHULL_R_LIB qhull_r REQUIRED)
find_path(QHULL_R_INCLUDE libqhull_r/libqhull_r.h REQUIRED)

# Every source of src/ belongs to the library (one job per file; see planner/README.md).
file(GLOB EXEMPLAR_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exemplar_planner STATIC ${EXEMPLAR_PLANNER_SOURCES})
target_include_directories(exemplar_planner PUBLIC include PRIVATE src ${QHULL_R_INCLUDE})
target_link_libraries(exemplar_planner PUBLIC exemplar_robot exemplar_common PRIVATE ${QHULL_R_LIB} NLopt::nlopt)
target_compile_options(exemplar_planner PRIVATE -Wall -Wextra -Wpedantic -Werror)
set_target_properties(exemplar_planner PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(exemplar-plan cli/main.cpp cli/cli_util.cpp cli/cmd_plan.cpp cli/cmd_coverage.cpp)
target_link_libraries(exemplar-plan PRIVATE exemplar_planner CLI11::CLI11)
target_compile_definitions(exemplar-plan PRIVATE EXEMPLAR_PYTHON="${EXEMPLAR_VENV}/bin/python"
  EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
target_compile_options(exemplar-plan PRIVATE -Wall -Wextra -Werror)

add_executable(exemplar-bench-regions bench/bench_regions.cpp)
target_include_directories(exemplar-bench-regions PRIVATE src)
target_link_libraries(exemplar-bench-regions PRIVATE exemplar_planner)
target_compile_definitions(exemplar-bench-regions PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")

add_executable(exemplar-bench-plan bench/bench_plan.cpp)
target_link_libraries(exemplar-bench-plan PRIVATE exemplar_planner)
target_compile_definitions(exemplar-bench-plan PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")

add_executable(exemplar-bench-coverage bench/bench_coverage.cpp)
target_link_libraries(exemplar-bench-coverage PRIVATE exemplar_planner)
target_compile_definitions(exemplar-bench-coverage PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
