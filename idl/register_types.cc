#include <mutex>

#include "idl/ralc_msgs.h"
#include "msgs_commonTypeObject.h"
#include "msgs_explorationTypeObject.h"
#include "msgs_mapTypeObject.h"
#include "msgs_sensorsTypeObject.h"
#include "msgs_slamTypeObject.h"
#include "msgs_systemTypeObject.h"

namespace ralc_msgs {

void register_all_type_objects() {
  static std::once_flag once;
  std::call_once(once, [] {
    registermsgs_commonTypes();
    registermsgs_sensorsTypes();
    registermsgs_slamTypes();
    registermsgs_mapTypes();
    registermsgs_explorationTypes();
    registermsgs_systemTypes();
  });
}

}  // namespace ralc_msgs
