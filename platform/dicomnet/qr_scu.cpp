// The query/retrieve SCU on DCMTK's DcmSCU: one association per call (as a PACS expects from a workstation),
// Study Root information model, C-GET's incoming C-STOREs written into the study store like the SCP's.
#include "platform/dicomnet/dicomnet.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/scu.h>

#include <cstdlib>
#include <spdlog/spdlog.h>

#include "platform/dicomnet/dcmtk_log.h"
#include "platform/error.h"
#include "platform/store/instance_header.h"

namespace fdvr::dicomnet {
namespace {

std::string where(const Peer& p) {
  return p.ae_title + "@" + p.host + ":" + std::to_string(p.port);
}

std::string get(DcmItem& item, const DcmTagKey& key) {
  OFString v;
  if (item.findAndGetOFStringArray(key, v).bad()) return {};
  std::string s = v.c_str();
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

// The storage classes a C-GET may bring back (each needs its own presentation context with our SCP role; an
// association has at most 128 contexts, so the image classes a volume renderer uses, not DCMTK's long list).
const char* const kGetStorageClasses[] = {
    UID_CTImageStorage, UID_EnhancedCTImageStorage, UID_MRImageStorage, UID_EnhancedMRImageStorage,
    UID_PositronEmissionTomographyImageStorage, UID_SecondaryCaptureImageStorage,
    UID_MultiframeGrayscaleWordSecondaryCaptureImageStorage, UID_XRayAngiographicImageStorage,
    UID_NuclearMedicineImageStorage, UID_UltrasoundMultiframeImageStorage};

class Scu : public DcmSCU {
 public:
  Scu(const Peer& p, store::StudyStore* store) : store_(store) {
    setAETitle(p.our_ae.c_str());
    setPeerHostName(p.host.c_str());
    setPeerPort(Uint16(p.port));
    setPeerAETitle(p.ae_title.c_str());
    setACSETimeout(Uint32(std::max(1.0, p.timeout_s)));
    setDIMSETimeout(Uint32(std::max(1.0, p.timeout_s)));
    setDIMSEBlockingMode(DIMSE_NONBLOCKING);
  }
  int stored = 0, refused = 0;

 protected:
  // C-GET's sub-operations: into the store, answered only after it is on disk.
  OFCondition handleSTORERequest(const T_ASC_PresentationContextID presID, DcmDataset* object, OFBool& go_on,
                                 Uint16& status) override {
    go_on = OFTrue;
    status = STATUS_STORE_Error_CannotUnderstand;
    if (!object || !store_) return DIMSE_NULLKEY;
    OFString abstract, accepted;
    findPresentationContext(presID, abstract, accepted);
    const std::string xfer = accepted.empty() ? UID_LittleEndianImplicitTransferSyntax : accepted.c_str();
    try {
      const store::AddResult r = store_->add_instance(store::meta_from_dataset(*object, xfer),
                                                      store::encode_part10(*object, xfer));
      if (r == store::AddResult::Stored || r == store::AddResult::Duplicate) status = STATUS_Success, ++stored;
      else if (r == store::AddResult::OutOfResources) status = STATUS_STORE_Refused_OutOfResources, ++refused;
      else ++refused;
    } catch (const std::exception& e) {
      spdlog::warn("C-GET: instance not stored: {}", e.what());
      ++refused;
    }
    delete object;
    return EC_Normal;
  }

 private:
  store::StudyStore* store_;
};

OFList<OFString> uncompressed() {
  OFList<OFString> ts;
  ts.push_back(UID_LittleEndianExplicitTransferSyntax);
  ts.push_back(UID_LittleEndianImplicitTransferSyntax);
  return ts;
}

void connect(Scu& scu, const Peer& p, const char* what) {
  quiet_dcmtk_logs();
  OFCondition c = scu.initNetwork();
  if (c.good()) c = scu.negotiateAssociation();
  if (c.bad())
    throw InputError(std::string(what) + " " + where(p) + ": no association (" + c.text() +
                     "; is the PACS running, and does it know our AE \"" + p.our_ae + "\"?)");
}

T_ASC_PresentationContextID context(Scu& scu, const Peer& p, const char* sop, const char* what) {
  const T_ASC_PresentationContextID id = scu.findAnyPresentationContextID(sop, "");
  if (id == 0) throw InputError(std::string(what) + " " + where(p) + ": the PACS does not offer " + what);
  return id;
}

QueryRow row_from(DcmDataset& d) {
  QueryRow r;
  r.study_uid = get(d, DCM_StudyInstanceUID);
  r.series_uid = get(d, DCM_SeriesInstanceUID);
  r.patient_name = get(d, DCM_PatientName);
  r.patient_id = get(d, DCM_PatientID);
  r.study_date = get(d, DCM_StudyDate);
  r.study_time = get(d, DCM_StudyTime);
  r.study_description = get(d, DCM_StudyDescription);
  r.accession = get(d, DCM_AccessionNumber);
  r.modalities_in_study = get(d, DCM_ModalitiesInStudy);
  r.modality = get(d, DCM_Modality);
  r.series_description = get(d, DCM_SeriesDescription);
  r.body_part = get(d, DCM_BodyPartExamined);
  r.series_number = std::atoi(get(d, DCM_SeriesNumber).c_str());
  std::string n = get(d, DCM_NumberOfSeriesRelatedInstances);
  if (n.empty()) n = get(d, DCM_NumberOfStudyRelatedInstances);
  r.instances = std::atoi(n.c_str());
  return r;
}

std::vector<QueryRow> run_find(const Peer& p, DcmDataset& keys) {
  Scu scu(p, nullptr);
  scu.addPresentationContext(UID_FINDStudyRootQueryRetrieveInformationModel, uncompressed());
  connect(scu, p, "C-FIND");
  const auto id = context(scu, p, UID_FINDStudyRootQueryRetrieveInformationModel, "C-FIND");
  OFList<QRResponse*> responses;
  const OFCondition c = scu.sendFINDRequest(id, &keys, &responses);
  std::vector<QueryRow> rows;
  Uint16 final_status = 0;
  for (QRResponse* r : responses) {
    if (r->m_dataset && DICOM_PENDING_STATUS(r->m_status)) rows.push_back(row_from(*r->m_dataset));
    final_status = r->m_status;
    delete r;
  }
  scu.releaseAssociation();
  if (c.bad()) throw InputError("C-FIND " + where(p) + ": " + c.text());
  if (final_status != STATUS_Success && !DICOM_PENDING_STATUS(final_status)) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "%04X", final_status);
    throw InputError("C-FIND " + where(p) + ": the PACS answered status " + hex);
  }
  return rows;
}

RetrieveResult summarize(OFList<RetrieveResponse*>& responses) {
  RetrieveResult out;
  for (RetrieveResponse* r : responses) {
    out.completed = r->m_numberOfCompletedSubops;
    out.failed = r->m_numberOfFailedSubops;
    out.warning = r->m_numberOfWarningSubops;
    out.status = r->m_status;
    delete r;
  }
  return out;
}

void retrieve_keys(DcmDataset& keys, const std::string& study_uid, const std::string& series_uid) {
  keys.putAndInsertString(DCM_QueryRetrieveLevel, series_uid.empty() ? "STUDY" : "SERIES");
  keys.putAndInsertString(DCM_StudyInstanceUID, study_uid.c_str());
  if (!series_uid.empty()) keys.putAndInsertString(DCM_SeriesInstanceUID, series_uid.c_str());
}

}  // namespace

void echo(const Peer& p) {
  Scu scu(p, nullptr);
  scu.addPresentationContext(UID_VerificationSOPClass, uncompressed());
  connect(scu, p, "C-ECHO");
  const OFCondition c = scu.sendECHORequest(0);
  scu.releaseAssociation();
  if (c.bad()) throw InputError("C-ECHO " + where(p) + ": " + c.text());
}

std::vector<QueryRow> find_studies(const Peer& p, const StudyQuery& q) {
  DcmDataset keys;
  keys.putAndInsertString(DCM_QueryRetrieveLevel, "STUDY");
  keys.putAndInsertString(DCM_StudyInstanceUID, q.study_uid.c_str());
  keys.putAndInsertString(DCM_PatientName, q.patient_name.c_str());
  keys.putAndInsertString(DCM_PatientID, q.patient_id.c_str());
  keys.putAndInsertString(DCM_StudyDate, q.study_date.c_str());
  keys.putAndInsertString(DCM_StudyTime, "");
  keys.putAndInsertString(DCM_AccessionNumber, q.accession.c_str());
  keys.putAndInsertString(DCM_StudyDescription, "");
  keys.putAndInsertString(DCM_ModalitiesInStudy, q.modality.c_str());
  keys.putAndInsertString(DCM_NumberOfStudyRelatedInstances, "");
  return run_find(p, keys);
}

std::vector<QueryRow> find_series(const Peer& p, const std::string& study_uid) {
  if (!store::valid_uid(study_uid)) throw InputError("C-FIND: \"" + study_uid + "\" is not a StudyInstanceUID");
  DcmDataset keys;
  keys.putAndInsertString(DCM_QueryRetrieveLevel, "SERIES");
  keys.putAndInsertString(DCM_StudyInstanceUID, study_uid.c_str());
  keys.putAndInsertString(DCM_SeriesInstanceUID, "");
  keys.putAndInsertString(DCM_Modality, "");
  keys.putAndInsertString(DCM_SeriesNumber, "");
  keys.putAndInsertString(DCM_SeriesDescription, "");
  keys.putAndInsertString(DCM_BodyPartExamined, "");
  keys.putAndInsertString(DCM_NumberOfSeriesRelatedInstances, "");
  return run_find(p, keys);
}

RetrieveResult move(const Peer& p, const std::string& destination_ae, const std::string& study_uid,
                    const std::string& series_uid) {
  Scu scu(p, nullptr);
  scu.addPresentationContext(UID_MOVEStudyRootQueryRetrieveInformationModel, uncompressed());
  connect(scu, p, "C-MOVE");
  const auto id = context(scu, p, UID_MOVEStudyRootQueryRetrieveInformationModel, "C-MOVE");
  DcmDataset keys;
  retrieve_keys(keys, study_uid, series_uid);
  OFList<RetrieveResponse*> responses;
  const OFCondition c = scu.sendMOVERequest(id, destination_ae.c_str(), &keys, &responses);
  scu.releaseAssociation();
  RetrieveResult r = summarize(responses);
  if (c.bad()) throw InputError("C-MOVE " + where(p) + ": " + c.text());
  return r;
}

RetrieveResult get(const Peer& p, store::StudyStore& store, const std::string& study_uid,
                   const std::string& series_uid) {
  Scu scu(p, &store);
  scu.addPresentationContext(UID_GETStudyRootQueryRetrieveInformationModel, uncompressed());
  OFList<OFString> xfers;
  for (const std::string& n : default_transfer_syntaxes()) xfers.push_back(transfer_syntax_uid(n).c_str());
  for (const char* cls : kGetStorageClasses) scu.addPresentationContext(cls, xfers, ASC_SC_ROLE_SCP);
  connect(scu, p, "C-GET");
  const auto id = context(scu, p, UID_GETStudyRootQueryRetrieveInformationModel, "C-GET");
  DcmDataset keys;
  retrieve_keys(keys, study_uid, series_uid);
  OFList<RetrieveResponse*> responses;
  const OFCondition c = scu.sendCGETRequest(id, &keys, &responses);
  scu.releaseAssociation();
  RetrieveResult r = summarize(responses);
  if (c.bad()) throw InputError("C-GET " + where(p) + ": " + c.text());
  if (r.completed == 0 && scu.stored > 0) r.completed = scu.stored;
  return r;
}

}  // namespace fdvr::dicomnet
