// focusdvr-dicom: the intake from the command line, on the kiosk config's [store], [dicom] and [pacs] sections.
//   echo                       C-ECHO the PACS
//   find [--study UID] [keys]  C-FIND studies (or the series of one study) -> JSON on stdout
//   move --study UID [--series UID] [--receive]   C-MOVE to our AE (with --receive: our SCP runs meanwhile)
//   get --study UID [--series UID]                C-GET into the store
//   listen                     run the storage SCP until SIGINT/SIGTERM
//   import PATH... [--watch]   DICOMDIR, folder trees or files into the store (--watch: the watch folder too)
//   list                       the store's studies and series -> JSON on stdout
//   ready --series UID         mark a series ready now
//   rebuild-index              rebuild the store index from its files
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <csignal>
#include <iostream>
#include <thread>

#include "app/kiosk/kiosk_config.h"
#include "platform/dicomnet/dicomnet.h"
#include "platform/dicomnet/importer.h"
#include "platform/error.h"
#include "platform/tool_main.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

fdvr::store::StoreConfig store_config(const fdvr::IntakeConfig& c, bool identity) {
  if (c.store_folder.empty()) throw fdvr::InputError("no study store: set store.folder in the config or pass --store DIR");
  fdvr::store::StoreConfig s;
  s.root = c.store_folder;
  s.settle_s = c.settle_s;
  s.quota_bytes = std::uint64_t(c.quota_mb * 1048576.0);
  s.keep_free_bytes = std::uint64_t(c.keep_free_mb * 1048576.0);
  s.read_patient_identity = identity;
  return s;
}

fdvr::dicomnet::ScpConfig scp_config(const fdvr::IntakeConfig& c) {
  fdvr::dicomnet::ScpConfig s;
  s.ae_title = c.ae_title;
  s.port = c.port;
  s.allowed_calling_aes = c.allowed_calling_aes;
  s.transfer_syntaxes = c.transfer_syntaxes;
  s.timeout_s = c.timeout_s;
  return s;
}

fdvr::dicomnet::Peer pacs(const fdvr::IntakeConfig& c) {
  if (c.pacs_ae_title.empty()) throw fdvr::InputError("no PACS: set [pacs] ae_title/host/port in the config or pass --pacs AE@HOST:PORT");
  fdvr::dicomnet::Peer p;
  p.ae_title = c.pacs_ae_title;
  p.host = c.pacs_host;
  p.port = c.pacs_port;
  p.our_ae = c.ae_title;
  p.timeout_s = c.timeout_s;
  return p;
}

nlohmann::json row_json(const fdvr::dicomnet::QueryRow& r, bool identity) {
  nlohmann::json j = {{"study_uid", r.study_uid},   {"study_date", r.study_date},
                      {"study_time", r.study_time}, {"study_description", r.study_description},
                      {"accession", r.accession},   {"instances", r.instances}};
  if (!r.series_uid.empty()) {
    j["series_uid"] = r.series_uid;
    j["modality"] = r.modality;
    j["series_number"] = r.series_number;
    j["series_description"] = r.series_description;
    j["body_part"] = r.body_part;
  } else {
    j["modalities"] = r.modalities_in_study;
  }
  if (identity) j["patient_name"] = r.patient_name, j["patient_id"] = r.patient_id;
  return j;
}

int run(int argc, char** argv) {
  CLI::App app{"focusdvr-dicom: studies in from the PACS, removable media and folders (the kiosk's study store)"};
  app.require_subcommand(1);
  std::string config_path, store_dir, pacs_spec, ae, study, series;
  int port = 0;
  bool identity = false;
  app.add_option("--config", config_path, "kiosk config (TOML) with [store], [dicom], [pacs]");
  app.add_option("--store", store_dir, "study store folder (overrides store.folder)");
  app.add_option("--pacs", pacs_spec, "the PACS as AE@HOST:PORT (overrides [pacs])");
  app.add_option("--ae", ae, "our AE title (overrides dicom.ae_title)");
  app.add_option("--port", port, "our SCP port (overrides dicom.port)")->check(CLI::Range(1, 65535));
  app.add_flag("--show-patient", identity, "include patient name and ID in JSON (as privacy.show_patient)");
  auto* echo = app.add_subcommand("echo", "C-ECHO the PACS");
  auto* find = app.add_subcommand("find", "C-FIND studies, or the series of --study");
  fdvr::dicomnet::StudyQuery q;
  find->add_option("--study", study, "list the series of this StudyInstanceUID");
  find->add_option("--patient-id", q.patient_id, "PatientID key");
  find->add_option("--patient-name", q.patient_name, "PatientName key (wildcards * ?)");
  find->add_option("--date", q.study_date, "StudyDate key (YYYYMMDD or a range YYYYMMDD-YYYYMMDD)");
  find->add_option("--accession", q.accession, "AccessionNumber key");
  find->add_option("--modality", q.modality, "ModalitiesInStudy key");
  auto* move = app.add_subcommand("move", "C-MOVE a study or series to our AE title");
  bool receive = false;
  move->add_option("--study", study, "StudyInstanceUID")->required();
  move->add_option("--series", series, "SeriesInstanceUID (default: the whole study)");
  move->add_flag("--receive", receive, "run our storage SCP during the move (when no kiosk or listener runs)");
  auto* get = app.add_subcommand("get", "C-GET a study or series into the store");
  get->add_option("--study", study, "StudyInstanceUID")->required();
  get->add_option("--series", series, "SeriesInstanceUID (default: the whole study)");
  auto* listen = app.add_subcommand("listen", "run the storage SCP until SIGINT/SIGTERM");
  auto* import = app.add_subcommand("import", "import a DICOMDIR, folder trees or files into the store");
  std::vector<std::string> paths;
  bool watch = false;
  import->add_option("paths", paths, "DICOMDIR files, folders (searched with subfolders) or DICOM files");
  import->add_flag("--watch", watch, "then keep importing what is dropped into import.watch_folder");
  auto* list = app.add_subcommand("list", "print the store's studies and series as JSON");
  auto* ready = app.add_subcommand("ready", "mark a series ready now");
  ready->add_option("--series", series, "SeriesInstanceUID")->required();
  auto* rebuild = app.add_subcommand("rebuild-index", "rebuild the store index from its files");
  CLI11_PARSE(app, argc, argv);

  fdvr::KioskConfig cfg = config_path.empty() ? fdvr::parse_kiosk_config("", "<defaults>")
                                              : fdvr::load_kiosk_config(config_path);
  fdvr::IntakeConfig& c = cfg.intake;
  identity = identity || cfg.show_patient;
  if (!store_dir.empty()) c.store_folder = store_dir;
  if (!ae.empty()) {
    if (!fdvr::dicomnet::valid_ae_title(ae)) throw fdvr::InputError("--ae: \"" + ae + "\" is not an AE title");
    c.ae_title = ae;
  }
  if (port) c.port = port;
  if (!pacs_spec.empty()) {
    const auto at = pacs_spec.find('@'), colon = pacs_spec.rfind(':');
    if (at == std::string::npos || colon == std::string::npos || colon < at)
      throw fdvr::InputError("--pacs: expected AE@HOST:PORT, got \"" + pacs_spec + "\"");
    c.pacs_ae_title = pacs_spec.substr(0, at);
    c.pacs_host = pacs_spec.substr(at + 1, colon - at - 1);
    c.pacs_port = std::atoi(pacs_spec.substr(colon + 1).c_str());
    if (!fdvr::dicomnet::valid_ae_title(c.pacs_ae_title) || c.pacs_port < 1 || c.pacs_port > 65535)
      throw fdvr::InputError("--pacs: \"" + pacs_spec + "\" is not AE@HOST:PORT");
  }

  if (*echo) {
    fdvr::dicomnet::echo(pacs(c));
    std::cout << nlohmann::json({{"echo", "ok"}, {"pacs", c.pacs_ae_title}}).dump() << "\n";
    return 0;
  }
  if (*find) {
    const auto rows = study.empty() ? fdvr::dicomnet::find_studies(pacs(c), q) : fdvr::dicomnet::find_series(pacs(c), study);
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : rows) out.push_back(row_json(r, identity));
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  auto store = fdvr::store::StudyStore::open(store_config(c, identity));
  if (*move) {
    std::unique_ptr<fdvr::dicomnet::StorageScp> scp;
    if (receive) {
      auto sc = scp_config(c);
      if (sc.allowed_calling_aes.empty()) sc.allowed_calling_aes = {c.pacs_ae_title};
      scp = std::make_unique<fdvr::dicomnet::StorageScp>(sc, *store);
      scp->start();
    }
    const auto r = fdvr::dicomnet::move(pacs(c), c.ae_title, study, series);
    if (!series.empty()) store->mark_ready(series);
    else
      for (const auto& s : store->series(study)) store->mark_ready(s.series_uid);
    if (scp) scp->stop();
    std::cout << nlohmann::json({{"completed", r.completed}, {"failed", r.failed}, {"warning", r.warning},
                                 {"status", r.status}}).dump() << "\n";
    return r.failed ? 1 : 0;
  }
  if (*get) {
    const auto r = fdvr::dicomnet::get(pacs(c), *store, study, series);
    store->on_ready([&](const fdvr::store::SeriesInfo& s) { fdvr::store::parse_once(*store, s); });
    if (!series.empty()) store->mark_ready(series);
    else
      for (const auto& s : store->series(study)) store->mark_ready(s.series_uid);
    std::cout << nlohmann::json({{"completed", r.completed}, {"failed", r.failed}, {"warning", r.warning},
                                 {"status", r.status}}).dump() << "\n";
    return r.failed ? 1 : 0;
  }
  if (*listen) {
    fdvr::dicomnet::StorageScp scp(scp_config(c), *store);
    scp.start();
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    scp.stop();
    spdlog::info("DICOM SCP: stopped ({} stored, {} refused)", scp.stored(), scp.refused());
    return 0;
  }
  if (*import) {
    store->on_ready([&](const fdvr::store::SeriesInfo& s) { fdvr::store::parse_once(*store, s); });
    fdvr::dicomnet::ImportReport total;
    for (const std::string& p : paths) total += fdvr::dicomnet::import_path(*store, p);
    for (const std::string& uid : total.series) store->mark_ready(uid);
    if (watch) {
      if (c.watch_folder.empty()) throw fdvr::InputError("--watch: no import.watch_folder in the config");
      fdvr::dicomnet::FolderWatcher w(*store, c.watch_folder);
      w.start();
      while (!g_stop) {
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
        store->update_states();
      }
      w.stop();
    }
    std::cout << nlohmann::json({{"imported", total.stored}, {"duplicates", total.duplicates},
                                 {"refused", total.refused}, {"skipped", total.skipped},
                                 {"series", total.series}}).dump() << "\n";
    return total.refused ? 1 : 0;
  }
  if (*list) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : store->studies()) {
      nlohmann::json st = {{"study_uid", s.study_uid}, {"study_date", s.study_date}, {"description", s.description},
                           {"modalities", s.modalities}, {"series_count", s.series_count},
                           {"instances", s.instance_count}, {"bytes", s.bytes}, {"last_viewed", s.last_viewed},
                           {"open", s.open}};
      if (identity) st["patient_name"] = s.patient_name, st["patient_id"] = s.patient_id;
      nlohmann::json ser = nlohmann::json::array();
      for (const auto& r : store->series(s.study_uid))
        ser.push_back({{"series_uid", r.series_uid}, {"modality", r.modality}, {"description", r.description},
                       {"body_part", r.body_part}, {"series_number", r.series_number},
                       {"instances", r.instance_count}, {"frames", r.frame_count},
                       {"state", fdvr::store::state_name(r.state)}, {"folder", r.folder}});
      st["series"] = ser;
      out.push_back(st);
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  if (*ready) {
    if (!store->mark_ready(series)) throw fdvr::InputError("no series " + series + " in the store");
    return 0;
  }
  if (*rebuild) {
    std::cout << nlohmann::json({{"instances", store->rebuild_index()}}).dump() << "\n";
    return 0;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return fdvr::run_tool("focusdvr-dicom", [&] { return run(argc, argv); }); }
