# fuzz/: libFuzzer harnesses (fuzz/README.md), built only with -DEXEMPLAR_FUZZ=ON
# by clang, in a build folder of their own (build-fuzz/, `make fuzz`). Each
# harness compiles the sources it exercises itself, with the fuzzer's coverage
# instrumentation and ASan + UBSan (every UBSan check fatal), so nothing else
# of the project needs to be built with clang. Binaries: build-fuzz/fuzz/.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EXEMPLAR_FUZZ needs clang: configure with CC=clang CXX=clang++ (make fuzz does)")
endif()

set(FUZZ_SAN -fsanitize=fuzzer,address,undefined)
set(FUZZ_FLAGS -g -O2 -fno-omit-frame-pointer ${FUZZ_SAN} -fno-sanitize-recover=all
    -ffunction-sections -fdata-sections)
set(SRC ${CMAKE_SOURCE_DIR})
set(GEN_CAN ${CMAKE_BINARY_DIR}/can)
set(GEN_LCM_C ${CMAKE_BINARY_DIR}/lcmtypes/c)

file(GLOB FUZZ_FW_CORE ${SRC}/firmware/core/src/*.c)
set(FUZZ_CAN_GEN ${GEN_CAN}/exemplar_can.c ${GEN_CAN}/exemplar_can_layout.c)
set_source_files_properties(${FUZZ_CAN_GEN} PROPERTIES GENERATED TRUE)
set(FUZZ_FW_APP ${SRC}/firmware/port/linux/app.c ${SRC}/firmware/port/linux/clock.c
    ${SRC}/firmware/port/linux/files.c ${SRC}/firmware/port/linux/loop_stats.c)
set(FUZZ_FW_CAN ${SRC}/firmware/port/linux/can_rx.c ${SRC}/firmware/port/linux/can_steps.c
    ${SRC}/firmware/port/linux/can_drives.c ${SRC}/firmware/port/linux/can_upload.c
    ${SRC}/firmware/port/linux/can_tx.c ${SRC}/firmware/port/linux/can_stats.c)
set(FUZZ_LCM_C)
foreach(t box_state_t fw_command_t joint_state_t plan_chunk_t joint_command_t fw_status_t plan_ack_t telemetry_t)
  list(APPEND FUZZ_LCM_C ${GEN_LCM_C}/exemplar_${t}.c)
endforeach()
set_source_files_properties(${FUZZ_LCM_C} PROPERTIES GENERATED TRUE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

# The wheel's LCM (as lcmtypes/CMakeLists.txt finds it; its imported target is local to that folder).
file(GLOB FUZZ_LCM_SITE LIST_DIRECTORIES true ${EXEMPLAR_VENV}/lib/python3*/site-packages)
list(GET FUZZ_LCM_SITE 0 FUZZ_LCM_SITE)
find_package(lcm 1.5.3 EXACT CONFIG REQUIRED PATHS ${FUZZ_LCM_SITE}/lib/lcm/cmake NO_DEFAULT_PATH)

add_custom_target(fuzz)

# exemplar_fuzz(NAME SOURCES...): one harness, build-fuzz/fuzz/NAME.
function(exemplar_fuzz name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${FUZZ_SAN} -Wl,--gc-sections)
  target_include_directories(${name} PRIVATE ${SRC}/fuzz ${SRC}/firmware/core/include ${SRC}/firmware/core/src)
  target_compile_definitions(${name} PRIVATE EXEMPLAR_FUZZ_URDF="${SRC}/data/robot/humanoid.urdf")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz
                        C_STANDARD 99 C_EXTENSIONS OFF)
  add_dependencies(fuzz ${name})
endfunction()

exemplar_fuzz(fuzz_fw_upload fw_upload.c ${FUZZ_FW_CORE})
exemplar_fuzz(fuzz_fw_commands fw_commands.c ${FUZZ_FW_CORE} ${SRC}/firmware/support/plan_builder.c)
target_include_directories(fuzz_fw_commands PRIVATE ${SRC}/firmware/support)
target_link_libraries(fuzz_fw_commands PRIVATE m)

exemplar_fuzz(fuzz_fw_can fw_can.c ${FUZZ_FW_CORE} ${FUZZ_FW_APP} ${FUZZ_FW_CAN} ${FUZZ_CAN_GEN})
add_dependencies(fuzz_fw_can exemplar_can_gen)
target_include_directories(fuzz_fw_can PRIVATE ${SRC}/firmware/port/linux ${GEN_CAN})
target_compile_definitions(fuzz_fw_can PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(fuzz_fw_can PRIVATE m)

exemplar_fuzz(fuzz_fw_lcm fw_lcm.c ${FUZZ_FW_CORE} ${FUZZ_FW_APP} ${FUZZ_LCM_C})
add_dependencies(fuzz_fw_lcm exemplar_lcmtypes_gen)
target_include_directories(fuzz_fw_lcm BEFORE PRIVATE ${SRC}/firmware/port/linux ${GEN_LCM_C}
  $<TARGET_PROPERTY:exemplar_lcmtypes_c,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(fuzz_fw_lcm PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(fuzz_fw_lcm PRIVATE exemplar_lcm_filter lcm m)

exemplar_fuzz(fuzz_sim_can sim_can.cpp ${SRC}/sim/src/can_frames.cpp ${SRC}/sim/src/can_drives.cpp ${FUZZ_CAN_GEN})
add_dependencies(fuzz_sim_can exemplar_can_gen)
target_include_directories(fuzz_sim_can PRIVATE ${SRC}/sim/src ${GEN_CAN})
target_link_libraries(fuzz_sim_can PRIVATE exemplar_lcmtypes_cpp Eigen3::Eigen)

exemplar_fuzz(fuzz_sim_lcm sim_lcm.cpp)
target_link_libraries(fuzz_sim_lcm PRIVATE exemplar_lcmtypes_cpp)

find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZ_ODE REQUIRED IMPORTED_TARGET ode>=0.16)  # scenario.hpp's box_body.hpp: headers only
exemplar_fuzz(fuzz_json json_readers.cpp
  ${SRC}/common/src/json_fields.cpp ${SRC}/common/src/object.cpp ${SRC}/common/src/geometry.cpp
  ${SRC}/common/src/demonstration.cpp ${SRC}/common/src/scene.cpp
  ${SRC}/planner/src/problem_json.cpp ${SRC}/sim/src/scenario.cpp)
target_include_directories(fuzz_json PRIVATE ${SRC}/common/include ${SRC}/planner/include ${SRC}/sim/src)
target_link_libraries(fuzz_json PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json PkgConfig::FUZZ_ODE)
