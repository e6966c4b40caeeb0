# components/checkpointer: per-region checkpoints and exploration recovery (issue #8; paper, "Exploration
# Recovery"; docs/checkpoints.md).
find_package(Protobuf 3.21 REQUIRED)
find_package(ZLIB REQUIRED)

# The format: checkpoint.proto, generated into the build tree as components/checkpointer/proto/*.pb.h.
add_library(ralc_checkpoint_proto STATIC proto/checkpoint.proto)
# (protoc names it proto/checkpoint.pb.h, relative to this directory: both include roots are needed.)
protobuf_generate(TARGET ralc_checkpoint_proto LANGUAGE cpp PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(ralc_checkpoint_proto PUBLIC ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ralc_checkpoint_proto PUBLIC protobuf::libprotobuf)

ralc_add_core_library(ralc_checkpointer_core
  SOURCES core/checkpoint_file.cc core/grid_codec.cc
  DEPS ralc_checkpoint_proto ralc_grid_core ZLIB::ZLIB nlohmann_json::nlohmann_json)

if(RALC_BUILD_TESTS)
  ralc_add_test(checkpointer_core_test
    SOURCES test/checkpoint_file_test.cc
    DEPS ralc_checkpointer_core)
endif()
