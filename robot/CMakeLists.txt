# robot/: exemplar_robot, the planner's model of the robot (see robot/README.md):
# KDL kinematics and dynamics built from common's RobotDescription, and the arm
# IK (NLopt). kdl_parser's own (catkin) config drags in rosconsole, urdf,
# pluginlib and an ament Python step that fails outside ROS; the library and
# header are all we use.
find_package(NLopt REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_library(KDL_PARSER_LIB kdl_parser REQUIRED)
find_path(KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp REQUIRED)

file(GLOB EXEMPLAR_ROBOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exemplar_robot STATIC ${EXEMPLAR_ROBOT_SOURCES})
target_include_directories(exemplar_robot PUBLIC include)
target_include_directories(exemplar_robot SYSTEM PRIVATE ${KDL_PARSER_INCLUDE} ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_link_libraries(exemplar_robot PUBLIC exemplar_common
  PRIVATE ${KDL_PARSER_LIB} ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES} NLopt::nlopt)
target_compile_options(exemplar_robot PRIVATE -Wall -Wextra -Wpedantic -Werror)
set_target_properties(exemplar_robot PROPERTIES POSITION_INDEPENDENT_CODE ON)
