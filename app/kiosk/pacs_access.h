// The browser's PACS panel through platform/dicomnet: C-FIND of studies (date range, modality) and C-GET of a
// study straight into the store (its series then show in the list as "receiving n", then "ready"). Empty
// functions when no PACS is configured ([pacs] ae_title) or this build has no DICOM networking.
#pragma once

#include <memory>

#include "browser_mode.h"
#include "kiosk_config.h"

namespace fdvr {

PacsAccess make_pacs_access(const IntakeConfig& intake, bool show_patient);

// The storage SCP of `intake` (dicom.listen) running into the study store until the handle is released.
// InputError when this build has no DICOM networking.
std::shared_ptr<void> start_storage_scp(const IntakeConfig& intake);

}  // namespace fdvr
