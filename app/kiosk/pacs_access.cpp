#include "pacs_access.h"

#include "platform/dicomnet/dicomnet.h"
#include "platform/store/study_store.h"

namespace fdvr {

PacsAccess make_pacs_access(const IntakeConfig& c, bool show_patient) {
  PacsAccess a;
  if (c.pacs_ae_title.empty() || c.store_folder.empty()) return a;
  dicomnet::Peer peer;
  peer.ae_title = c.pacs_ae_title;
  peer.host = c.pacs_host;
  peer.port = c.pacs_port;
  peer.our_ae = c.ae_title;
  peer.timeout_s = c.timeout_s;
  a.describe = "PACS " + peer.ae_title + " at " + peer.host + ":" + std::to_string(peer.port);
  a.find = [peer, show_patient](const std::string& dates, const std::string& modality) {
    dicomnet::StudyQuery q;
    q.study_date = dates;
    q.modality = modality;
    std::vector<PacsQueryRow> rows;
    for (const dicomnet::QueryRow& r : dicomnet::find_studies(peer, q))
      rows.push_back({r.study_uid, r.study_date, r.modalities_in_study, r.study_description,
                      show_patient ? r.patient_name : std::string(), r.instances});
    return rows;
  };
  store::StoreConfig sc;
  sc.root = c.store_folder;
  sc.settle_s = c.settle_s;
  a.retrieve = [peer, sc](const std::string& study_uid) {
    auto store = store::StudyStore::open(sc);  // its own handle: the store is safe across handles (SQLite WAL)
    const dicomnet::RetrieveResult r = dicomnet::get(peer, *store, study_uid);
    return "retrieved " + std::to_string(r.completed) + " images (" + std::to_string(r.failed) + " failed)";
  };
  return a;
}

namespace {
// The store and the SCP receiving into it, stopped in that order's reverse (the SCP first).
struct RunningScp {
  std::unique_ptr<store::StudyStore> store;
  std::unique_ptr<dicomnet::StorageScp> scp;
  ~RunningScp() { scp.reset(); }
};
}  // namespace

std::shared_ptr<void> start_storage_scp(const IntakeConfig& c) {
  auto r = std::make_shared<RunningScp>();
  store::StoreConfig sc;
  sc.root = c.store_folder;
  sc.settle_s = c.settle_s;
  sc.quota_bytes = std::uint64_t(c.quota_mb * 1048576.0);
  sc.keep_free_bytes = std::uint64_t(c.keep_free_mb * 1048576.0);
  r->store = store::StudyStore::open(sc);
  dicomnet::ScpConfig dc;
  dc.ae_title = c.ae_title;
  dc.port = c.port;
  dc.allowed_calling_aes = c.allowed_calling_aes;
  dc.transfer_syntaxes = c.transfer_syntaxes;
  dc.timeout_s = c.timeout_s;
  r->scp = std::make_unique<dicomnet::StorageScp>(dc, *r->store);
  r->scp->start();
  return r;
}

}  // namespace fdvr
