#pragma once

// Sensor messages into the cores' types, validated once for every subscriber.

#include <optional>
#include <string>

#include "components/common/core/depth_row.h"
#include "idl/ralc_msgs.h"

namespace ralc::dds {

// The row of a sensors/depth message; nullopt when its angles are not finite or it holds more than
// 100,000 rays (bad data, rejected rather than processed).
std::optional<common::DepthRow> ToDepthRow(const ralc_msgs::DepthScan& m);

// The message of a row (header: its stamp and `frame_id`).
ralc_msgs::DepthScan FromDepthRow(const common::DepthRow& row, const std::string& frame_id);

}  // namespace ralc::dds
