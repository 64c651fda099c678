# lcmtypes/: the messages every part shares, generated at build time by the
# .venv's lcm-gen 1.5.3 (never Debian's LCM in /usr, never committed):
#   exemplar_lcmtypes_c    C structs + (de)serialisers, linked with the wheel's liblcm
#   exemplar_lcmtypes_cpp  header-only C++ classes
#   python/exemplar_lcm    Python: `from exemplar_lcm.exemplar import joint_state_t`
#
# The Python classes are generated into the source tree's python/ folder
# (gitignored), next to the `exemplar` package, not into build/: python/ is the
# distribution that tools/bootstrap.sh installs editable (`pip install -e
# python`, a plain path entry for python/), so exemplar_lcm imports like any
# module of it, with no .pth file pointing into a build folder. The files are a
# pure function of lcmtypes/*.lcm, so two build folders write the same ones.
set(LCM_SITE ${EXEMPLAR_VENV}/lib/python3.11/site-packages)
file(GLOB LCM_SITE_GLOB LIST_DIRECTORIES true ${EXEMPLAR_VENV}/lib/python3*/site-packages)
if(LCM_SITE_GLOB)
  list(GET LCM_SITE_GLOB 0 LCM_SITE)
endif()
find_package(lcm 1.5.3 EXACT CONFIG REQUIRED PATHS ${LCM_SITE}/lib/lcm/cmake NO_DEFAULT_PATH)
set(LCM_GEN ${LCM_SITE}/bin/lcm-gen)
set(LCM_INCLUDE ${LCM_SITE}/include)

file(GLOB LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(GEN ${CMAKE_CURRENT_BINARY_DIR})
set(PY_GEN ${CMAKE_SOURCE_DIR}/python)
set(C_SOURCES)
set(OUTPUTS)
foreach(f ${LCM_FILES})
  get_filename_component(name ${f} NAME_WE)
  list(APPEND C_SOURCES ${GEN}/c/exemplar_${name}.c)
  list(APPEND OUTPUTS ${GEN}/c/exemplar_${name}.c ${GEN}/c/exemplar_${name}.h
       ${GEN}/cpp/exemplar/${name}.hpp ${PY_GEN}/exemplar_lcm/exemplar/${name}.py)
endforeach()
add_custom_command(
  OUTPUT ${OUTPUTS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN}/c ${GEN}/cpp ${PY_GEN}
  COMMAND ${LCM_GEN} --lazy -c --c-cpath ${GEN}/c --c-hpath ${GEN}/c ${LCM_FILES}
  COMMAND ${LCM_GEN} --lazy -x --cpp-hpath ${GEN}/cpp ${LCM_FILES}
  COMMAND ${LCM_GEN} --lazy -p --ppath ${PY_GEN} --package-prefix exemplar_lcm ${LCM_FILES}
  DEPENDS ${LCM_FILES}
  COMMENT "lcm-gen (venv, 1.5.3): C, C++ and Python for lcmtypes/*.lcm")
add_custom_target(exemplar_lcmtypes_gen ALL DEPENDS ${OUTPUTS})

add_library(exemplar_lcmtypes_c STATIC ${C_SOURCES})
add_dependencies(exemplar_lcmtypes_c exemplar_lcmtypes_gen)
# The wheel's headers first, so Debian's /usr/include/lcm can never be picked up.
target_include_directories(exemplar_lcmtypes_c BEFORE PUBLIC ${GEN}/c ${LCM_INCLUDE})
target_link_libraries(exemplar_lcmtypes_c PUBLIC lcm)
set_target_properties(exemplar_lcmtypes_c PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(exemplar_lcmtypes_cpp INTERFACE)
add_dependencies(exemplar_lcmtypes_cpp exemplar_lcmtypes_gen)
target_include_directories(exemplar_lcmtypes_cpp BEFORE INTERFACE ${GEN}/cpp ${LCM_INCLUDE})
target_link_libraries(exemplar_lcmtypes_cpp INTERFACE lcm)

# The firmware's codes for Python: fw_codes.h (states, fault bits, plan reasons,
# refusals, command ids, modes, upload statuses; the numbers these messages
# carry) -> python/exemplar/formats/fw_codes.py by tools/codegen/gen_fw_codes.py,
# so no Python module or test holds a copy of them. Generated into the source
# tree like exemplar_lcm above (gitignored), for the same reason.
set(FW_CODES_H ${CMAKE_SOURCE_DIR}/firmware/core/include/exemplar_fw/fw_codes.h)
set(FW_CODES_GEN ${CMAKE_SOURCE_DIR}/tools/codegen/gen_fw_codes.py)
set(FW_CODES_PY ${PY_GEN}/exemplar/formats/fw_codes.py)
add_custom_command(
  OUTPUT ${FW_CODES_PY}
  COMMAND ${EXEMPLAR_VENV}/bin/python ${FW_CODES_GEN} ${FW_CODES_H} ${FW_CODES_PY}
  DEPENDS ${FW_CODES_H} ${FW_CODES_GEN}
  COMMENT "gen_fw_codes.py: fw_codes.h -> python/exemplar/formats/fw_codes.py")
add_custom_target(exemplar_fw_codes_py ALL DEPENDS ${FW_CODES_PY})

