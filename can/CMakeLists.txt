# can/: the CAN FD protocol. exemplar.dbc is the one source; at build time it
# becomes C99 pack/unpack code in build/can/ (never committed):
#   exemplar_can.{h,c}         cantools generate_c_source --use-round (the .venv's
#                              pinned cantools): one struct and pack/unpack/
#                              encode/decode per message, no malloc
#   exemplar_can_layout.{h,c}  tools/codegen/gen_can_c.py (numbers from the DBC's
#                              attributes, read by python/exemplar/canbus/layout.py):
#                              bus and joint tables, node/command ids, protocol
#                              constants, one-layout aliases, SERVO per bus
# Target exemplar_can_c (static, C99, links libm for round()). Both generated
# files compile cleanly with the firmware core's flags, so the library is built
# with them too and the core includes "exemplar_can_layout.h" (which includes
# "exemplar_can.h") without any relaxation.
set(CAN_DBC ${CMAKE_CURRENT_SOURCE_DIR}/exemplar.dbc)
set(CAN_GEN ${CMAKE_BINARY_DIR}/can)
set(CAN_PY ${EXEMPLAR_VENV}/bin/python)
set(CAN_GEN_C_PY ${CMAKE_SOURCE_DIR}/tools/codegen/gen_can_c.py)
set(CAN_LAYOUT_PY ${CMAKE_SOURCE_DIR}/python/exemplar/canbus/layout.py)
set(CAN_OUT ${CAN_GEN}/exemplar_can.c ${CAN_GEN}/exemplar_can.h
            ${CAN_GEN}/exemplar_can_layout.c ${CAN_GEN}/exemplar_can_layout.h
            ${CAN_GEN}/exemplar_can_roundtrip.c)
add_custom_command(
  OUTPUT ${CAN_OUT}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CAN_GEN}
  COMMAND ${CAN_PY} -m cantools generate_c_source --use-round --database-name exemplar_can
          -o ${CAN_GEN} ${CAN_DBC}
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_SOURCE_DIR}/python
          ${CAN_PY} ${CAN_GEN_C_PY} --dbc ${CAN_DBC} --c-out ${CAN_GEN}
          --c-roundtrip ${CAN_GEN}/exemplar_can_roundtrip.c
  DEPENDS ${CAN_DBC} ${CAN_GEN_C_PY} ${CAN_LAYOUT_PY}
  COMMENT "cantools (venv) + tools/codegen/gen_can_c.py: C99 pack/unpack for can/exemplar.dbc")
add_custom_target(exemplar_can_gen ALL DEPENDS ${CAN_OUT})

set(EXEMPLAR_CAN_STRICT -Wall -Wextra -Werror -pedantic -Wdouble-promotion -Wconversion)
add_library(exemplar_can_c STATIC ${CAN_GEN}/exemplar_can.c ${CAN_GEN}/exemplar_can_layout.c)
add_dependencies(exemplar_can_c exemplar_can_gen)
set_target_properties(exemplar_can_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_compile_options(exemplar_can_c PRIVATE ${EXEMPLAR_CAN_STRICT})
target_include_directories(exemplar_can_c PUBLIC ${CAN_GEN})
target_link_libraries(exemplar_can_c PUBLIC m)

# Test driver of tests/python/test_can_dbc.py: packs what it reads with the C code.
add_executable(exemplar-can-roundtrip ${CAN_GEN}/exemplar_can_roundtrip.c)
set_target_properties(exemplar-can-roundtrip PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(exemplar-can-roundtrip PRIVATE ${EXEMPLAR_CAN_STRICT})
target_link_libraries(exemplar-can-roundtrip PRIVATE exemplar_can_c)

# CAN FD round trip (make bench) and the reference raw-socket code for firmware/sim.
add_executable(exemplar-can-ping examples/can_ping.c)
set_target_properties(exemplar-can-ping PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(exemplar-can-ping PRIVATE ${EXEMPLAR_CAN_STRICT})
target_link_libraries(exemplar-can-ping PRIVATE exemplar_can_c)
