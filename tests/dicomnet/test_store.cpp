// The study store on its own (no network): index rebuilt from the files, duplicates, settle time, quota purging,
// the once-at-arrival parse against the loader reading the files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "platform/store/instance_header.h"
#include "platform/store/study_store.h"
#include "test_dicom_util.h"
#include "test_io_util.h"

namespace fdvr::store {
namespace {

namespace fs = std::filesystem;

#define SKIP_WITHOUT_SERIES() \
  if (test::series_files().size() != 28) GTEST_SKIP() << "shared DICOM series absent"

StoreConfig config(const std::string& root) {
  StoreConfig c;
  c.root = root;
  c.settle_s = 3600;  // tests say when a series is ready
  c.keep_free_bytes = 0;
  return c;
}

int import_all(StudyStore& s, const std::vector<std::string>& files) {
  int n = 0;
  for (const auto& f : files) n += s.add_file(meta_from_file(f), f) == AddResult::Stored;
  return n;
}

std::size_t dcm_files_under(const std::string& dir) {
  std::size_t n = 0;
  for (auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".dcm") ++n;
  return n;
}

TEST(StudyStore, FolderIsPrivateAndIndexIsRebuiltFromTheFiles) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  const std::string root = tmp.file("store");
  const auto files = test::series_files();
  std::string series_uid;
  {
    auto s = StudyStore::open(config(root));
    EXPECT_EQ(import_all(*s, files), 28);
    series_uid = meta_from_file(files[0]).series_uid;
  }
  struct stat st {};
  ASSERT_EQ(::stat(root.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  for (const char* tail : {"", "-wal", "-shm"}) fs::remove(root + "/index.db" + tail);
  auto s = StudyStore::open(config(root));  // no index: rebuilt from the files
  auto info = s->series_by_uid(series_uid);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->instance_count, 28);
  EXPECT_EQ(info->modality, "CT");
  EXPECT_EQ(info->body_part, "HEAD");
  ASSERT_EQ(s->studies().size(), 1u);
  EXPECT_EQ(s->studies()[0].description, "HEAD");
  EXPECT_TRUE(s->studies()[0].patient_id.empty());  // not without read_patient_identity
  // A corrupt index is rebuilt too.
  s.reset();
  std::ofstream(root + "/index.db", std::ios::trunc) << "not a database at all, just garbage bytes";
  for (const char* tail : {"-wal", "-shm"}) fs::remove(root + "/index.db" + tail);
  s = StudyStore::open(config(root));
  EXPECT_EQ(s->series_by_uid(series_uid)->instance_count, 28);
}

TEST(StudyStore, DuplicateIsStoredOnceAndPartialFilesNeverCount) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  const std::string root = tmp.file("store");
  const auto files = test::series_files();
  {
    auto s = StudyStore::open(config(root));
    EXPECT_EQ(s->add_file(meta_from_file(files[0]), files[0]), AddResult::Stored);
    EXPECT_EQ(s->add_file(meta_from_file(files[0]), files[0]), AddResult::Duplicate);
    EXPECT_EQ(dcm_files_under(root), 1u);
  }
  // What a transfer killed mid-write leaves: a .part in incoming/. It is removed at open, never indexed.
  std::ofstream(root + "/incoming/12345.part") << std::string(1000, 'x');
  auto s = StudyStore::open(config(root));
  EXPECT_FALSE(fs::exists(root + "/incoming/12345.part"));
  EXPECT_EQ(s->series_by_uid(meta_from_file(files[0]).series_uid)->instance_count, 1);
}

TEST(StudyStore, SeriesIsReceivingThenReadyAfterTheSettleTime) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  StoreConfig c = config(tmp.file("store"));
  c.settle_s = 0.3;
  auto s = StudyStore::open(c);
  const auto files = test::series_files();
  std::vector<std::string> became_ready;
  s->on_ready([&](const SeriesInfo& i) { became_ready.push_back(i.series_uid); });
  import_all(*s, {files[0], files[1], files[2]});
  const std::string uid = meta_from_file(files[0]).series_uid;
  auto i = s->series_by_uid(uid);
  EXPECT_EQ(i->state, SeriesState::Receiving);
  EXPECT_EQ(i->instance_count, 3);
  EXPECT_TRUE(s->update_states().empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(s->update_states(), std::vector<std::string>{uid});
  EXPECT_EQ(became_ready, std::vector<std::string>{uid});
  EXPECT_EQ(s->series_by_uid(uid)->state, SeriesState::Ready);
  import_all(*s, {files[3]});  // a late instance: receiving again
  EXPECT_EQ(s->series_by_uid(uid)->state, SeriesState::Receiving);
  EXPECT_TRUE(s->mark_ready(uid));  // asked explicitly
  EXPECT_EQ(s->series_by_uid(uid)->state, SeriesState::Ready);
  EXPECT_FALSE(s->mark_ready("1.2.3.4"));
}

// Studies made from one real file under new UIDs (the store files bytes under the UIDs it is given).
InstanceMeta fake(const std::string& study, int k) {
  InstanceMeta m;
  m.study_uid = study;
  m.series_uid = study + ".1";
  m.sop_instance_uid = study + ".1." + std::to_string(k);
  m.modality = "CT";
  return m;
}

TEST(StudyStore, QuotaPurgesTheLeastRecentlyUsedStudyNeverTheOpenOne) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  StoreConfig c = config(tmp.file("store"));
  const std::string file = test::series_files()[0];
  const auto size = fs::file_size(file);
  c.quota_bytes = 2 * size + size / 2;  // room for two instances
  auto s = StudyStore::open(c);
  ASSERT_EQ(s->add_file(fake("1.2.9.1", 1), file), AddResult::Stored);
  ASSERT_EQ(s->add_file(fake("1.2.9.2", 1), file), AddResult::Stored);
  s->mark_viewed("1.2.9.1");  // A viewed first ...
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  s->mark_viewed("1.2.9.2");  // ... then B
  s->set_open("1.2.9.1");     // A is on screen
  ASSERT_EQ(s->add_file(fake("1.2.9.3", 1), file), AddResult::Stored);  // B goes, not A (open)
  EXPECT_TRUE(s->study_by_uid("1.2.9.1").has_value());
  EXPECT_FALSE(s->study_by_uid("1.2.9.2").has_value());
  EXPECT_TRUE(s->study_by_uid("1.2.9.3").has_value());
  EXPECT_TRUE(s->study_by_uid("1.2.9.1")->open);
  EXPECT_FALSE(fs::exists(c.root + "/studies/1.2.9.2"));
  // Nothing purgeable (A open, C receiving this instance): refused, nothing lost.
  EXPECT_EQ(s->add_file(fake("1.2.9.3", 2), file), AddResult::OutOfResources);
  EXPECT_EQ(s->series_by_uid("1.2.9.1.1")->instance_count, 1);
  EXPECT_EQ(s->series_by_uid("1.2.9.3.1")->instance_count, 1);
  EXPECT_LE(s->total_bytes(), c.quota_bytes);
  EXPECT_FALSE(s->remove_study("1.2.9.1"));  // open: kept
  s->set_open("");
  EXPECT_TRUE(s->remove_study("1.2.9.1"));
}

TEST(StudyStore, InvalidUidsAreRefused) {
  test::TempDir tmp;
  auto s = StudyStore::open(config(tmp.file("store")));
  InstanceMeta m = fake("1.2.9.1", 1);
  m.series_uid = "../../etc";
  EXPECT_EQ(s->add_instance(m, "x"), AddResult::Invalid);
  EXPECT_FALSE(valid_uid("1..2"));
  EXPECT_FALSE(valid_uid(std::string(65, '1')));
  EXPECT_TRUE(valid_uid("1.2.840.10008.1.2"));
}

// The fast path (the parse kept from arrival) against the slow reference (the loader on the series' files).
TEST(StudyStore, OpeningAReadySeriesReadsTheParseFromArrivalWithTheSameVoxels) {
  SKIP_WITHOUT_SERIES();
  test::TempDir tmp;
  auto s = StudyStore::open(config(tmp.file("store")));
  import_all(*s, test::series_files());
  const std::string uid = meta_from_file(test::series_files()[0]).series_uid;
  ASSERT_TRUE(s->mark_ready(uid));
  const Volume reference = load_volume(s->series_by_uid(uid)->folder);
  ASSERT_TRUE(parse_once(*s, *s->series_by_uid(uid)));
  EXPECT_TRUE(fs::exists(s->config().root + "/cache/" + uid + ".vol"));
  std::vector<double> progress;
  const Volume fast = s->load_series(uid, {}, [&](double f) { progress.push_back(f); });
  EXPECT_EQ(fast.source, reference.source);
  EXPECT_EQ(fast.units, "HU");
  EXPECT_EQ(fast.series_uid, uid);
  ASSERT_EQ(fast.dims.x, reference.dims.x);
  ASSERT_EQ(fast.dims.y, reference.dims.y);
  ASSERT_EQ(fast.dims.z, reference.dims.z);
  EXPECT_TRUE(fast.voxels == reference.voxels);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(fast.index_to_patient.A.m[r][c], reference.index_to_patient.A.m[r][c], 1e-4);
    EXPECT_NEAR(fast.index_to_patient.t[r], reference.index_to_patient.t[r], 1e-3);
  }
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back(), 1.0);
}

// The cache file itself: int16 when the values allow it, float32 otherwise, same grid either way; damage is refused.
TEST(StudyStore, VolumeCacheKeepsVoxelsGridAndUnits) {
  test::TempDir tmp;
  Volume v;
  v.dims = {3, 2, 2};
  v.index_to_patient.A = Mat3{{{0.5f, 0, 0.1f}, {0, 0.7f, 0}, {0, 0.2f, 2.5f}}};
  v.index_to_patient.t = {-10.25f, 3.5f, 99.125f};
  v.units = "HU";
  v.modality = "CT";
  v.voxels = {-1024, 0, 1, 2, 3000, -5, 7, 8, 9, 10, 11, 12};
  std::uintmax_t int16_size = 0;
  for (const bool integral : {true, false}) {
    if (!integral) v.voxels[4] = 3000.5f;
    const std::string f = tmp.file(integral ? "a.vol" : "b.vol");
    write_volume_cache(v, f);
    if (integral) int16_size = fs::file_size(f);
    else EXPECT_EQ(fs::file_size(f), int16_size + 12 * 2 + 2);  // 2 bytes a voxel more ("float32" vs "int16")
    const Volume r = read_volume_cache(f);
    EXPECT_TRUE(r.voxels == v.voxels);
    EXPECT_EQ(r.units, "HU");
    EXPECT_EQ(r.modality, "CT");
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(r.index_to_patient.t[i], v.index_to_patient.t[i]);
      for (int j = 0; j < 3; ++j) EXPECT_EQ(r.index_to_patient.A.m[i][j], v.index_to_patient.A.m[i][j]);
    }
    fs::resize_file(f, fs::file_size(f) - 3);
    EXPECT_THAT(test::input_error_message([&] { read_volume_cache(f); }), ::testing::HasSubstr("truncated"));
  }
}

// The cache of a large series reports its progress while it is read, 0 to 1 in order (the bar of a 500-slice open).
TEST(StudyStore, VolumeCacheReportsItsProgressWhileItReads) {
  test::TempDir tmp;
  Volume v;
  v.dims = {256, 256, 100};  // 6.5 Mi voxels: several read chunks
  v.voxels.resize(v.voxel_count());
  for (std::size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = float(int(i % 4000) - 1024);
  v.units = "HU";
  const std::string f = tmp.file("big.vol");
  write_volume_cache(v, f);
  std::vector<double> seen;
  const Volume r = read_volume_cache(f, [&](double x) { seen.push_back(x); });
  EXPECT_TRUE(r.voxels == v.voxels);
  ASSERT_GE(seen.size(), 3u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_GT(seen.front(), 0.0);
  EXPECT_LT(seen.front(), 1.0);
  EXPECT_EQ(seen.back(), 1.0);
}

}  // namespace
}  // namespace fdvr::store
