# host/: the offline planner library (exemplar_host), its CLI and its benchmark.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(NLopt REQUIRED)
find_library(QHULL_R_LIB qhull_r REQUIRED)
find_path(QHULL_R_INCLUDE libqhull_r/libqhull_r.h REQUIRED)

# Every source of src/ belongs to the library (one job per file; see host/README.md).
file(GLOB EXEMPLAR_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exemplar_host STATIC ${EXEMPLAR_HOST_SOURCES})
target_include_directories(exemplar_host PUBLIC include PRIVATE src ${QHULL_R_INCLUDE})
target_link_libraries(exemplar_host PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE ${QHULL_R_LIB} NLopt::nlopt)
target_compile_options(exemplar_host PRIVATE -Wall -Wextra -Wpedantic -Werror)
set_target_properties(exemplar_host PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The robot (issue 3): KDL kinematics/dynamics from the URDF (NLopt, above, does the IK).
# kdl_parser's own (catkin) config drags in rosconsole, urdf, pluginlib and an
# ament Python step that fails outside ROS; the library and header are all we use.
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_library(KDL_PARSER_LIB kdl_parser REQUIRED)
find_path(KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp REQUIRED)
target_include_directories(exemplar_host SYSTEM PRIVATE ${KDL_PARSER_INCLUDE} ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_link_libraries(exemplar_host PRIVATE ${KDL_PARSER_LIB} ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
# zlib's crc32: the plan table's CRC-32 and the robot identity (src/plan_table.cpp).
find_package(ZLIB REQUIRED)
target_link_libraries(exemplar_host PRIVATE ZLIB::ZLIB)

add_executable(exemplar-plan cli/main.cpp cli/cli_util.cpp cli/cmd_plan.cpp)
target_link_libraries(exemplar-plan PRIVATE exemplar_host CLI11::CLI11)
target_compile_definitions(exemplar-plan PRIVATE EXEMPLAR_PYTHON="${EXEMPLAR_VENV}/bin/python"
  EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
target_compile_options(exemplar-plan PRIVATE -Wall -Wextra -Werror)

add_executable(exemplar-bench-regions bench/bench_regions.cpp)
target_include_directories(exemplar-bench-regions PRIVATE src)
target_link_libraries(exemplar-bench-regions PRIVATE exemplar_host)
target_compile_definitions(exemplar-bench-regions PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")

add_executable(exemplar-bench-plan bench/bench_plan.cpp)
target_link_libraries(exemplar-bench-plan PRIVATE exemplar_host)
target_compile_definitions(exemplar-bench-plan PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
