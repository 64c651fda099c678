# sim/: the ODE humanoid simulator (issue 5) that stands in for the robot:
#   exemplar_sim        library: robot description (exemplar_common) -> ODE model, box and table, contacts,
#                       sensors, LCM and CAN transports, lockstep / real-time loop
#   exemplar-sim        the simulator process (cli/main.cpp)
#   exemplar-bench-sim  steps per second, full humanoid and box in contact
# and its GoogleTest suite in tests/sim (registered with ctest from here, so the
# top-level CMakeLists.txt needs only `add_subdirectory(sim)`).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode>=0.16)  # Debian's: double precision
find_package(Threads REQUIRED)  # the truth log's writer thread

file(GLOB EXEMPLAR_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(exemplar_sim STATIC ${EXEMPLAR_SIM_SOURCES})
target_include_directories(exemplar_sim PUBLIC src)
# exemplar_common only (robot description, scene, target, plan table): no KDL,
# NLopt or Qhull in the simulator (tests/sim: sim.links_common_only).
target_link_libraries(exemplar_sim PUBLIC exemplar_common exemplar_lcmtypes_cpp exemplar_can_c exemplar_lcm_filter PkgConfig::ODE
  Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(exemplar_sim PRIVATE -Wall -Wextra -Wpedantic -Werror)

add_executable(exemplar-sim cli/main.cpp cli/sim_options.cpp)
target_link_libraries(exemplar-sim PRIVATE exemplar_sim CLI11::CLI11)
target_compile_definitions(exemplar-sim PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
target_compile_options(exemplar-sim PRIVATE -Wall -Wextra -Werror)

add_executable(exemplar-bench-sim bench/bench_sim.cpp)
# The benchmark makes the shipped plan and holds it with the planner's KDL model.
target_link_libraries(exemplar-bench-sim PRIVATE exemplar_sim exemplar_planner)
target_compile_definitions(exemplar-bench-sim PRIVATE EXEMPLAR_DATA="${CMAKE_SOURCE_DIR}/data")
target_compile_options(exemplar-bench-sim PRIVATE -Wall -Wextra -Werror)

enable_testing()
add_subdirectory(${CMAKE_SOURCE_DIR}/tests/sim ${CMAKE_BINARY_DIR}/tests/sim)
