// The storage SCP: DCMTK's DcmSCP with its C-STORE handling replaced, so that the answer is given only after the
// study store has the instance on disk (file and folder fsynced, index committed): success, success for a
// duplicate (stored once), A700 out of resources (disk full, quota), C000 cannot understand (no valid UIDs).
// The dataset is received whole in memory first, so an association that dies mid-transfer writes nothing.
#include "platform/dicomnet/dicomnet.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/scp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <spdlog/spdlog.h>
#include <thread>

#include "platform/dicomnet/dcmtk_log.h"
#include "platform/error.h"
#include "platform/store/instance_header.h"

namespace fdvr::dicomnet {
namespace {

// Storage SOP classes accepted: every one DCMTK knows (images, multi-frame, secondary capture, SR, ...).
std::vector<std::string> storage_classes() {
  std::vector<std::string> out;
  for (int i = 0; i < numberOfDcmAllStorageSOPClassUIDs; ++i) out.push_back(dcmAllStorageSOPClassUIDs[i]);
  return out;
}

class Scp : public DcmSCP {
 public:
  Scp(const ScpConfig& c, store::StudyStore& store, std::atomic<bool>& stop, std::atomic<int>& stored,
      std::atomic<int>& refused)
      : cfg_(c), store_(store), stop_(stop), stored_(stored), refused_(refused) {
    DcmSCPConfig& sc = getConfig();
    sc.setAETitle(c.ae_title.c_str());
    sc.setPort(Uint16(c.port));
    sc.setConnectionBlockingMode(DUL_NOBLOCK);
    sc.setConnectionTimeout(1);  // wake up every second to see whether stop() was called
    sc.setDIMSEBlockingMode(DIMSE_NONBLOCKING);
    sc.setDIMSETimeout(Uint32(std::max(1.0, c.timeout_s)));
    sc.setACSETimeout(Uint32(std::max(1.0, c.timeout_s)));
    sc.setHostLookupEnabled(OFFalse);
    OFList<OFString> xfers;
    for (const std::string& name : c.transfer_syntaxes) xfers.push_back(transfer_syntax_uid(name).c_str());
    OFList<OFString> uncompressed;
    uncompressed.push_back(UID_LittleEndianExplicitTransferSyntax);
    uncompressed.push_back(UID_LittleEndianImplicitTransferSyntax);
    sc.addPresentationContext(UID_VerificationSOPClass, uncompressed);
    for (const std::string& cls : storage_classes()) sc.addPresentationContext(cls.c_str(), xfers);
  }

 protected:
  OFBool checkCalledAETitleAccepted(const OFString& called) override {
    const bool ok = called == cfg_.ae_title.c_str();
    if (!ok) spdlog::warn("DICOM SCP: association for AE \"{}\" refused (we are \"{}\")", called.c_str(), cfg_.ae_title);
    return ok;
  }
  OFBool checkCallingAETitleAccepted(const OFString& calling) override {
    for (const std::string& a : cfg_.allowed_calling_aes)
      if (a == "*" || calling == a.c_str()) return OFTrue;
    spdlog::warn("DICOM SCP: association from AE \"{}\" refused (not in dicom.allowed_calling_aes)", calling.c_str());
    return OFFalse;
  }
  OFBool stopAfterConnectionTimeout() override { return stop_.load(); }
  OFBool stopAfterCurrentAssociation() override { return stop_.load(); }

  OFCondition handleIncomingCommand(T_DIMSE_Message* msg, const DcmPresentationContextInfo& pc) override {
    if (msg->CommandField != DIMSE_C_STORE_RQ) return DcmSCP::handleIncomingCommand(msg, pc);
    T_DIMSE_C_StoreRQ& req = msg->msg.CStoreRQ;
    DcmDataset* ds = nullptr;
    OFCondition c = receiveSTORERequest(req, pc.presentationContextID, ds);
    if (c.bad()) {
      // The association broke mid-transfer: nothing was written, nothing is acknowledged.
      delete ds;
      spdlog::warn("DICOM SCP: receiving an instance failed ({}); nothing stored", c.text());
      return c;
    }
    const Uint16 status = store(*ds, pc.acceptedTransferSyntax.c_str(), req);
    delete ds;
    return sendSTOREResponse(pc.presentationContextID, req, status);
  }

 private:
  Uint16 store(DcmDataset& ds, const std::string& xfer, const T_DIMSE_C_StoreRQ& req) {
    store::InstanceMeta m = store::meta_from_dataset(ds, xfer);
    if (m.sop_instance_uid != req.AffectedSOPInstanceUID) {
      ++refused_;
      spdlog::warn("DICOM SCP: an instance whose SOPInstanceUID differs from the request's: refused");
      return STATUS_STORE_Error_DataSetDoesNotMatchSOPClass;
    }
    store::AddResult r;
    try {
      r = store_.add_instance(m, store::encode_part10(ds, xfer));
    } catch (const std::exception& e) {
      spdlog::warn("DICOM SCP: instance not stored: {}", e.what());
      r = store::AddResult::Invalid;
    }
    switch (r) {
      case store::AddResult::Stored:
      case store::AddResult::Duplicate:
        ++stored_;
        return STATUS_Success;
      case store::AddResult::OutOfResources:
        ++refused_;
        return STATUS_STORE_Refused_OutOfResources;
      case store::AddResult::Invalid:
        break;
    }
    ++refused_;
    spdlog::warn("DICOM SCP: an instance without valid Study/Series/SOP Instance UIDs: refused");
    return STATUS_STORE_Error_CannotUnderstand;
  }

  ScpConfig cfg_;
  store::StudyStore& store_;
  std::atomic<bool>& stop_;
  std::atomic<int>& stored_;
  std::atomic<int>& refused_;
};

}  // namespace

struct StorageScp::Impl {
  ScpConfig cfg;
  store::StudyStore& store;
  bool parse_when_ready;
  std::atomic<bool> stop{false};
  std::atomic<int> stored{0}, refused{0};
  std::unique_ptr<Scp> scp;
  std::thread serve, settle;
  std::mutex mu;
  std::condition_variable wake;
  Impl(ScpConfig c, store::StudyStore& s, bool p) : cfg(std::move(c)), store(s), parse_when_ready(p) {}
};

StorageScp::StorageScp(ScpConfig config, store::StudyStore& store, bool parse_when_ready)
    : impl_(std::make_unique<Impl>(std::move(config), store, parse_when_ready)) {}

StorageScp::~StorageScp() { stop(); }

void StorageScp::start() {
  quiet_dcmtk_logs();
  Impl& m = *impl_;
  if (m.scp) return;
  for (const std::string& name : m.cfg.transfer_syntaxes)
    if (transfer_syntax_uid(name).empty()) throw InputError("DICOM SCP: unknown transfer syntax " + name);
  m.stop = false;
  m.scp = std::make_unique<Scp>(m.cfg, m.store, m.stop, m.stored, m.refused);
  const OFCondition c = m.scp->openListenPort();
  if (c.bad()) {
    m.scp.reset();
    throw InputError("DICOM SCP: cannot listen on port " + std::to_string(m.cfg.port) + " (" + c.text() +
                     "; is another receiver running?)");
  }
  spdlog::info("DICOM SCP: AE \"{}\" listening on port {}", m.cfg.ae_title, m.cfg.port);
  m.serve = std::thread([&m] {
    const OFCondition r = m.scp->acceptAssociations();
    if (r.bad() && !m.stop) spdlog::error("DICOM SCP: stopped: {}", r.text());
  });
  if (m.parse_when_ready) m.store.on_ready([&m](const store::SeriesInfo& s) { store::parse_once(m.store, s); });
  m.settle = std::thread([&m] {
    std::unique_lock<std::mutex> lock(m.mu);
    while (!m.stop) {
      m.wake.wait_for(lock, std::chrono::milliseconds(250));
      if (m.stop) break;
      lock.unlock();
      try {
        m.store.update_states();
      } catch (const std::exception& e) {
        spdlog::error("store: {}", e.what());
      }
      lock.lock();
    }
  });
}

void StorageScp::stop() {
  Impl& m = *impl_;
  if (!m.scp) return;
  m.stop = true;
  m.wake.notify_all();
  if (m.serve.joinable()) m.serve.join();
  if (m.settle.joinable()) m.settle.join();
  m.store.on_ready({});
  m.scp.reset();
}

int StorageScp::port() const { return impl_->cfg.port; }
int StorageScp::stored() const { return impl_->stored; }
int StorageScp::refused() const { return impl_->refused; }

}  // namespace fdvr::dicomnet
