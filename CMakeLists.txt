cmake_minimum_required(VERSION 3.22)
project(ralc VERSION 0.1.0 LANGUAGES CXX)

# ralc: region-based SLAM-aware exploration with active loop closure (R-ALC).
# Layout: idl/ (topic types), components/<name>/{core,node} (algorithm libraries and DDS adapters),
# sim_bridge/, tests/ (cross-component and multi-process tests), deploy/ (profiles, configs, stacks).

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Every executable lands in build/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(RALC_BUILD_TESTS "Build the test suite" ON)
option(RALC_WERROR "Treat warnings as errors in project code" OFF)
# libFuzzer targets only (clang; scripts/fuzz; tests/fuzz/CMakeLists.txt): every library is compiled with
# the fuzzer's coverage, ASan and UBSan.
option(RALC_FUZZ "Build the libFuzzer targets (clang; see scripts/fuzz)" OFF)
if(RALC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RALC_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14); scripts/fuzz sets it up")
  endif()
  # EIGEN_MALLOC_ALREADY_ALIGNED: as in scripts/sanitize.sh, Eigen under ASan must free what the
  # uninstrumented Ceres allocated the way Ceres did.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(RalcHelpers)

find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(tinyxml2 REQUIRED)  # ralc security profile edits XML profiles (Fast DDS depends on it too)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Version and build information for `ralc version`.
set(RALC_GIT_COMMIT "unknown")
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _commit
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _commit)
    set(RALC_GIT_COMMIT ${_commit})
  endif()
endif()

if(RALC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(idl)
add_subdirectory(components)
add_subdirectory(sim_bridge)
add_subdirectory(components/container)  # links node libraries of components/ and sim_bridge/
if(RALC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(tests/fuzz)  # the fuzzers with RALC_FUZZ, their corpus replays with the tests

# `cmake --install build --prefix /opt/ralc`: executables in bin/, profiles, configs, stacks and floor
# plans in share/ralc/ (the runtime looks there, beside the binaries, before the source tree).
install(DIRECTORY ${CMAKE_BINARY_DIR}/bin/ DESTINATION bin USE_SOURCE_PERMISSIONS
  PATTERN "tests" EXCLUDE)
install(DIRECTORY deploy/profiles deploy/config deploy/stacks DESTINATION share/ralc)
# systemd unit templates for the robot side, with the install prefix (the one `--prefix` gives at install
# time) written into them.
foreach(unit ralc@.service ralc-stack@.service)
  install(CODE "
    set(PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
    set(unit_out \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/share/ralc/systemd/${unit}\")
    message(STATUS \"Installing: \${unit_out}\")
    configure_file(\"${CMAKE_SOURCE_DIR}/deploy/systemd/${unit}.in\" \"\${unit_out}\" @ONLY)")
endforeach()
install(FILES deploy/systemd/README DESTINATION share/ralc/systemd)
install(FILES sim_bridge/plans/home.yaml sim_bridge/plans/home.pgm sim_bridge/plans/office.yaml
  sim_bridge/plans/office.pgm sim_bridge/plans/two_rooms.yaml sim_bridge/plans/two_rooms.pgm
  DESTINATION share/ralc/plans)
