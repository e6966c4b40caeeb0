# One helper per target kind. Warnings, include roots and the C++ standard are set here once.
#
#   ralc_add_core_library(NAME SOURCES ... [DEPS ...])   pure C++ algorithm library (no Fast DDS)
#   ralc_add_library(NAME SOURCES ... [DEPS ...])        adapter / runtime library (may use Fast DDS)
#   ralc_add_executable(NAME SOURCES ... [DEPS ...])     executable, lands in build/bin
#   ralc_add_test(NAME SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s] [ENV ...])
#                                                        GoogleTest executable registered with ctest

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
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS;ENV" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  _ralc_common_settings(${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(labels ${ARG_LABELS})
  if(NOT labels)
    set(labels unit)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "RALC_SOURCE_DIR=${CMAKE_SOURCE_DIR};RALC_BIN_DIR=${CMAKE_BINARY_DIR}/bin;${ARG_ENV}")
endfunction()
