#pragma once

// ComponentStatus enums <-> domain enums: the one place they are converted.

#include "components/common/core/status.h"
#include "idl/ralc_msgs.h"

namespace ralc::dds {

ralc_msgs::ComponentState ToMsg(common::ComponentState state);
ralc_msgs::Severity ToMsg(common::Severity severity);
common::ComponentState FromMsg(ralc_msgs::ComponentState state);
common::Severity FromMsg(ralc_msgs::Severity severity);

}  // namespace ralc::dds
