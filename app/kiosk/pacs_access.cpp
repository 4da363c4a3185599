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

}  // namespace fdvr
