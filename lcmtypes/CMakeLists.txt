# lcmtypes/: the messages every part shares, generated at build time by the
# .venv's lcm-gen 1.5.3 (never Debian's LCM in /usr, never committed):
#   exemplar_lcmtypes_c    C structs + (de)serialisers, linked with the wheel's liblcm
#   exemplar_lcmtypes_cpp  header-only C++ classes
#   build/lcmtypes/python  Python: `from exemplar_lcm.exemplar import joint_state_t`
#                          (tools/bootstrap.sh puts it on the venv path)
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
set(C_SOURCES)
set(OUTPUTS)
foreach(f ${LCM_FILES})
  get_filename_component(name ${f} NAME_WE)
  list(APPEND C_SOURCES ${GEN}/c/exemplar_${name}.c)
  list(APPEND OUTPUTS ${GEN}/c/exemplar_${name}.c ${GEN}/c/exemplar_${name}.h
       ${GEN}/cpp/exemplar/${name}.hpp ${GEN}/python/exemplar_lcm/exemplar/${name}.py)
endforeach()
add_custom_command(
  OUTPUT ${OUTPUTS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN}/c ${GEN}/cpp ${GEN}/python
  COMMAND ${LCM_GEN} --lazy -c --c-cpath ${GEN}/c --c-hpath ${GEN}/c ${LCM_FILES}
  COMMAND ${LCM_GEN} --lazy -x --cpp-hpath ${GEN}/cpp ${LCM_FILES}
  COMMAND ${LCM_GEN} --lazy -p --ppath ${GEN}/python --package-prefix exemplar_lcm ${LCM_FILES}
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
