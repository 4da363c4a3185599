// A build without the study library (FOCUSDVR_STUDY off): --study is refused with the reason.
#include "platform/error.h"
#include "study_kiosk_mode.h"

namespace fdvr {

std::unique_ptr<KioskMode> make_study_mode(const StudyLaunch&) {
  throw InputError("--study needs the study library (this build has FOCUSDVR_STUDY off)");
}

}  // namespace fdvr
