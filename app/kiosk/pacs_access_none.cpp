// A build without DICOM networking: the browser has no PACS panel.
#include "pacs_access.h"

namespace fdvr {

PacsAccess make_pacs_access(const IntakeConfig&, bool) { return {}; }

}  // namespace fdvr
