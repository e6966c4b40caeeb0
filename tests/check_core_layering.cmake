# Fails when a file under components/*/core or sim_bridge/core includes Fast DDS, Fast CDR or generated
# IDL headers. Run: cmake -DROOT=<source dir> -P check_core_layering.cmake
file(GLOB_RECURSE files
  ${ROOT}/components/*/core/*.h ${ROOT}/components/*/core/*.cc
  ${ROOT}/sim_bridge/core/*.h ${ROOT}/sim_bridge/core/*.cc)
list(LENGTH files n)
if(n EQUAL 0)
  message(FATAL_ERROR "no core files found under ${ROOT}: wrong ROOT?")
endif()
set(bad "")
foreach(f ${files})
  file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    if(line MATCHES "(fastdds|fastrtps|fastcdr)/" OR line MATCHES "PubSubTypes\\.h" OR line MATCHES "idl/"
       OR line MATCHES "msgs_[a-z]+\\.h" OR line MATCHES "components/[a-z_]+/(dds|node|runtime)/")
      list(APPEND bad "${f}: ${line}")
    endif()
  endforeach()
endforeach()
if(bad)
  string(REPLACE ";" "\n  " bad "${bad}")
  message(FATAL_ERROR "core files must not include middleware or node headers:\n  ${bad}")
endif()
message(STATUS "core layering: ${n} core files checked, none includes Fast DDS or generated types")
