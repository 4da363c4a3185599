#include "platform/store/instance_header.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdatset.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcostrmb.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcxfer.h>

#include <cstdlib>

#include "platform/error.h"

namespace fdvr::store {
namespace {

std::string get(DcmItem& item, const DcmTagKey& key) {
  OFString v;
  if (item.findAndGetOFStringArray(key, v).bad()) return {};
  std::string s = v.c_str();
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  while (!s.empty() && s.front() == ' ') s.erase(s.begin());
  return s;
}

}  // namespace

bool valid_uid(const std::string& uid) {
  if (uid.empty() || uid.size() > 64 || uid.front() == '.' || uid.back() == '.') return false;
  for (std::size_t i = 0; i < uid.size(); ++i) {
    const char c = uid[i];
    if (c == '.') {
      if (uid[i - 1] == '.') return false;
    } else if (c < '0' || c > '9') {
      return false;
    }
  }
  return true;
}

InstanceMeta meta_from_dataset(DcmDataset& ds, const std::string& transfer_syntax) {
  InstanceMeta m;
  m.sop_instance_uid = get(ds, DCM_SOPInstanceUID);
  m.sop_class_uid = get(ds, DCM_SOPClassUID);
  m.transfer_syntax = transfer_syntax;
  m.study_uid = get(ds, DCM_StudyInstanceUID);
  m.series_uid = get(ds, DCM_SeriesInstanceUID);
  m.patient_name = get(ds, DCM_PatientName);
  m.patient_id = get(ds, DCM_PatientID);
  m.study_date = get(ds, DCM_StudyDate);
  m.study_time = get(ds, DCM_StudyTime);
  m.study_description = get(ds, DCM_StudyDescription);
  m.accession = get(ds, DCM_AccessionNumber);
  m.modality = get(ds, DCM_Modality);
  m.series_description = get(ds, DCM_SeriesDescription);
  m.body_part = get(ds, DCM_BodyPartExamined);
  m.series_number = std::atoi(get(ds, DCM_SeriesNumber).c_str());
  const int frames = std::atoi(get(ds, DCM_NumberOfFrames).c_str());
  m.frames = frames > 0 ? frames : 1;
  return m;
}

InstanceMeta meta_from_file(const std::string& path) {
  DcmFileFormat ff;
  // Values over 4 KiB (pixel data, big private blobs) are left on disk: only the header is wanted.
  const OFCondition c = ff.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, 4096, ERM_autoDetect);
  if (c.bad()) throw InputError(path + ": not a readable DICOM file (" + std::string(c.text()) + ")");
  DcmXfer xfer(ff.getDataset()->getOriginalXfer());
  std::string ts = get(*ff.getMetaInfo(), DCM_TransferSyntaxUID);
  if (ts.empty()) ts = xfer.getXferID();
  return meta_from_dataset(*ff.getDataset(), ts);
}

std::string encode_part10(DcmDataset& dataset, const std::string& transfer_syntax) {
  DcmFileFormat ff(&dataset);  // copies the dataset
  const E_TransferSyntax xfer = DcmXfer(transfer_syntax.c_str()).getXfer();
  if (xfer == EXS_Unknown) throw InputError("unknown transfer syntax " + transfer_syntax);
  OFCondition c = ff.validateMetaInfo(xfer);
  if (c.bad()) throw InputError(std::string("cannot build the file meta header: ") + c.text());
  ff.transferInit();
  const Uint32 length = ff.calcElementLength(xfer, EET_ExplicitLength) + 1024;
  std::string out;
  out.resize(length);
  DcmOutputBufferStream stream(&out[0], length);
  c = ff.write(stream, xfer, EET_ExplicitLength, nullptr);
  ff.transferEnd();
  if (c.bad()) throw InputError(std::string("cannot encode the instance: ") + c.text());
  void* buffer = nullptr;
  offile_off_t written = 0;
  stream.flushBuffer(buffer, written);
  out.resize(std::size_t(written));
  // A Part 10 file starts with a 128-byte preamble and "DICM"; DcmFileFormat::write includes them.
  return out;
}

}  // namespace fdvr::store
