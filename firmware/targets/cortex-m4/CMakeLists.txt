# The bare-metal Cortex-M4F image (built by the host build as an external
# project, toolchain.cmake): the core, the replay driver, and this target's
# startup, semihosting and timer glue, linked for QEMU's mps2-an386 board
# (link.ld). The core is also a library of its own here, so its own flash and
# RAM can be told apart from the image's (report.sh).
cmake_minimum_required(VERSION 3.16)
project(exemplar_fw_cortex_m4 C)

set(FW ${EXEMPLAR_FW_ROOT})
separate_arguments(warnings UNIX_COMMAND "${EXEMPLAR_FW_CORE_WARNINGS}")
set(flags -std=c99 ${warnings} -ffp-contract=off -fno-math-errno -O2 -ffunction-sections -fdata-sections)

file(GLOB core_sources CONFIGURE_DEPENDS ${FW}/core/src/*.c)
add_library(exemplar_fw_core_m4 STATIC ${core_sources})
target_include_directories(exemplar_fw_core_m4 PUBLIC ${FW}/core/include)
target_compile_options(exemplar_fw_core_m4 PRIVATE ${flags})

add_executable(fw-cortex-m4.elf startup.c semihost.c cycle_timer.c stack_probe.c main.c ${FW}/targets/replay/replay.c
               ${FW}/targets/replay/scenario.c)
target_include_directories(fw-cortex-m4.elf PRIVATE ${FW}/targets/replay)
target_compile_options(fw-cortex-m4.elf PRIVATE ${flags})
target_link_libraries(fw-cortex-m4.elf PRIVATE exemplar_fw_core_m4 m)
target_link_options(fw-cortex-m4.elf PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/link.ld -Wl,--gc-sections
                    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/fw-cortex-m4.map)
set_target_properties(fw-cortex-m4.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/link.ld)
