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

# A component's side: answers snapshot requests with its section (pose_graph, mapper, region_manager,
# explorer link it).
ralc_add_library(ralc_snapshot_responder
  SOURCES node/snapshot_responder.cc
  DEPS ralc_runtime ralc_idl ralc_checkpoint_proto)

ralc_add_library(ralc_checkpointer_node
  SOURCES node/checkpointer_node.cc
  DEPS ralc_checkpointer_core ralc_snapshot_responder ralc_runtime ralc_idl)
target_compile_definitions(ralc_checkpointer_node PRIVATE RALC_VERSION="${PROJECT_VERSION}"
  RALC_GIT_COMMIT="${RALC_GIT_COMMIT}")
ralc_add_executable(ralc_checkpointer SOURCES checkpointer_main.cc DEPS ralc_checkpointer_node)
