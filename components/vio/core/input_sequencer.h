#pragma once

// Puts the three input streams of the estimator (gyro, wheels, camera frames), which arrive on separate
// topics in no particular order between them, back into time order. An input is released once every live
// stream has delivered something at least as new, so the estimator's result does not depend on delivery
// order (lockstep runs stay reproducible). A stream that lags the newest input by more than max_wait (a
// camera switched off, a stalled driver) stops holding the others back until it delivers again.

#include <deque>
#include <functional>

#include "components/vio/core/estimator.h"

namespace ralc::vio {

class InputSequencer {
 public:
  explicit InputSequencer(TimeNs max_wait_ns = 500'000'000) : max_wait_ns_(max_wait_ns) {}

  void Add(const GyroSample& s);
  void Add(const WheelSample& s);
  void Add(FeatureFrame f);

  // Feeds every releasable input to `vio` in stamp order (at equal stamps: gyro, then frames, then
  // wheels); calls on_odometry for every odometry the estimator returns.
  void Release(VioEstimator& vio, const std::function<void(const OdometryEstimate&)>& on_odometry);

  std::size_t pending() const { return gyro_.size() + wheels_.size() + frames_.size(); }

 private:
  struct Stream {
    bool seen = false;
    TimeNs latest = 0;
  };
  void Saw(Stream& s, TimeNs t);

  TimeNs max_wait_ns_;
  Stream gyro_s_, wheel_s_, frame_s_;
  TimeNs newest_ = 0;
  TimeNs first_ = -1;
  std::deque<GyroSample> gyro_;
  std::deque<WheelSample> wheels_;
  std::deque<FeatureFrame> frames_;
};

}  // namespace ralc::vio
