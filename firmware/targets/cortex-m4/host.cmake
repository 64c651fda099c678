# The Cortex-M4F target, from the host build: cross-builds cortex-m4/ (its own
# CMake project, toolchain.cmake) as an external project, and registers the
# QEMU replay as ctest firmware.cortex_m4.qemu (label slow: it needs QEMU) and
# the report as the target fw-cortex-m4-report (report.sh: flash/RAM and
# instructions per control step). Without arm-none-eabi-gcc or
# qemu-system-arm the test fails saying which package is missing.
find_program(EXEMPLAR_ARM_GCC arm-none-eabi-gcc)
find_program(EXEMPLAR_QEMU_ARM qemu-system-arm)
set(FW_M4_DIR ${CMAKE_CURRENT_BINARY_DIR}/cortex-m4)
set(FW_M4_ELF ${FW_M4_DIR}/fw-cortex-m4.elf)
set(FW_M4_REPORT ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m4/report.sh)

if(EXEMPLAR_ARM_GCC)
  include(ExternalProject)
  string(REPLACE ";" " " fw_m4_warnings "${EXEMPLAR_FW_CORE_WARNINGS}")
  ExternalProject_Add(fw_cortex_m4
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m4
    BINARY_DIR ${FW_M4_DIR}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/cortex-m4/toolchain.cmake
               -DCMAKE_BUILD_TYPE=Release -DEXEMPLAR_FW_ROOT=${CMAKE_SOURCE_DIR}/firmware
               "-DEXEMPLAR_FW_CORE_WARNINGS=${fw_m4_warnings}"
               -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER}
    INSTALL_COMMAND ""
    BUILD_ALWAYS 1
    BUILD_BYPRODUCTS ${FW_M4_ELF})
  add_custom_target(fw-cortex-m4-report
    COMMAND sh ${FW_M4_REPORT} ${FW_M4_ELF} ${FW_SCENARIO}
    DEPENDS fw_cortex_m4 exemplar_fw_scenario
    USES_TERMINAL)
  add_test(NAME firmware.cortex_m4.qemu COMMAND sh ${FW_M4_REPORT} ${FW_M4_ELF} ${FW_SCENARIO})
else()
  add_test(NAME firmware.cortex_m4.qemu COMMAND sh -c
           "echo 'no arm-none-eabi-gcc: install gcc-arm-none-eabi libnewlib-arm-none-eabi (tools/apt-packages.txt)'; exit 1")
endif()
set_tests_properties(firmware.cortex_m4.qemu PROPERTIES LABELS slow TIMEOUT 600)
