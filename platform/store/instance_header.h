// Reading the index facts of one DICOM instance (platform/store/study_store.h's InstanceMeta) with DCMTK's
// dcmdata: from a dataset the storage SCP received, or from a file (import, index rebuild). Only the header is
// parsed: values longer than a few KiB (pixel data) are not loaded.
#pragma once

#include <string>

#include "platform/store/study_store.h"

class DcmDataset;

namespace fdvr::store {

// From a received dataset; transfer_syntax is the negotiated one (a UID).
InstanceMeta meta_from_dataset(DcmDataset& dataset, const std::string& transfer_syntax);

// From a DICOM file. Throws InputError naming the file when it is not a readable DICOM file.
InstanceMeta meta_from_file(const std::string& path);

// A DICOM UID: 1 to 64 characters, digits and dots, no empty component. Store folders are named by UIDs, so
// this check is also what keeps a hostile UID ("../..") out of the paths.
bool valid_uid(const std::string& uid);

// The instance encoded as a DICOM Part 10 file (meta header + dataset in `transfer_syntax`), in memory.
// Throws InputError when DCMTK cannot encode it.
std::string encode_part10(DcmDataset& dataset, const std::string& transfer_syntax);

}  // namespace fdvr::store
