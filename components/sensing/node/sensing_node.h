#pragma once

// The sensing process: sensors/depth, slam/odometry and slam/keyframe in, mapping/submap out (the submap
// being built after each keyframe, and every finished one once more, marked final by its seq order: a
// newer message with the same submap_id replaces the older).

#include <memory>
#include <string>

#include "components/common/runtime/node_context.h"
#include "components/sensing/core/submap_builder.h"

namespace ralc::sensing {

struct SensingNodeOptions {
  SensingOptions submaps;
  double publish_period_s = 1.0;  // the submap being built, at most this often (sim time)
  std::string report_json;        // submap and scan counts, when the process ends ("": not written)

  static const common::config::Schema<SensingNodeOptions>& Schema();
};

class SensingNode : public runtime::Node {
 public:
  SensingNode(runtime::NodeContext& ctx, const SensingNodeOptions& options);
  ~SensingNode() override;

 private:
  void Publish(bool active_too);

  runtime::NodeContext& ctx_;
  SensingNodeOptions options_;
  SubmapBuilder builder_;
  std::uint64_t seq_ = 0, published_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::Submap>> submap_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::DepthScan>> depth_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Keyframe>> keyframe_sub_;
};

}  // namespace ralc::sensing
