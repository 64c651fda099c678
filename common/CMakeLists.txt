# common/: exemplar_common, the small library the planner, the robot model and
# the simulator all link (see common/README.md): the plan-table codec, the
# demonstration / target / scene readers, the robot description read once from
# the URDF (joint order, limits, links, collisions), planar objects and
# geometry, JSON field helpers. Only Eigen, nlohmann-json, zlib and urdfdom.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(ZLIB REQUIRED)

file(GLOB EXEMPLAR_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exemplar_common STATIC ${EXEMPLAR_COMMON_SOURCES})
target_include_directories(exemplar_common PUBLIC include)
target_include_directories(exemplar_common SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
# urdfdom is PUBLIC at link time: RobotDescription holds urdfdom's model, which
# exemplar_robot hands to kdl_parser. zlib: the CRC-32 of plan tables and the robot identity.
target_link_libraries(exemplar_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${urdfdom_LIBRARIES}
  PRIVATE ZLIB::ZLIB)
target_compile_options(exemplar_common PRIVATE -Wall -Wextra -Wpedantic -Werror)
set_target_properties(exemplar_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
