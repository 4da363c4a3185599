// A build without the study store (no SQLite or DCMTK): a configured store is refused with the reason.
#include "browser_catalog.h"
#include "platform/error.h"

namespace fdvr {

std::unique_ptr<StudyCatalog> open_store_catalog(const StoreCatalogOptions& o) {
  throw InputError("store.folder = " + o.root + ": this build has no study store (install libsqlite3-dev libdcmtk-dev)");
}

}  // namespace fdvr
