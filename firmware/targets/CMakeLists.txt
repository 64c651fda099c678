# firmware/targets/: the core on other builds than exemplar-fw's.
#   replay/     a recorded scenario (scenario.h): exemplar-fw-record runs the
#               host build on the demonstration plan (box-30x52) with a
#               synthetic sensor sequence closed around the core, and stores
#               its answers; exemplar-fw-replay-check replays it on another build.
#   the matrix  the core as C99 and C11, 64- and 32-bit (libcanard's warning
#               set), each replaying the recording (ctest firmware.matrix.*);
#               the cmocka unit tests also as C11 (C99 64-bit: firmware.test_*).
#   plan_check/ exemplar-fw-plan-check: the core's verdict on plan table files.
#   cortex-m4/  the core cross-compiled for a Cortex-M4F (arm-none-eabi-gcc,
#               newlib), its size, and the recording replayed under QEMU
#               (mps2-an386): ctest firmware.cortex_m4.qemu (slow), report.sh.
set(FW_SCENARIO ${CMAKE_CURRENT_BINARY_DIR}/demo.scn)
set(FW_DEMO_PLAN ${CMAKE_BINARY_DIR}/tests/firmware/demo-plan.bin)
set(FW_REPLAY_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.c ${CMAKE_CURRENT_SOURCE_DIR}/replay/scenario.c)

add_executable(exemplar-fw-record replay/record.c ${FW_REPLAY_SOURCES})
target_include_directories(exemplar-fw-record PRIVATE replay)
target_link_libraries(exemplar-fw-record PRIVATE exemplar_fw_core m)
target_compile_options(exemplar-fw-record PRIVATE ${EXEMPLAR_FW_CORE_C_FLAGS})
set_target_properties(exemplar-fw-record PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_custom_command(OUTPUT ${FW_SCENARIO}
  COMMAND exemplar-fw-record ${FW_DEMO_PLAN} ${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf 17 ${FW_SCENARIO}
  DEPENDS exemplar-fw-record exemplar_fw_test_plan ${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf
  COMMENT "exemplar-fw-record: the recorded scenario the other builds of the core replay")
add_custom_target(exemplar_fw_scenario ALL DEPENDS ${FW_SCENARIO})

include(matrix.cmake)
# The Cortex-M4F cross build is not instrumented by a sanitizer: a sanitized build
# (EXEMPLAR_SANITIZE, make test-sanitize) leaves it out.
if(NOT EXEMPLAR_SANITIZE)
  include(cortex-m4/host.cmake)
endif()

# exemplar-fw-plan-check: the core's verdict on plan table files (an upload of
# each, and a whole-file parse; they must agree), no transport. ctest
# firmware.plan_conformance runs it over the conformance corpus
# (tests/data/plan-conformance/, docs/plan-format.md "Conformance corpus").
add_executable(exemplar-fw-plan-check plan_check/plan_check.c)
target_link_libraries(exemplar-fw-plan-check PRIVATE exemplar_fw_core)
target_compile_options(exemplar-fw-plan-check PRIVATE ${EXEMPLAR_FW_C_FLAGS})
target_compile_definitions(exemplar-fw-plan-check PRIVATE
  EXEMPLAR_FW_DEFAULT_URDF="${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf")
add_test(NAME firmware.plan_conformance
  COMMAND exemplar-fw-plan-check --robot ${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf --joints 17
          --expect ${CMAKE_SOURCE_DIR}/tests/data/plan-conformance/reasons.txt)
set_tests_properties(firmware.plan_conformance PROPERTIES LABELS fast)
