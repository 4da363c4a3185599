// The study browser end to end: a study store (platform/store) holding three series of the shared CT head (the
// original and two copies with their own UIDs, numbers and descriptions, made here with GDCM), and a headless
// kiosk on it driven by replayed device captures alone: the shuttle's jog moves two series down, the dial one
// back up and its press opens the selection. The state dump must name the second series as the one opened,
// with the preset the rule gives its description, and a second run that opens it again restores its lens.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <gdcmDataElement.h>
#include <gdcmReader.h>
#include <gdcmWriter.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "child_process.h"
#include "peers.h"
#include "platform/store/instance_header.h"
#include "platform/store/study_store.h"

namespace fdvr {
namespace {

namespace fs = std::filesystem;
using namespace fdvr::testing;

void put(gdcm::DataSet& ds, const gdcm::Tag& tag, const gdcm::VR& vr, std::string value, char pad) {
  if (value.size() % 2) value.push_back(pad);
  gdcm::DataElement de(tag);
  de.SetVR(vr);
  de.SetByteValue(value.c_str(), uint32_t(value.size()));
  ds.Replace(de);
}

// Copies the shared series into `dir` as series `number`: new Series and SOP Instance UIDs, number and description.
std::string copy_series(const std::string& dir, int number, const std::string& description) {
  fs::create_directories(dir);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(std::string(FOCUSDVR_SHARED_DATA) + "/dicom/ct-head-ge-tilt"))
    if (e.path().extension() == ".dcm") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  const std::string series_uid = "2.25.31337" + std::to_string(number) + "000";
  for (size_t i = 0; i < files.size(); ++i) {
    gdcm::Reader r;
    r.SetFileName(files[i].c_str());
    if (!r.Read()) throw std::runtime_error("cannot read " + files[i]);
    gdcm::DataSet& ds = r.GetFile().GetDataSet();
    const std::string sop = "2.25.31337" + std::to_string(number) + "000" + std::to_string(1000 + i);
    put(ds, gdcm::Tag(0x0020, 0x000e), gdcm::VR::UI, series_uid, '\0');
    put(ds, gdcm::Tag(0x0008, 0x0018), gdcm::VR::UI, sop, '\0');
    r.GetFile().GetHeader().Replace([&] {
      gdcm::DataElement de(gdcm::Tag(0x0002, 0x0003));
      std::string v = sop;
      if (v.size() % 2) v.push_back('\0');
      de.SetVR(gdcm::VR::UI);
      de.SetByteValue(v.c_str(), uint32_t(v.size()));
      return de;
    }());
    put(ds, gdcm::Tag(0x0020, 0x0011), gdcm::VR::IS, std::to_string(number), ' ');
    put(ds, gdcm::Tag(0x0008, 0x103e), gdcm::VR::LO, description, ' ');
    gdcm::Writer w;
    w.SetFile(r.GetFile());
    const std::string out = dir + "/" + fs::path(files[i]).filename().string();
    w.SetFileName(out.c_str());
    if (!w.Write()) throw std::runtime_error("cannot write " + out);
  }
  return series_uid;
}

TEST(KioskBrowser, JogAndDialCapturesMoveToTheSecondSeriesAndTheDialOpensIt) {
  if (!fs::exists(std::string(FOCUSDVR_SHARED_DATA) + "/dicom/ct-head-ge-tilt/01.dcm"))
    GTEST_SKIP() << "shared DICOM series absent";
  const std::string dir = temp_dir("kiosk_browser");
  const std::string root = dir + "/store";
  std::vector<std::string> uids;
  {
    store::StoreConfig c;
    c.root = root;
    c.keep_free_bytes = 0;
    auto s = store::StudyStore::open(c);
    const char* descriptions[] = {"Head soft tissue", "Head bone", "CTA head"};
    for (int n = 1; n <= 3; ++n) {
      const std::string copy = dir + "/copy" + std::to_string(n);
      uids.push_back(copy_series(copy, n, descriptions[n - 1]));
      for (const auto& e : fs::directory_iterator(copy))
        ASSERT_EQ(s->add_file(store::meta_from_file(e.path().string()), e.path().string()), store::AddResult::Stored);
      ASSERT_TRUE(s->mark_ready(uids.back()));
    }
  }
  const std::string fixtures = std::string(FOCUSDVR_SOURCE_DIR) + "/tests/input/fixtures/";
  std::ofstream(dir + "/k.toml") << "[render]\nrefine_frames = 2\n";
  // The captures take 1.7 s; the script keeps the kiosk running until they have played and the opened series has
  // converged, then changes its lens (kept for the next time this series is opened).
  std::ofstream(dir + "/wait.script") << "2500 camera.zoom add 0\nconverged aperture set 7.5\nconverged camera.zoom add 0\n";
  std::ofstream(dir + "/again.script") << "2500 camera.zoom add 0\nconverged camera.zoom add 0\n";
  auto run = [&](const std::string& script, const std::string& tag) {
    Child k = spawn({FOCUSDVR_KIOSK_BIN, "--config", dir + "/k.toml", "--store", root, "--display", "headless", "--size",
                     "160x120", "--backend", "cpu", "--snapshot-dir", dir, "--replay", fixtures + "shuttle_browse.hid",
                     "--replay", fixtures + "surface_dial_browse.hid", "--script", dir + "/" + script, "--dump-state",
                     dir + "/" + tag + ".json"},
                    dir + "/" + tag + ".txt");
    return wait_for(k, 300);
  };
  const int rc = run("wait.script", "first");
  const std::string log = read_file(dir + "/first.txt");
  if (rc == 1 && log.find("headless display:") != std::string::npos) GTEST_SKIP() << "no headless EGL here: " << log;
  ASSERT_EQ(rc, 0) << log;
  const auto j = nlohmann::json::parse(read_file(dir + "/first.json"));
  ASSERT_TRUE(j.contains("mode")) << j.dump(2);
  EXPECT_EQ(j["mode"]["name"], "browser");
  EXPECT_EQ(j["mode"]["opened_series"], uids[1]) << log;
  EXPECT_EQ(j["mode"]["opened_description"], "Head bone");
  EXPECT_EQ(j["mode"]["opened_preset"], "bone");  // the rule: CT + "bone" in the description
  EXPECT_EQ(j["mode"]["shown"], "series");
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_NE(log.find("browser: opened series " + uids[1]), std::string::npos) << log;
  EXPECT_EQ(j["controls"]["aperture"].get<double>(), 7.5);

  // Opened again (same captures), the series comes back with the lens it was left with.
  ASSERT_EQ(run("again.script", "again"), 0) << read_file(dir + "/again.txt");
  const auto again = nlohmann::json::parse(read_file(dir + "/again.json"));
  EXPECT_EQ(again["mode"]["opened_series"], uids[1]);
  EXPECT_EQ(again["controls"]["aperture"].get<double>(), 7.5) << read_file(dir + "/again.txt");
  EXPECT_NE(read_file(dir + "/again.txt").find("restored the last view and lens of series " + uids[1]), std::string::npos);
}

// Query/retrieve from the browser against a real PACS (Orthanc on loopback holding the shared series): the PACS
// panel's search (any date), then "open" on the found study retrieves it with C-GET into the empty store.
TEST(KioskBrowser, PacsPanelFindsAndRetrievesAStudyIntoTheStore) {
  if (test::find_program("Orthanc").empty()) GTEST_SKIP() << "Orthanc not installed (Debian package orthanc)";
  const std::string series = std::string(FOCUSDVR_SHARED_DATA) + "/dicom/ct-head-ge-tilt";
  if (!fs::exists(series + "/01.dcm")) GTEST_SKIP() << "shared DICOM series absent";
  const std::string dir = temp_dir("kiosk_browser_pacs");
  test::Orthanc pacs(dir + "/orthanc", {{"focusdvr", "FOCUSDVR", test::free_port()}});
  ASSERT_TRUE(pacs.running()) << read_file(pacs.log());
  int files = 0;
  for (const auto& e : fs::directory_iterator(series))
    if (e.path().extension() == ".dcm") pacs.upload(e.path().string()), ++files;
  std::ofstream(dir + "/k.toml") << "[store]\nfolder = \"" << dir << "/store\"\n[pacs]\nae_title = \"ORTHANC\"\nport = "
                                 << pacs.dicom_port() << "\n";
  // Search (date filter 3: any), retrieve the first study found, then keep running while it arrives.
  std::ofstream(dir + "/q.script") << "300 browser.query set 3\n+1500 browser.open trigger\n+12000 browser.move add 0\n";
  Child k = spawn({FOCUSDVR_KIOSK_BIN, "--config", dir + "/k.toml", "--display", "headless", "--size", "160x120",
                   "--backend", "cpu", "--snapshot-dir", dir, "--script", dir + "/q.script"},
                  dir + "/log.txt");
  const int rc = wait_for(k, 300);
  const std::string log = read_file(dir + "/log.txt");
  if (rc == 1 && log.find("headless display:") != std::string::npos) GTEST_SKIP() << "no headless EGL here: " << log;
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("browser: retrieved " + std::to_string(files) + " images (0 failed)"), std::string::npos) << log;
  store::StoreConfig c;
  c.root = dir + "/store";
  c.keep_free_bytes = 0;
  auto s = store::StudyStore::open(c);
  const auto studies = s->studies();
  ASSERT_EQ(studies.size(), 1u);
  const auto list = s->series(studies[0].study_uid);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].frame_count, files);
}

}  // namespace
}  // namespace fdvr
