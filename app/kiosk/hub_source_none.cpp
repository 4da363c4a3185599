// A build without the input hub (FOCUSDVR_INPUT off): no hardware controls; --replay is refused with the reason.
#include "control_source.h"
#include "platform/error.h"

namespace fdvr {

std::unique_ptr<ControlSource> make_hub_source(const HubSourceOptions& options) {
  if (!options.replay_paths.empty()) throw InputError("--replay needs the input hub (this build has FOCUSDVR_INPUT off)");
  return nullptr;
}

}  // namespace fdvr
