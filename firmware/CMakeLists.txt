# firmware/: the servo loop. core/ is portable C99 (no heap, no stdio, no OS,
# single precision), built as build/firmware/core/libexemplar_fw_core.a and
# checked by nm (tests/firmware); port/linux/ is exemplar-fw (LCM transport,
# timer or lockstep); support/ builds synthetic plan tables for the tests and
# the benchmark; bench/ is exemplar-bench-fw; targets/ replays recorded runs on
# other builds of the core (32-bit, C11, a Cortex-M4F under QEMU).
set(EXEMPLAR_FW_C_FLAGS -std=c99 -Wall -Wextra -Werror -pedantic -Wdouble-promotion -Wconversion
    -ffp-contract=off -fno-math-errno)
# The core's warnings: libcanard's set (its tests/CMakeLists.txt), with no
# extensions (-std=c99/c11, not gnu). The core's three exact float comparisons
# are handled in place (plan_table.c's pragma, plan_interp.c's a > 0).
set(EXEMPLAR_FW_CORE_WARNINGS -Wall -Wextra -Werror -pedantic -Wdouble-promotion -Wswitch-enum -Wfloat-equal
    -Wundef -Wconversion -Wtype-limits -Wsign-conversion -Wcast-align -Wmissing-declarations)
set(EXEMPLAR_FW_CORE_C_FLAGS -std=c99 ${EXEMPLAR_FW_CORE_WARNINGS} -ffp-contract=off -fno-math-errno)

file(GLOB EXEMPLAR_FW_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/src/*.c)
add_library(exemplar_fw_core STATIC ${EXEMPLAR_FW_CORE_SOURCES})
target_include_directories(exemplar_fw_core PUBLIC core/include)
target_compile_options(exemplar_fw_core PRIVATE ${EXEMPLAR_FW_CORE_C_FLAGS})
set_target_properties(exemplar_fw_core PROPERTIES ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/core)

add_library(exemplar_fw_support STATIC support/plan_builder.c)
target_include_directories(exemplar_fw_support PUBLIC support)
target_link_libraries(exemplar_fw_support PUBLIC exemplar_fw_core m)
target_compile_options(exemplar_fw_support PRIVATE ${EXEMPLAR_FW_C_FLAGS})
set_target_properties(exemplar_fw_support PROPERTIES ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The Linux port, less its main: shared by exemplar-fw and the benchmark.
add_library(exemplar_fw_port STATIC
  port/linux/app.c port/linux/clock.c port/linux/files.c port/linux/lcm_transport.c
  port/linux/loop_stats.c port/linux/options.c port/linux/run_lockstep.c port/linux/run_realtime.c
  port/linux/can_bus.c port/linux/can_transport.c port/linux/can_rx.c port/linux/can_steps.c
  port/linux/can_drives.c port/linux/can_upload.c port/linux/can_tx.c port/linux/can_stats.c)
target_include_directories(exemplar_fw_port PUBLIC port/linux)
target_link_libraries(exemplar_fw_port PUBLIC exemplar_fw_core exemplar_lcmtypes_c exemplar_can_c exemplar_lcm_filter m)
target_compile_options(exemplar_fw_port PRIVATE ${EXEMPLAR_FW_C_FLAGS})
target_compile_definitions(exemplar_fw_port PUBLIC _POSIX_C_SOURCE=200809L
  PRIVATE EXEMPLAR_FW_DEFAULT_URDF="${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf" EXEMPLAR_FW_ROBOT_JOINTS=17)
set_target_properties(exemplar_fw_port PROPERTIES ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_executable(exemplar-fw port/linux/main.c)
target_link_libraries(exemplar-fw PRIVATE exemplar_fw_port)
target_compile_options(exemplar-fw PRIVATE ${EXEMPLAR_FW_C_FLAGS})

add_executable(exemplar-bench-fw bench/bench_fw.c)
target_link_libraries(exemplar-bench-fw PRIVATE exemplar_fw_port exemplar_fw_support)
target_compile_options(exemplar-bench-fw PRIVATE ${EXEMPLAR_FW_C_FLAGS})
target_compile_definitions(exemplar-bench-fw PRIVATE EXEMPLAR_FW_DEFAULT_URDF="${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf")

# The core's unit tests (cmocka) and the nm check, registered with ctest.
enable_testing()
add_subdirectory(${CMAKE_SOURCE_DIR}/tests/firmware ${CMAKE_BINARY_DIR}/tests/firmware)

# Recorded scenarios, the core's C99/C11 x 32/64-bit matrix and the Cortex-M4F
# target (cross build, size, QEMU run): targets/.
add_subdirectory(targets)

# The 17 drives and the vision node in C, for the firmware's CAN tests on vcan
# (tests/vcan/drive_emu.c; Python cannot keep 1 kHz lockstep under QEMU/TCG).
add_executable(exemplar-can-drive-emu ${CMAKE_SOURCE_DIR}/tests/vcan/drive_emu.c)
target_link_libraries(exemplar-can-drive-emu PRIVATE exemplar_can_c m)
target_compile_options(exemplar-can-drive-emu PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic -Wdouble-promotion)
