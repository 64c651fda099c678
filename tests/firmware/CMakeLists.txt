# The firmware core's unit tests (cmocka), one executable per file, each a
# ctest test; plus the nm check that the core has no heap, stdio or double libm.
find_path(CMOCKA_INCLUDE cmocka.h REQUIRED)
find_library(CMOCKA_LIB cmocka REQUIRED)

# A real plan: the shipped demonstration on the 0.30 x 0.52 box, made at build time.
set(FW_TEST_PLAN ${CMAKE_CURRENT_BINARY_DIR}/demo-plan.bin)
add_custom_command(OUTPUT ${FW_TEST_PLAN}
  COMMAND $<TARGET_FILE:exemplar-plan> plan ${CMAKE_SOURCE_DIR}/data/demonstration.json
          ${CMAKE_SOURCE_DIR}/data/targets/box-30x52.json -o ${FW_TEST_PLAN} > ${FW_TEST_PLAN}.log
  DEPENDS exemplar-plan ${CMAKE_SOURCE_DIR}/data/demonstration.json ${CMAKE_SOURCE_DIR}/data/targets/box-30x52.json
          ${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf ${CMAKE_SOURCE_DIR}/data/scene.json
  COMMENT "exemplar-plan: the firmware tests' real plan table")
add_custom_target(exemplar_fw_test_plan ALL DEPENDS ${FW_TEST_PLAN})

add_library(exemplar_fw_test_util STATIC fw_test_util.c)
target_include_directories(exemplar_fw_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMOCKA_INCLUDE})
target_link_libraries(exemplar_fw_test_util PUBLIC exemplar_fw_support ${CMOCKA_LIB})
target_compile_definitions(exemplar_fw_test_util PUBLIC FW_TEST_PLAN="${FW_TEST_PLAN}"
  FW_TEST_URDF="${CMAKE_SOURCE_DIR}/data/robot/humanoid.urdf")
target_compile_options(exemplar_fw_test_util PRIVATE -std=c99 -Wall -Wextra -Werror)
# (the C11 build of these tests: firmware/targets/matrix.cmake)

file(GLOB FW_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${FW_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(fw_${name} ${src})
  target_link_libraries(fw_${name} PRIVATE exemplar_fw_test_util)
  target_compile_options(fw_${name} PRIVATE -std=c99 -Wall -Wextra -Werror)
  set_target_properties(fw_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  add_dependencies(fw_${name} exemplar_fw_test_plan)
  add_test(NAME firmware.${name} COMMAND fw_${name})
  set_tests_properties(firmware.${name} PROPERTIES LABELS fast)
endforeach()

# The Linux port's LCM transport frees what it allocates (malloc and free wrapped at link time).
add_executable(fw_port_lcm_transport_close port_lcm_transport_close.c)
target_include_directories(fw_port_lcm_transport_close PRIVATE ${CMOCKA_INCLUDE})
target_link_libraries(fw_port_lcm_transport_close PRIVATE exemplar_fw_port ${CMOCKA_LIB}
  -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free)
target_compile_options(fw_port_lcm_transport_close PRIVATE -std=c99 -Wall -Wextra -Werror)
set_target_properties(fw_port_lcm_transport_close PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME firmware.port_lcm_transport_close COMMAND fw_port_lcm_transport_close)
set_tests_properties(firmware.port_lcm_transport_close PROPERTIES LABELS fast)

# nm: the core library, and (must fail) a library that uses malloc and sqrt.
# The sanitized build (EXEMPLAR_SANITIZE) lets the core call the ASan/UBSan runtime.
set(FW_NM_SANITIZER_ARG)
if(EXEMPLAR_SANITIZE)
  set(FW_NM_SANITIZER_ARG --sanitizer-runtime)
endif()
add_test(NAME firmware.nm_core COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/nm_check.sh ${CMAKE_NM}
         $<TARGET_FILE:exemplar_fw_core> ${FW_NM_SANITIZER_ARG})
add_library(exemplar_fw_nm_bad STATIC nm_bad.c)
set_target_properties(exemplar_fw_nm_bad PROPERTIES ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/nm-negative-control)  # no "core" in the path: the repo hook scans those
# (not WILL_FAIL: that passed on any failure, the path guard's refusal included)
add_test(NAME firmware.nm_check_catches_heap_and_double COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/nm_check_control.sh
         ${CMAKE_NM} $<TARGET_FILE:exemplar_fw_nm_bad> ${FW_NM_SANITIZER_ARG})
set_tests_properties(firmware.nm_check_catches_heap_and_double PROPERTIES LABELS fast)
set_tests_properties(firmware.nm_core PROPERTIES LABELS fast)
