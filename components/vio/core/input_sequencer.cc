#include "components/vio/core/input_sequencer.h"

#include <algorithm>
#include <limits>

namespace ralc::vio {

void InputSequencer::Saw(Stream& s, TimeNs t) {
  s.seen = true;
  s.latest = std::max(s.latest, t);
  newest_ = std::max(newest_, t);
  if (first_ < 0) first_ = t;
}

void InputSequencer::Add(const GyroSample& s) {
  Saw(gyro_s_, s.stamp_ns);
  gyro_.push_back(s);
}

void InputSequencer::Add(const WheelSample& s) {
  Saw(wheel_s_, s.stamp_ns);
  wheels_.push_back(s);
}

void InputSequencer::Add(FeatureFrame f) {
  Saw(frame_s_, f.stamp_ns);
  frames_.push_back(std::move(f));
}

void InputSequencer::Release(VioEstimator& vio, const std::function<void(const OdometryEstimate&)>& on_odometry) {
  // The release time: the oldest "latest" among live streams. A stream is live when it delivered within
  // max_wait of the newest input; one never seen holds the others only during the first max_wait.
  TimeNs release = std::numeric_limits<TimeNs>::max();
  for (const Stream* s : {&gyro_s_, &wheel_s_, &frame_s_}) {
    if (s->seen) {
      if (s->latest + max_wait_ns_ >= newest_) release = std::min(release, s->latest);
    } else if (first_ >= 0 && newest_ - first_ < max_wait_ns_) {
      release = std::min(release, first_ - 1);
    }
  }
  if (release == std::numeric_limits<TimeNs>::max()) release = newest_;
  // Sort the three queues' heads by stamp (each queue is in arrival order, which per topic is time order).
  for (;;) {
    const TimeNs tg = gyro_.empty() ? std::numeric_limits<TimeNs>::max() : gyro_.front().stamp_ns;
    const TimeNs tf = frames_.empty() ? std::numeric_limits<TimeNs>::max() : frames_.front().stamp_ns;
    const TimeNs tw = wheels_.empty() ? std::numeric_limits<TimeNs>::max() : wheels_.front().stamp_ns;
    const TimeNs t = std::min({tg, tf, tw});
    if (t == std::numeric_limits<TimeNs>::max() || t > release) break;
    if (tg == t) {
      vio.AddGyro(gyro_.front());
      gyro_.pop_front();
    } else if (tf == t) {
      vio.AddFeatures(std::move(frames_.front()));
      frames_.pop_front();
    } else {
      const auto odom = vio.AddWheels(wheels_.front());
      wheels_.pop_front();
      if (odom) on_odometry(*odom);
    }
  }
}

}  // namespace ralc::vio
