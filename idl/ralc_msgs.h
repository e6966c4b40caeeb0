// Umbrella header for every ralc topic type and its Fast DDS TopicDataType (node layer only: cores never
// include this).
#pragma once

#include "msgs_checkpoint.h"
#include "msgs_checkpointPubSubTypes.h"
#include "msgs_common.h"
#include "msgs_commonPubSubTypes.h"
#include "msgs_exploration.h"
#include "msgs_explorationPubSubTypes.h"
#include "msgs_map.h"
#include "msgs_mapPubSubTypes.h"
#include "msgs_sensors.h"
#include "msgs_sensorsPubSubTypes.h"
#include "msgs_slam.h"
#include "msgs_slamPubSubTypes.h"
#include "msgs_system.h"
#include "msgs_systemPubSubTypes.h"
