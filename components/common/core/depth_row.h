#pragma once

// One row of a depth camera as the cores take it (sensing's submaps, the navigator's guards, the VIO's
// scan matching): ray i at angle_min_rad + i * angle_increment_rad in the sensor frame, ranges in metres;
// +inf: no return within range_max_m, NaN: no valid reading. Filled from sensors/depth by
// dds::ToDepthRow (validated there), or from the simulator in tests.

#include <vector>

#include "components/common/core/clock.h"

namespace ralc::common {

struct DepthRow {
  TimeNs stamp_ns = 0;
  double angle_min_rad = 0;
  double angle_increment_rad = 0;
  double range_min_m = 0;
  double range_max_m = 0;
  std::vector<float> ranges;
};

}  // namespace ralc::common
