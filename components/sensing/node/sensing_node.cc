#include "components/sensing/node/sensing_node.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "components/common/core/topics.h"
#include "components/common/dds/sensor_conversion.h"

namespace ralc::sensing {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<SensingNodeOptions>& SensingNodeOptions::Schema() {
  static const auto schema =
      common::config::Schema<SensingNodeOptions>()
          .Nested("submaps", &SensingNodeOptions::submaps, SensingOptions::Schema(), "submap construction")
          .Field("publish_period_s", &SensingNodeOptions::publish_period_s,
                 "the submap being built is published at most this often", Range<double>{0.05, 60.0})
          .Field("report_json", &SensingNodeOptions::report_json,
                 "write the submap and scan counts here when the process ends (docs/evaluation.md)");
  return schema;
}

namespace {

// A restarted sensing (docs/faults.md) numbers its submaps out of the earlier runs' way: the mapper
// replaces a submap whose id it has.
SensingOptions ForRestart(SensingOptions o, int restarts) {
  if (restarts > 0) o.first_submap_id = std::max<std::int64_t>(o.first_submap_id, std::int64_t{restarts} << 32);
  return o;
}

}  // namespace

SensingNode::SensingNode(runtime::NodeContext& ctx, const SensingNodeOptions& options)
    : ctx_(ctx), options_(options), builder_(ForRestart(options.submaps, ctx.restarts())) {
  if (ctx_.restarts() > 0) {
    ctx_.log().info("restart {}: submaps from id {}", ctx_.restarts(), std::int64_t{ctx_.restarts()} << 32);
  }
  submap_pub_ = ctx_.Advertise<ralc_msgs::Submap>(topics::kSubmap);
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry, [this](const ralc_msgs::Odometry& m) {
    const auto& p = m.pose().pose();
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.yaw())) return;
    builder_.AddOdometry(m.header().stamp_ns(), pose_graph::Pose2{p.x(), p.y(), p.yaw()});
    Publish(false);
  });
  keyframe_sub_ = ctx_.Subscribe<ralc_msgs::Keyframe>(topics::kKeyframe, [this](const ralc_msgs::Keyframe& m) {
    const auto& p = m.T_odom_base();
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.yaw())) return;
    builder_.AddKeyframe(m.keyframe_id(), m.header().stamp_ns(), pose_graph::Pose2{p.x(), p.y(), p.yaw()});
    Publish(true);
  });
  depth_sub_ = ctx_.Subscribe<ralc_msgs::DepthScan>(topics::kDepth, [this](const ralc_msgs::DepthScan& m) {
    if (auto s = dds::ToDepthRow(m)) builder_.AddScan(std::move(*s));
  });

  ctx_.AddTimer(options_.publish_period_s, [this] { Publish(true); });
}

SensingNode::~SensingNode() {
  const SensingStats& s = builder_.stats();
  ctx_.log().info("{} submaps from {} scans ({} rays), {} scans dropped; {} submap messages", s.submaps,
                  s.scans_inserted, s.rays, s.scans_dropped, published_);
  if (!options_.report_json.empty()) {
    const nlohmann::json report = {{"submaps", s.submaps},
                                   {"scans", s.scans_inserted},
                                   {"rays", s.rays},
                                   {"scans_dropped", s.scans_dropped},
                                   {"submap_messages", published_}};
    std::ofstream out(options_.report_json);
    out << report.dump(1) << "\n";
    if (!out) ctx_.log().warn("cannot write {}", options_.report_json);
  }
}

void SensingNode::Publish(bool active_too) {
  // Insertion happens on every call; publishing the active submap only on keyframes and the timer (it
  // is large); finished submaps always go out.
  for (const SubmapData& d : builder_.Flush(active_too)) {
    ralc_msgs::Submap m;
    m.header().stamp_ns(d.stamp_ns);
    m.header().frame_id("keyframe");
    m.header().seq(seq_++);
    m.submap_id(d.submap_id);
    m.keyframe_id(d.keyframe_id);
    auto& g = m.grid();
    g.header().stamp_ns(d.stamp_ns);
    g.header().frame_id("keyframe");
    g.resolution_m(static_cast<float>(d.grid.resolution_m));
    g.width(static_cast<std::uint32_t>(d.grid.width));
    g.height(static_cast<std::uint32_t>(d.grid.height));
    g.origin().x(d.grid.origin_x);
    g.origin().y(d.grid.origin_y);
    g.origin().yaw(0.0);
    g.data(d.grid.data);
    submap_pub_->Write(m);
    ++published_;
  }
}

}  // namespace ralc::sensing
