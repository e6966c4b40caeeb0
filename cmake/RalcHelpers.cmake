# One helper per target kind. Warnings, include roots and the C++ standard are set here once.
#
#   ralc_add_core_library(NAME SOURCES ... [DEPS ...])   pure C++ algorithm library (no Fast DDS)
#   ralc_add_library(NAME SOURCES ... [DEPS ...])        adapter / runtime library (may use Fast DDS)
#   ralc_add_executable(NAME SOURCES ... [DEPS ...])     executable, lands in build/bin
#   ralc_add_test(NAME SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s] [DOMAIN id] [ENV ...])
#                                                        GoogleTest executable registered with ctest.
#                                                        DOMAIN gives the test its own DDS domain ids
#                                                        (id .. id+4, or DOMAIN_COUNT of them, as
#                                                        $RALC_TEST_DOMAIN), so tests
#                                                        running in parallel never cross-talk.

set(RALC_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wnull-dereference)

function(_ralc_common_settings target)
  target_compile_options(${target} PRIVATE ${RALC_WARNING_FLAGS})
  if(RALC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  target_compile_features(${target} PUBLIC cxx_std_17)
endfunction()

function(ralc_add_core_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  _ralc_common_settings(${name})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  # A core library must not see Fast DDS or the generated IDL types.
  foreach(dep ${ARG_DEPS})
    if(dep MATCHES "^(fastrtps|fastcdr|ralc_idl)$")
      message(FATAL_ERROR "core library ${name} must not depend on ${dep}")
    endif()
  endforeach()
  set_target_properties(${name} PROPERTIES RALC_KIND core)
endfunction()

function(ralc_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  _ralc_common_settings(${name})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

function(ralc_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  _ralc_common_settings(${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
endfunction()

function(ralc_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT;DOMAIN;DOMAIN_COUNT" "SOURCES;DEPS;LABELS;ENV" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  _ralc_common_settings(${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  # Slow builds (sanitizers) stretch every timeout: -DRALC_TEST_TIMEOUT_SCALE=4.
  if(RALC_TEST_TIMEOUT_SCALE)
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${RALC_TEST_TIMEOUT_SCALE}")
    list(APPEND ARG_ENV "RALC_TEST_TIMEOUT_SCALE=${RALC_TEST_TIMEOUT_SCALE}")
  endif()
  set(labels ${ARG_LABELS})
  if(NOT labels)
    set(labels unit)
  endif()
  set(env "RALC_SOURCE_DIR=${CMAKE_SOURCE_DIR}" "RALC_BIN_DIR=${CMAKE_BINARY_DIR}/bin" ${ARG_ENV})
  if(DEFINED ARG_DOMAIN)
    if(NOT ARG_DOMAIN_COUNT)
      set(ARG_DOMAIN_COUNT 5)
    endif()
    _ralc_claim_domain(${name} ${ARG_DOMAIN} ${ARG_DOMAIN_COUNT})
    list(APPEND env "RALC_TEST_DOMAIN=${ARG_DOMAIN}" "RALC_DOMAIN_ID=${ARG_DOMAIN}")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${ARG_TIMEOUT} ENVIRONMENT "${env}")
endfunction()

# Each test owns five consecutive domain ids (DOMAIN_COUNT: fewer); two tests claiming overlapping ranges
# is a configure error.
function(_ralc_claim_domain test first count)
  if(first LESS 1 OR first GREATER 228)
    message(FATAL_ERROR "test ${test}: DOMAIN ${first} outside 1..228")
  endif()
  get_property(claimed GLOBAL PROPERTY RALC_TEST_DOMAINS)
  math(EXPR last "${first} + ${count} - 1")
  foreach(id RANGE ${first} ${last})
    list(FIND claimed ${id} found)
    if(NOT found EQUAL -1)
      message(FATAL_ERROR "test ${test}: DDS domain ${id} is already used by another test")
    endif()
    set_property(GLOBAL APPEND PROPERTY RALC_TEST_DOMAINS ${id})
  endforeach()
endfunction()
