#include "components/common/dds/sensor_conversion.h"

#include <cmath>

namespace ralc::dds {

std::optional<common::DepthRow> ToDepthRow(const ralc_msgs::DepthScan& m) {
  common::DepthRow row;
  row.stamp_ns = m.header().stamp_ns();
  row.angle_min_rad = m.angle_min_rad();
  row.angle_increment_rad = m.angle_increment_rad();
  row.range_min_m = m.range_min_m();
  row.range_max_m = m.range_max_m();
  if (!std::isfinite(row.angle_min_rad) || !std::isfinite(row.angle_increment_rad) || m.ranges().size() > 100000) {
    return std::nullopt;
  }
  row.ranges = m.ranges();
  return row;
}

ralc_msgs::DepthScan FromDepthRow(const common::DepthRow& row, const std::string& frame_id) {
  ralc_msgs::DepthScan m;
  m.header().stamp_ns(row.stamp_ns);
  m.header().frame_id(frame_id);
  m.angle_min_rad(static_cast<float>(row.angle_min_rad));
  m.angle_increment_rad(static_cast<float>(row.angle_increment_rad));
  m.range_min_m(static_cast<float>(row.range_min_m));
  m.range_max_m(static_cast<float>(row.range_max_m));
  m.ranges(row.ranges);
  return m;
}

}  // namespace ralc::dds
