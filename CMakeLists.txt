# Top-level build: every part of Exemplar, binaries into build/bin.
cmake_minimum_required(VERSION 3.20)
project(exemplar VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# AddressSanitizer + UndefinedBehaviorSanitizer on every C and C++ target of
# this build (make test-sanitize configures build-sanitize/ with it; docs/hardening.md,
# "Sanitizers"). UB traps (an illegal instruction at the check, which ASan reports
# with its stack into the run's report folder): GCC's separate UBSan runtime ignores
# log_path beside ASan's and only prints to stderr, where a test may drop it.
# No vptr check: GCC 12 instruments the call through a pointer to member function
# in LCM's C++ header wrongly (a report, or a crash, on correct code; clang's is clean).
option(EXEMPLAR_SANITIZE "Build every C and C++ part with -fsanitize=address,undefined" OFF)
if(EXEMPLAR_SANITIZE)
  set(EXEMPLAR_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize=vptr -fsanitize-undefined-trap-on-error
      -fno-omit-frame-pointer)
  add_compile_options(${EXEMPLAR_SANITIZE_FLAGS})
  add_link_options(${EXEMPLAR_SANITIZE_FLAGS})
endif()

# The project .venv (tools/bootstrap.sh); its python draws the plots.
set(EXEMPLAR_VENV ${CMAKE_SOURCE_DIR}/.venv CACHE PATH "Project Python venv")

add_subdirectory(lcmtypes)
add_subdirectory(lcm_filter)
add_subdirectory(can)
add_subdirectory(firmware)
# C++ libraries, bottom up: common <- robot <- planner; the simulator links common only.
add_subdirectory(common)
add_subdirectory(robot)
add_subdirectory(planner)
enable_testing()
add_subdirectory(tests/common)
add_subdirectory(tests/robot)
add_subdirectory(tests/planner)
add_subdirectory(sim)
# libFuzzer harnesses (fuzz/README.md): clang only, in a build folder of their
# own (`make fuzz` configures build-fuzz/ with CC=clang CXX=clang++).
option(EXEMPLAR_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang)" OFF)
if(EXEMPLAR_FUZZ)
  add_subdirectory(fuzz)
endif()

# The sanitized build compiles its C++ targets as unity builds (make test-sanitize,
# SAN_UNITY=OFF: file by file): their files share the heavy headers (JSON, CLI11,
# GoogleTest, ODE), and ASan's -O1 build of them is make test-all's longest step
# (measured in docs/hardening.md, "Sanitizers"). The C targets stay file by file:
# their feature-test macros (_GNU_SOURCE) are per file.
option(EXEMPLAR_SANITIZE_UNITY "With EXEMPLAR_SANITIZE: C++ targets as unity builds" OFF)
if(EXEMPLAR_SANITIZE AND EXEMPLAR_SANITIZE_UNITY)
  foreach(dir common robot planner sim tests/common tests/robot tests/planner tests/sim)
    get_property(dir_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t IN LISTS dir_targets)
      get_target_property(type ${t} TYPE)
      if(type MATCHES "LIBRARY|EXECUTABLE")
        set_target_properties(${t} PROPERTIES UNITY_BUILD ON)
      endif()
    endforeach()
  endforeach()
endif()
