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
