// The list of harnesses this build has; which parts exist follows the build options.
#include <cstring>

#include "harnesses.h"

namespace fdvr::fuzz {

const std::vector<Harness>& all_harnesses() {
  static const std::vector<Harness> list = {
#if FOCUSDVR_FUZZ_HAVE_NIFTI
      {"nifti", nifti},
      {"nifti_gz", nifti_gz},
#endif
#if FOCUSDVR_FUZZ_HAVE_DICOM
      {"dicom_series", dicom_series},
#endif
      {"scene", scene},
      {"scene_overrides", scene_overrides},
#if FOCUSDVR_FUZZ_HAVE_KIOSK
      {"kiosk_config", kiosk_config},
#endif
#if FOCUSDVR_FUZZ_HAVE_STUDY
      {"study_file", study_file},
#endif
#if FOCUSDVR_FUZZ_HAVE_INPUT
      {"bindings", bindings},
      {"report_descriptor", report_descriptor},
      {"generic_hid", generic_hid},
      {"spacemouse", spacemouse},
      {"shuttle", shuttle},
      {"evdev", evdev},
      {"gpio", gpio},
      {"hid_recording", hid_recording},
      {"evemu_recording", evemu_recording},
      {"gpio_recording", gpio_recording},
#endif
  };
  return list;
}

const Harness* find_harness(const std::string& name) {
  for (const Harness& h : all_harnesses())
    if (name == h.name) return &h;
  return nullptr;
}

}  // namespace fdvr::fuzz
