#pragma once

// The mapper process: mapping/submap and slam/pose_graph in, mapping/global_map out (at most once per
// publish_period_s, and only when something changed); the map is exported as map_server files when the
// process ends (export_stem).

#include <memory>
#include <string>

#include "components/common/runtime/node_context.h"
#include "components/mapper/core/global_map.h"

namespace ralc::mapper {

struct MapperNodeOptions {
  MapperOptions map;
  double publish_period_s = 1.0;
  std::string export_stem;  // <stem>.pgm + <stem>.yaml when the process ends ("": not written)

  static const common::config::Schema<MapperNodeOptions>& Schema();
};

class MapperNode : public runtime::Node {
 public:
  MapperNode(runtime::NodeContext& ctx, const MapperNodeOptions& options);
  ~MapperNode() override;

 private:
  void OnTimer();

  runtime::NodeContext& ctx_;
  MapperNodeOptions options_;
  GlobalMap map_;
  std::uint64_t seq_ = 0, renders_ = 0, submaps_in_ = 0, graphs_in_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::OccupancyGrid>> map_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Submap>> submap_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
};

}  // namespace ralc::mapper
