// A build without DICOM networking: the browser has no PACS panel.
#include "pacs_access.h"

#include "platform/error.h"

namespace fdvr {

PacsAccess make_pacs_access(const IntakeConfig&, bool) { return {}; }

std::shared_ptr<void> start_storage_scp(const IntakeConfig&) {
  throw InputError("dicom.listen: this build has no DICOM networking (FOCUSDVR_DICOM off or DCMTK missing)");
}

}  // namespace fdvr
