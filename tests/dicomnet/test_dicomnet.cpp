// DICOM networking against real peers on loopback: Orthanc (pushes to our SCP with its C-STORE, answers our C-FIND,
// C-MOVE and C-GET) and DCMTK's storescu/echoscu/findscu. A killed receiver, a full disk (a small tmpfs) and an
// exceeded quota. Every peer is started here and stopped at the end; a missing package skips with its name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <thread>

#include "child_process.h"
#include "peers.h"
#include "platform/dicomnet/dicomnet.h"
#include "platform/store/instance_header.h"
#include "platform/store/study_store.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

#define SKIP_WITHOUT_SERIES() \
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent"
#define SKIP_WITHOUT(program, package) \
  if (test::find_program(program).empty()) GTEST_SKIP() << program " not installed (Debian package " package ")"

store::StoreConfig store_config(const std::string& root) {
  store::StoreConfig c;
  c.root = root;
  c.settle_s = 3600;
  c.keep_free_bytes = 0;
  return c;
}

dicomnet::ScpConfig scp_config(int port, std::vector<std::string> allowed = {"ORTHANC", "STORESCU", "ECHOSCU"}) {
  dicomnet::ScpConfig c;
  c.port = port;
  c.allowed_calling_aes = std::move(allowed);
  c.timeout_s = 10;
  return c;
}

std::string series_uid() { return store::meta_from_file(test::series_files()[0]).series_uid; }
std::string study_uid() { return store::meta_from_file(test::series_files()[0]).study_uid; }

std::string storescu_cmd(int port, const std::vector<std::string>& files, const std::string& aet = "STORESCU") {
  std::string cmd = test::find_program("storescu") + " -v -aet " + aet + " -aec FOCUSDVR 127.0.0.1 " +
                    std::to_string(port);
  for (const auto& f : files) cmd += " " + f;
  return cmd;
}

// One Orthanc for the suite, holding the shared series, knowing our SCP as modality "focusdvr".
class WithOrthanc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::find_program("Orthanc").empty() || test::series_files().size() != 28) return;
    dir_ = new test::TempDir;
    scp_port_ = test::free_port();
    orthanc_ = new test::Orthanc(dir_->file("orthanc"), {{"focusdvr", "FOCUSDVR", scp_port_}});
    if (!orthanc_->running()) return;
    for (const auto& f : test::series_files()) orthanc_->upload(f);
  }
  static void TearDownTestSuite() {
    delete orthanc_;
    delete dir_;
    orthanc_ = nullptr;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (test::find_program("Orthanc").empty()) GTEST_SKIP() << "Orthanc not installed (Debian package orthanc)";
    SKIP_WITHOUT_SERIES();
    ASSERT_TRUE(orthanc_ && orthanc_->running()) << "Orthanc did not start; see its log";
  }
  dicomnet::Peer pacs() const {
    dicomnet::Peer p;
    p.ae_title = "ORTHANC";
    p.port = orthanc_->dicom_port();
    p.timeout_s = 10;
    return p;
  }
  static test::TempDir* dir_;
  static test::Orthanc* orthanc_;
  static int scp_port_;
};
test::TempDir* WithOrthanc::dir_ = nullptr;
test::Orthanc* WithOrthanc::orthanc_ = nullptr;
int WithOrthanc::scp_port_ = 0;

// The series as the loader reads it from the shared folder: what every way in must give, voxel for voxel.
const Volume& reference() {
  static const Volume v = load_volume(test::dicom_series_dir());
  return v;
}

// Every slice of the shared series is in the store with the same pixels (HU) and position: a cheap check per
// instance (the loader's reading of a folder is tested in test_io; one test here also compares whole volumes).
void expect_complete_series(store::StudyStore& s) {
  auto info = s.series_by_uid(series_uid());
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->instance_count, 28);
  for (const std::string& f : test::series_files()) {
    const std::string stored = info->folder + "/" + store::meta_from_file(f).sop_instance_uid + ".dcm";
    ASSERT_TRUE(fs::exists(stored)) << f;
    const test::TestSlice a = test::read_slice(f), b = test::read_slice(stored);
    EXPECT_TRUE(a.hu == b.hu) << f;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a.position[k], b.position[k]);
  }
}

TEST_F(WithOrthanc, OrthancPushesTheSeriesToOurScp) {
  test::TempDir tmp;
  auto s = store::StudyStore::open(store_config(tmp.file("store")));
  dicomnet::StorageScp scp(scp_config(scp_port_), *s, false);
  scp.start();
  std::string body;
  EXPECT_EQ(orthanc_->push("focusdvr", orthanc_->study_id(study_uid()), &body), 200) << body;
  scp.stop();
  EXPECT_EQ(scp.stored(), 28);
  EXPECT_EQ(scp.refused(), 0);
  EXPECT_EQ(s->series_by_uid(series_uid())->state, store::SeriesState::Receiving);  // until the settle time
  EXPECT_TRUE(s->mark_ready(series_uid()));
  expect_complete_series(*s);
  const Volume v = s->load_series(series_uid(), {});  // and as a volume, voxel for voxel
  ASSERT_EQ(v.voxel_count(), reference().voxel_count());
  EXPECT_TRUE(v.voxels == reference().voxels);
}

TEST_F(WithOrthanc, FindAtStudyAndSeriesLevelThenMoveToOurScp) {
  const auto studies = dicomnet::find_studies(pacs(), {});
  ASSERT_EQ(studies.size(), 1u);
  EXPECT_EQ(studies[0].study_uid, study_uid());
  EXPECT_EQ(studies[0].study_description, "HEAD");
  EXPECT_EQ(studies[0].instances, 28);
  // The same query with DCMTK's findscu, as a second client: the same study.
  if (!test::find_program("findscu").empty()) {
    std::string out;
    test::run_command(test::find_program("findscu") + " -v -S -aet FOCUSDVR -aec ORTHANC -k QueryRetrieveLevel=STUDY "
                      "-k StudyInstanceUID 127.0.0.1 " + std::to_string(orthanc_->dicom_port()), &out);
    EXPECT_THAT(out, HasSubstr(study_uid()));
  }
  const auto series = dicomnet::find_series(pacs(), study_uid());
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].series_uid, series_uid());
  EXPECT_EQ(series[0].modality, "CT");
  EXPECT_EQ(series[0].instances, 28);
  EXPECT_EQ(series[0].series_number, 2);
  EXPECT_TRUE(dicomnet::find_studies(pacs(), {"NO-SUCH-PATIENT", "", "", "", "", ""}).empty());

  test::TempDir tmp;
  auto s = store::StudyStore::open(store_config(tmp.file("store")));
  dicomnet::StorageScp scp(scp_config(scp_port_), *s, false);
  scp.start();
  const auto r = dicomnet::move(pacs(), "FOCUSDVR", study_uid(), series_uid());
  scp.stop();
  EXPECT_EQ(r.completed, 28);
  EXPECT_EQ(r.failed, 0);
  EXPECT_EQ(r.status, 0u);
  expect_complete_series(*s);
}

TEST_F(WithOrthanc, GetBringsTheSeriesOnTheSameAssociation) {
  test::TempDir tmp;
  auto s = store::StudyStore::open(store_config(tmp.file("store")));
  const auto r = dicomnet::get(pacs(), *s, study_uid(), series_uid());
  EXPECT_EQ(r.failed, 0);
  EXPECT_EQ(r.completed, 28);
  expect_complete_series(*s);
}

// The same from the command line: focusdvr-dicom find prints JSON on stdout (logs on stderr), move --receive runs our
// SCP while the PACS sends, list shows the series ready.
TEST_F(WithOrthanc, CommandLineFindMoveList) {
  test::TempDir tmp;
  const std::string base = std::string(FOCUSDVR_DICOM_BIN) + " --store " + tmp.file("store") + " --port " +
                           std::to_string(scp_port_) + " --pacs ORTHANC@127.0.0.1:" +
                           std::to_string(orthanc_->dicom_port());
  std::string out;
  ASSERT_EQ(test::run_command(base + " find 2>/dev/null", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"study_uid\": \"" + study_uid() + "\""));
  EXPECT_EQ(out.find("patient_id"), std::string::npos);  // not without --show-patient
  ASSERT_EQ(test::run_command(base + " find --study " + study_uid() + " 2>/dev/null", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"series_uid\": \"" + series_uid() + "\""));
  ASSERT_EQ(test::run_command(base + " move --receive --study " + study_uid() + " 2>/dev/null", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"completed\":28"));
  ASSERT_EQ(test::run_command(base + " list 2>/dev/null", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"state\": \"ready\""));
  EXPECT_THAT(out, HasSubstr("\"instances\": 28"));
}

TEST_F(WithOrthanc, EchoAndAnUnknownPeerFailWithAMessage) {
  EXPECT_NO_THROW(dicomnet::echo(pacs()));
  dicomnet::Peer nobody = pacs();
  nobody.port = test::free_port();
  nobody.timeout_s = 2;
  const std::string msg = test::input_error_message([&] { dicomnet::echo(nobody); });
  EXPECT_THAT(msg, HasSubstr("C-ECHO ORTHANC@127.0.0.1:" + std::to_string(nobody.port)));
}

// DCMTK's storescu as a second sender: stored, a second push of the same files stores nothing twice, and a calling
// AE title that is not allowed is refused at association.
TEST(DicomScp, StorescuPushesDuplicatesAreStoredOnceUnknownCallersRefused) {
  SKIP_WITHOUT_SERIES();
  SKIP_WITHOUT("storescu", "dcmtk");
  test::TempDir tmp;
  auto s = store::StudyStore::open(store_config(tmp.file("store")));
  const int port = test::free_port();
  dicomnet::StorageScp scp(scp_config(port), *s, false);
  scp.start();
  std::string out;
  EXPECT_EQ(test::run_command(storescu_cmd(port, test::series_files()), &out), 0) << out;
  EXPECT_EQ(test::run_command(storescu_cmd(port, test::series_files()), &out), 0) << out;  // again
  EXPECT_EQ(s->series_by_uid(series_uid())->instance_count, 28);
  std::size_t files = 0;
  for (auto& e : fs::recursive_directory_iterator(tmp.file("store") + "/studies")) files += e.is_regular_file();
  EXPECT_EQ(files, 28u);
  EXPECT_NE(test::run_command(storescu_cmd(port, {test::series_files()[0]}, "INTRUDER"), &out), 0);
  EXPECT_THAT(out, HasSubstr("Association Rejected"));
  if (!test::find_program("echoscu").empty()) {
    EXPECT_EQ(test::run_command(test::find_program("echoscu") + " -aet ECHOSCU -aec FOCUSDVR 127.0.0.1 " +
                                std::to_string(port), &out), 0) << out;
  }
  scp.stop();
  EXPECT_EQ(scp.stored(), 56);
}

// Counts storescu's success responses (-v prints one "Received Store Response (Success)" per stored file).
int acked(const std::string& log) {
  int n = 0;
  for (std::size_t at = 0; (at = log.find("Received Store Response (Success)", at)) != std::string::npos; ++at) ++n;
  return n;
}

// A receiver killed with SIGKILL in the middle of a series: every instance it acknowledged is there after the
// restart, no partial file is taken as a slice, and the series completes when the PACS pushes again.
TEST_F(WithOrthanc, KilledReceiverKeepsWhatItAcknowledgedAndCompletesOnThePushAgain) {
  SKIP_WITHOUT("storescu", "dcmtk");
  test::TempDir tmp;
  const std::string root = tmp.file("store");
  // The receiver is focusdvr-dicom listen, on a kiosk config naming the allowed senders.
  std::ofstream(tmp.file("kiosk.toml")) << "[store]\nfolder = \"" << root << "\"\n[dicom]\nport = " << scp_port_
                                        << "\nallowed_calling_aes = [\"STORESCU\", \"ORTHANC\"]\n";
  auto start = [&] {
    auto c = testing::spawn({FOCUSDVR_DICOM_BIN, "--config", tmp.file("kiosk.toml"), "listen"}, tmp.file("listen.log"));
    for (int i = 0; i < 200 && testing::read_file(tmp.file("listen.log")).find("listening") == std::string::npos; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    return c;
  };
  auto receiver = start();
  // storescu pushes; the receiver is killed once a few instances are in the series folder.
  std::string push_log;
  std::thread push([&] { test::run_command(storescu_cmd(scp_port_, test::series_files()), &push_log); });
  const std::string series_dir = root + "/studies/" + study_uid() + "/" + series_uid();
  for (int i = 0; i < 20000; ++i) {
    std::error_code ec;
    std::size_t n = 0;
    for (fs::directory_iterator it(series_dir, ec), end; !ec && it != end; it.increment(ec)) ++n;
    if (n >= 6) break;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ::kill(receiver.pid, SIGKILL);
  testing::wait_for(receiver, 10);
  push.join();
  const int acknowledged = acked(push_log);
  EXPECT_GE(acknowledged, 1) << push_log;
  EXPECT_LT(acknowledged, 28) << "the receiver was not killed mid-series (it was too quick); nothing was tested";

  // After the restart: every acknowledged instance (storescu sends in command-line order) is indexed, and every file
  // in the series folder is a whole instance.
  {
    auto s = store::StudyStore::open(store_config(root));
    auto info = s->series_by_uid(series_uid());
    ASSERT_TRUE(info.has_value());
    EXPECT_GE(info->instance_count, acknowledged);
    std::set<std::string> present;
    for (auto& e : fs::directory_iterator(series_dir)) {
      const auto m = store::meta_from_file(e.path().string());
      EXPECT_EQ(e.path().filename().string(), m.sop_instance_uid + ".dcm");
      EXPECT_EQ(test::read_slice(e.path().string()).hu.size(), 512u * 512u) << e.path();
      present.insert(m.sop_instance_uid);
    }
    for (int k = 0; k < acknowledged; ++k)
      EXPECT_TRUE(present.count(store::meta_from_file(test::series_files()[std::size_t(k)]).sop_instance_uid)) << k;
    EXPECT_EQ(std::size_t(info->instance_count), present.size());
    EXPECT_TRUE(fs::is_empty(root + "/incoming"));
  }
  // The PACS pushes the whole study again: it completes.
  receiver = start();
  std::string body;
  EXPECT_EQ(orthanc_->push("focusdvr", orthanc_->study_id(study_uid()), &body), 200) << body;
  ::kill(receiver.pid, SIGTERM);
  EXPECT_EQ(testing::wait_for(receiver, 20), 0) << testing::read_file(tmp.file("listen.log"));
  auto s = store::StudyStore::open(store_config(root));
  ASSERT_TRUE(s->mark_ready(series_uid()));
  expect_complete_series(*s);
}

// A full disk: a 6 MiB tmpfs holds about 11 of the 28 slices. The rest are answered A700 (out of resources), and
// everything acknowledged before is intact.
TEST(DicomScp, FullDiskAnswersOutOfResourcesAndKeepsWhatWasStored) {
  SKIP_WITHOUT_SERIES();
  SKIP_WITHOUT("storescu", "dcmtk");
  test::TempDir tmp;
  const std::string root = tmp.file("tmpfs");
  fs::create_directories(root);
  if (::mount("tmpfs", root.c_str(), "tmpfs", 0, "size=6m,mode=0700") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "; needs root); the quota test covers A700";
  struct Unmount {
    std::string p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{root};
  std::string out;
  int stored = 0;
  {
    auto s = store::StudyStore::open(store_config(root + "/store"));
    const int port = test::free_port();
    dicomnet::StorageScp scp(scp_config(port), *s, false);
    scp.start();
    test::run_command(storescu_cmd(port, test::series_files()), &out);
    scp.stop();
    stored = scp.stored();
    EXPECT_GT(stored, 0);
    EXPECT_LT(stored, 28);
    EXPECT_GT(scp.refused(), 0);
  }
  EXPECT_THAT(out, HasSubstr("Received Store Response (Refused: OutOfResources)"));
  EXPECT_EQ(acked(out), stored);
  auto s = store::StudyStore::open(store_config(root + "/store"));
  EXPECT_EQ(s->series_by_uid(series_uid())->instance_count, stored);
  for (auto& e : fs::recursive_directory_iterator(root + "/store/studies"))
    if (e.is_regular_file()) {
      EXPECT_EQ(test::read_slice(e.path().string()).hu.size(), 512u * 512u) << e.path();
    }
  EXPECT_TRUE(fs::is_empty(root + "/store/incoming"));
}

// The store's quota (no purgeable study: only the one arriving): A700 once it is reached, nothing lost.
TEST(DicomScp, QuotaAnswersOutOfResources) {
  SKIP_WITHOUT_SERIES();
  SKIP_WITHOUT("storescu", "dcmtk");
  test::TempDir tmp;
  auto c = store_config(tmp.file("store"));
  c.quota_bytes = 5u << 20;
  auto s = store::StudyStore::open(c);
  const int port = test::free_port();
  dicomnet::StorageScp scp(scp_config(port), *s, false);
  scp.start();
  std::string out;
  test::run_command(storescu_cmd(port, test::series_files()), &out);
  scp.stop();
  EXPECT_THAT(out, HasSubstr("Received Store Response (Refused: OutOfResources)"));
  EXPECT_EQ(scp.stored(), 9);  // 9 slices of 526 KB fit in 5 MiB
  EXPECT_EQ(s->series_by_uid(series_uid())->instance_count, 9);
  EXPECT_LE(s->total_bytes(), c.quota_bytes);
}

}  // namespace
}  // namespace fdvr
