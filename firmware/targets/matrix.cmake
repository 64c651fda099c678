# The core's build matrix (issue 11, libcanard style): C99 and C11, 64- and
# 32-bit. Each cell builds the core with libcanard's warning set and replays
# the recorded scenario (exemplar-fw-replay-check), comparing with the host
# recording: refusals, states and modes exactly, torques to FW_MATRIX_TOLERANCE.
# 64-bit C11 also runs every cmocka unit test (no 32-bit cmocka on the machine:
# the -m32 cells compile, link and self-check). A machine whose compiler
# cannot build -m32 (no gcc-multilib) gets a test that fails saying so.
include(CheckCSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -m32)
set(CMAKE_REQUIRED_LINK_OPTIONS -m32)
check_c_source_compiles("#include <math.h>\nint main(void) { return (int)sqrtf(4.0f) - 2; }" EXEMPLAR_FW_HAVE_M32)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)

# 64-bit: the same SSE float arithmetic as the recording, so the torques are
# bit-identical (0). i386's x87 keeps intermediates in extended precision
# (rounded at each assignment under -std=c*), hence a small bound there.
set(FW_MATRIX_TOLERANCE_64 0)
set(FW_MATRIX_TOLERANCE_32 1e-3)

function(fw_matrix_cell std bits)
  set(cell c${std}_m${bits})
  set(flags -std=c${std} ${EXEMPLAR_FW_CORE_WARNINGS} -ffp-contract=off -fno-math-errno -m${bits})
  add_library(exemplar_fw_core_${cell} STATIC EXCLUDE_FROM_ALL ${EXEMPLAR_FW_CORE_SOURCES})
  target_include_directories(exemplar_fw_core_${cell} PUBLIC ${CMAKE_SOURCE_DIR}/firmware/core/include)
  target_compile_options(exemplar_fw_core_${cell} PRIVATE ${flags})
  target_link_options(exemplar_fw_core_${cell} INTERFACE -m${bits})
  set_target_properties(exemplar_fw_core_${cell} PROPERTIES ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/matrix)
  add_executable(fw_replay_check_${cell} replay/check.c ${FW_REPLAY_SOURCES})
  target_include_directories(fw_replay_check_${cell} PRIVATE replay)
  target_link_libraries(fw_replay_check_${cell} PRIVATE exemplar_fw_core_${cell} m)
  target_compile_options(fw_replay_check_${cell} PRIVATE ${flags})
  set_target_properties(fw_replay_check_${cell} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/matrix)
  add_test(NAME firmware.matrix.${cell}.replay
           COMMAND fw_replay_check_${cell} ${FW_SCENARIO} ${FW_MATRIX_TOLERANCE_${bits}})
  set_tests_properties(firmware.matrix.${cell}.replay PROPERTIES LABELS fast)
endfunction()

foreach(std 99 11)
  fw_matrix_cell(${std} 64)
  if(EXEMPLAR_FW_HAVE_M32)
    fw_matrix_cell(${std} 32)
  else()
    add_test(NAME firmware.matrix.c${std}_m32.replay COMMAND sh -c
             "echo 'the compiler cannot build -m32: install gcc-multilib (tools/apt-packages.txt)'; exit 1")
    set_tests_properties(firmware.matrix.c${std}_m32.replay PROPERTIES LABELS fast)
  endif()
endforeach()

# The comparison itself refuses a changed recording (negative control).
add_test(NAME firmware.matrix.replay_catches_a_difference
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/firmware/replay_catches_difference.sh
                 $<TARGET_FILE:fw_replay_check_c99_m64> ${FW_SCENARIO} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(firmware.matrix.replay_catches_a_difference PROPERTIES LABELS fast)

# The cmocka unit tests against the C11 core (their own code as C11 too).
file(GLOB FW_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/firmware/test_*.c)
foreach(src ${FW_UNIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(fw_c11_${name} ${src} ${CMAKE_SOURCE_DIR}/tests/firmware/fw_test_util.c
                 ${CMAKE_SOURCE_DIR}/firmware/support/plan_builder.c)
  target_include_directories(fw_c11_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/firmware
                             ${CMAKE_SOURCE_DIR}/firmware/support ${CMOCKA_INCLUDE})
  target_link_libraries(fw_c11_${name} PRIVATE exemplar_fw_core_c11_m64 ${CMOCKA_LIB} m)
  target_compile_options(fw_c11_${name} PRIVATE -std=c11 -Wall -Wextra -Werror)
  target_compile_definitions(fw_c11_${name} PRIVATE FW_TEST_PLAN="${FW_DEMO_PLAN}"
                             FW_TEST_URDF="${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf")
  set_target_properties(fw_c11_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/matrix)
  add_dependencies(fw_c11_${name} exemplar_fw_test_plan)
  add_test(NAME firmware.matrix.c11_m64.${name} COMMAND fw_c11_${name})
  set_tests_properties(firmware.matrix.c11_m64.${name} PROPERTIES LABELS fast)
endforeach()
