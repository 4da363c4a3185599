// DICOM networking through DCMTK's dcmnet: the storage SCP a PACS pushes to (C-STORE, C-ECHO) and the
// query/retrieve SCU (C-ECHO, C-FIND at study and series level, C-MOVE to our own SCP, C-GET). Received instances go
// into the study store (platform/store). See README.md for why DCMTK is here beside GDCM.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "platform/dicomnet/transfer_syntaxes.h"
#include "platform/store/study_store.h"

namespace fdvr::dicomnet {

struct ScpConfig {
  std::string ae_title = "FOCUSDVR";
  int port = 11112;
  // Calling AE titles allowed to associate; "*" allows any. Empty refuses every association.
  std::vector<std::string> allowed_calling_aes;
  std::vector<std::string> transfer_syntaxes = default_transfer_syntaxes();  // names (transfer_syntax_names)
  double timeout_s = 30;  // ACSE/DIMSE timeout: a peer silent this long mid-association is dropped
};

// A running storage SCP. start() opens the port (InputError when it cannot) and serves associations on its own
// thread, one at a time; a second thread applies the store's settle time and parses series once as they become
// ready (StudyStore::on_ready + parse_once).
class StorageScp {
 public:
  StorageScp(ScpConfig config, store::StudyStore& store, bool parse_when_ready = true);
  ~StorageScp();
  void start();
  void stop();  // returns once no association is served any more
  int port() const;
  // Counters since start (for tests and the log).
  int stored() const;
  int refused() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A peer to query: the PACS.
struct Peer {
  std::string ae_title;   // the PACS's AE title
  std::string host = "127.0.0.1";
  int port = 104;
  std::string our_ae = "FOCUSDVR";  // our calling AE title
  double timeout_s = 30;
};

// One C-FIND answer (study or series level). Patient fields are what the PACS sent: show them only where
// privacy.show_patient allows, never log them.
struct QueryRow {
  std::string study_uid, series_uid;
  std::string patient_name, patient_id;
  std::string study_date, study_time, study_description, accession, modalities_in_study;
  std::string modality, series_description, body_part;
  int series_number = 0;
  int instances = 0;  // NumberOfStudyRelatedInstances / NumberOfSeriesRelatedInstances when the PACS sends them
};

// C-FIND keys at study level; empty = any. Dates as DICOM ranges ("20240101-20240131").
struct StudyQuery {
  std::string patient_id, patient_name, study_date, accession, modality, study_uid;
};

// C-ECHO; throws InputError naming the peer and the failure.
void echo(const Peer& peer);
std::vector<QueryRow> find_studies(const Peer& peer, const StudyQuery& query);
std::vector<QueryRow> find_series(const Peer& peer, const std::string& study_uid);

struct RetrieveResult {
  int completed = 0, failed = 0, warning = 0;
  unsigned status = 0;  // final DIMSE status
};
// C-MOVE of a study (series_uid empty) or one series to destination_ae (normally our own SCP's AE title, which the
// PACS must know as a modality). Returns when the PACS says it is done.
RetrieveResult move(const Peer& peer, const std::string& destination_ae, const std::string& study_uid,
                    const std::string& series_uid = {});
// C-GET of a study or series: the instances come back on the same association and go straight into `store`.
// Throws InputError when the PACS does not offer C-GET.
RetrieveResult get(const Peer& peer, store::StudyStore& store, const std::string& study_uid,
                   const std::string& series_uid = {});

}  // namespace fdvr::dicomnet
