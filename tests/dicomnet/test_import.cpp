// Removable media and folders into the store: a DICOMDIR made by DCMTK's dcmmkdir (only the files its records name
// are imported, found even when the disc is mounted with lower-case names), a folder tree with subfolders and a
// stray non-DICOM file, and the inotify drop folder.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "peers.h"
#include "platform/dicomnet/importer.h"
#include "platform/store/instance_header.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

#define SKIP_WITHOUT_SERIES() \
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent"

store::StoreConfig config(const std::string& root) {
  store::StoreConfig c;
  c.root = root;
  c.settle_s = 3600;
  c.keep_free_bytes = 0;
  return c;
}

std::string series_uid() { return store::meta_from_file(test::series_files()[0]).series_uid; }

TEST(Import, DicomdirRecordsNameTheFilesEvenInLowerCase) {
  SKIP_WITHOUT_SERIES();
  if (test::find_program("dcmmkdir").empty()) GTEST_SKIP() << "dcmmkdir not installed (Debian package dcmtk)";
  test::TempDir tmp;
  const std::string disc = tmp.file("disc");
  fs::create_directories(disc + "/IMAGES/SUB");
  const auto files = test::series_files();
  std::string listed;
  for (int i = 0; i < 20; ++i) {  // 20 slices on the disc's DICOMDIR, in two folders
    const std::string rel = std::string(i < 10 ? "IMAGES/IM" : "IMAGES/SUB/IM") + std::to_string(1000 + i);
    fs::copy_file(files[std::size_t(i)], disc + "/" + rel);
    listed += " " + rel;
  }
  std::string out;
  ASSERT_EQ(test::run_command("cd " + disc + " && " + test::find_program("dcmmkdir") + " +I" + listed, &out), 0) << out;
  ASSERT_TRUE(fs::exists(disc + "/DICOMDIR"));
  // Eight more slices on the disc that no record names: a blind walk would take them.
  for (int i = 20; i < 28; ++i) fs::copy_file(files[std::size_t(i)], disc + "/IMAGES/X" + std::to_string(i));
  // Mounted with lower-case names, as many drivers show ISO 9660 discs.
  for (const std::string& dir : {disc + "/IMAGES/SUB", disc + "/IMAGES"})
    for (auto& e : std::vector<fs::directory_entry>(fs::directory_iterator(dir), fs::directory_iterator())) {
      std::string n = e.path().filename().string();
      std::transform(n.begin(), n.end(), n.begin(), ::tolower);
      fs::rename(e.path(), e.path().parent_path() / n);
    }
  fs::rename(disc + "/IMAGES", disc + "/images");

  auto s = store::StudyStore::open(config(tmp.file("store")));
  const dicomnet::ImportReport r = dicomnet::import_path(*s, disc);  // the folder: its DICOMDIR is used
  EXPECT_EQ(r.stored, 20);
  EXPECT_EQ(r.skipped, 0);
  EXPECT_EQ(s->series_by_uid(series_uid())->instance_count, 20);
  const auto again = dicomnet::import_path(*s, disc + "/DICOMDIR");
  EXPECT_EQ(again.duplicates, 20);
  EXPECT_EQ(again.stored, 0);
}

TEST(Import, FolderTreeWithSubfoldersSkipsWhatIsNotDicom) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  const auto files = test::series_files();
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string dir = tmp.file("usb/patient/" + std::string(i % 2 ? "a" : "b/c"));
    fs::create_directories(dir);
    fs::copy_file(files[i], dir + "/" + std::to_string(i));
  }
  std::ofstream(tmp.file("usb/README.TXT")) << "viewer on this stick";
  auto s = store::StudyStore::open(config(tmp.file("store")));
  const auto r = dicomnet::import_path(*s, tmp.file("usb"));
  EXPECT_EQ(r.stored, 28);
  EXPECT_EQ(r.skipped, 1);
  ASSERT_EQ(r.series.size(), 1u);
  EXPECT_EQ(r.series[0], series_uid());
  EXPECT_THAT(test::input_error_message([&] { dicomnet::import_path(*s, tmp.file("nothing")); }),
              HasSubstr("no such file"));
}

TEST(Import, WatchedFolderTakesFilesOnceWrittenOrMovedIn) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  auto s = store::StudyStore::open(config(tmp.file("store")));
  const std::string drop = tmp.file("drop");
  fs::create_directories(drop);
  const auto files = test::series_files();
  fs::copy_file(files[0], drop + "/before-start");  // dropped while nobody watched
  dicomnet::FolderWatcher w(*s, drop);
  w.start();
  for (std::size_t i = 1; i < files.size(); ++i) {
    if (i % 2) {
      fs::copy_file(files[i], drop + "/" + std::to_string(i));  // written in place (IN_CLOSE_WRITE)
    } else {
      fs::copy_file(files[i], drop + "/.partial" + std::to_string(i));  // a copier's temporary name, then renamed
      fs::rename(drop + "/.partial" + std::to_string(i), drop + "/" + std::to_string(i));
    }
  }
  for (int i = 0; i < 400 && !fs::is_empty(drop); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  w.stop();
  EXPECT_TRUE(fs::is_empty(drop));  // each file left the drop folder once it was in the store
  EXPECT_EQ(s->series_by_uid(series_uid())->instance_count, 28);
  EXPECT_EQ(w.imported(), 28);
}

}  // namespace
}  // namespace fdvr
