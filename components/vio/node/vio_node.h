#pragma once

// The vio process: sensors/imu, sensors/wheel_ticks and sensors/features in, slam/odometry (each wheel
// sample) and slam/keyframe out. The inputs are put back into time order (InputSequencer) before the
// estimator sees them, so a lockstep run gives the same odometry whatever the delivery order.

#include <cstdio>
#include <memory>
#include <string>

#include "components/common/runtime/node_context.h"
#include "components/vio/core/estimator.h"
#include "components/vio/core/input_sequencer.h"

namespace ralc::vio {

struct VioNodeOptions {
  VioOptions estimator;
  double max_input_wait_s = 0.5;  // a silent stream stops holding the others back after this long
  std::string odometry_csv;       // every odometry estimate to this file ("": not recorded)

  static const common::config::Schema<VioNodeOptions>& Schema();
};

class VioNode : public runtime::Node {
 public:
  VioNode(runtime::NodeContext& ctx, const VioNodeOptions& options);
  ~VioNode() override;

 private:
  void Release();
  void PublishOdometry(const OdometryEstimate& o);
  void PublishKeyframe(const KeyframeData& k);

  runtime::NodeContext& ctx_;
  VioNodeOptions options_;
  VioEstimator vio_;
  InputSequencer sequencer_;
  std::FILE* csv_ = nullptr;
  std::uint64_t odom_seq_ = 0, keyframe_seq_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::Odometry>> odom_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::Keyframe>> keyframe_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Imu>> imu_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::WheelTicks>> wheel_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::FeatureFrame>> features_sub_;
};

}  // namespace ralc::vio
