// The real-CT demo study (config/studies/demo-real-ct.toml) on the shared scans: the file loads and its scenes
// match the methods; each abnormal case's mark is where the case's camera puts it on screen and the finding
// is rendered under it (the kiosk's own pick, checked against the voxels read independently); every case
// renders without NaN; a scripted kiosk session scores clicks at the marks as correct; a copy whose scans cannot
// be found is refused before a session starts.
// Tests that need the scans skip with a reason when ../shared/data is absent.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "app/kiosk/study_pick.h"
#include "app/kiosk/study_scene_toml.h"
#include "app/scene/scene.h"
#include "app/scene/scene_build.h"
#include "app/study/study_db.h"
#include "app/study/study_file.h"
#include "child_process.h"
#include "kernels/renderer.h"

namespace fdvr {
namespace {

using ::testing::HasSubstr;
using study::Case;
using study::Study;

const std::string kStudy = std::string(FOCUSDVR_SOURCE_DIR) + "/config/studies/demo-real-ct.toml";
const std::string kShared = FOCUSDVR_SHARED_DATA;

bool have_scans() {
  return std::filesystem::exists(kShared + "/nifti/ct-angio-avm.nii.gz") &&
         std::filesystem::exists(kShared + "/nifti/ct-head-pitch.nii.gz");
}
#define SKIP_WITHOUT_SCANS() \
  if (!have_scans()) GTEST_SKIP() << "the shared scans are not at " << kShared << " (FOCUSDVR_SHARED_DATA)"

// The case's scene as the kiosk shows it (app/kiosk/study_mode.cpp): relative paths against the study file,
// no TFBB blur levels without TFBB.
Scene kiosk_scene(const Case& c, int size) {
  Scene s = parse_scene_text(c.scene_toml, kStudy);
  if (!s.effects.tfbb)
    for (Material& m : s.tf.materials) m.blur = 1;
  s.quality.width = s.quality.height = size;
  return s;
}

// One load per scan for the whole suite (the AVM CTA is 9.5 M voxels).
const Volume& volume_of(const Scene& s) {
  static std::map<std::string, std::unique_ptr<Volume>> cache;
  auto& v = cache[s.volume.source];
  if (!v) v = std::make_unique<Volume>(load_scene_volume(s));
  return *v;
}

// Independent of the renderer: the voxel value at a patient point, trilinear, through the inverse of the
// volume's index_to_patient (Cramer's rule in double).
double value_at(const Volume& v, const std::array<double, 3>& x) {
  double a[3][3], inv[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a[r][c] = v.index_to_patient.A.m[r][c];
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;  // adjugate: transposed cofactors
    }
  const double d[3] = {x[0] - v.index_to_patient.t.x, x[1] - v.index_to_patient.t.y, x[2] - v.index_to_patient.t.z};
  double ijk[3];
  for (int r = 0; r < 3; ++r) ijk[r] = inv[r][0] * d[0] + inv[r][1] * d[1] + inv[r][2] * d[2];
  const int n[3] = {v.dims.x, v.dims.y, v.dims.z};
  int i0[3];
  double f[3];
  for (int k = 0; k < 3; ++k) {
    if (!(ijk[k] >= 0 && ijk[k] <= n[k] - 1)) return 0;  // outside: air
    i0[k] = std::min(int(ijk[k]), n[k] - 2);
    f[k] = ijk[k] - i0[k];
  }
  double s = 0;
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    s += (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]) *
         v.at(i0[0] + di, i0[1] + dj, i0[2] + dk);
  }
  return s;
}

double dist(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

TEST(RealCtStudy, LoadsAndItsScenesMatchTheMethods) {
  const Study s = study::load_study(kStudy);  // strict parser: any bad key or value throws
  EXPECT_EQ(s.name, "demo-real-ct");
  ASSERT_EQ(s.cases.size(), 35u);
  std::set<std::string> methods, sources;
  std::map<std::string, int> abnormal_per_method, normal_per_method;
  int interactive = 0;
  for (const Case& c : s.cases) {
    const std::string code = to_string(c.method);
    methods.insert(code);
    (c.abnormal ? abnormal_per_method : normal_per_method)[code] += 1;
    interactive += c.trial == study::TrialType::Interactive;
    const Scene sc = kiosk_scene(c, 64);
    sources.insert(std::filesystem::path(sc.volume.source).filename().string());
    // The scans by their path relative to the repository root, never a copy.
    EXPECT_EQ(sc.volume.source_written.rfind("../../../shared/data/nifti/", 0), 0u) << c.id;
    EXPECT_EQ(std::filesystem::path(sc.volume.source).lexically_normal(),
              (std::filesystem::path(FOCUSDVR_SOURCE_DIR) / ".." / "shared/data/nifti" /
               std::filesystem::path(sc.volume.source).filename()).lexically_normal()) << c.id;
    // What the reader sees is the method the file declares.
    EXPECT_EQ(method_code_of(sc), code) << c.id;
    if (c.abnormal) {
      // The expert's mark is the orbit camera's target: the finding is at the image centre.
      ASSERT_TRUE(c.mark.has_value()) << c.id;
      EXPECT_EQ(c.mark->screen.u, 0.5) << c.id;
      EXPECT_EQ(c.mark->screen.v, 0.5) << c.id;
      ASSERT_TRUE(sc.camera.target.has_value()) << c.id;
      EXPECT_NEAR(sc.camera.target->x, c.mark->patient_mm[0], 1e-4) << c.id;
      EXPECT_NEAR(sc.camera.target->y, c.mark->patient_mm[1], 1e-4) << c.id;
      EXPECT_NEAR(sc.camera.target->z, c.mark->patient_mm[2], 1e-4) << c.id;
    }
  }
  for (const study::MethodCode& m : study::thesis_methods()) {
    EXPECT_TRUE(methods.count(to_string(m))) << to_string(m);
    EXPECT_GT(abnormal_per_method[to_string(m)], 0) << to_string(m);
    EXPECT_GT(normal_per_method[to_string(m)], 0) << to_string(m);
  }
  EXPECT_EQ(sources, (std::set<std::string>{"ct-angio-avm.nii.gz", "ct-head-pitch.nii.gz"}));
  EXPECT_EQ(interactive, 7);
}

// The ground truth the file's header states, read from the voxels: the AVM mark sits in a dense vessel tangle
// and the normal cases' target in the other hemisphere does not; the "right" orbit is at patient x < 0 (LPS)
// and the "left" one at x > 0, both openings (no bone at the mark).
TEST(RealCtStudy, GroundTruthHoldsInTheVoxels) {
  SKIP_WITHOUT_SCANS();
  const Study s = study::load_study(kStudy);
  auto vessel_fraction = [](const Volume& v, const std::array<double, 3>& c, double r) {
    int in = 0, n = 0;
    for (double dx = -r; dx <= r; dx += 1)
      for (double dy = -r; dy <= r; dy += 1)
        for (double dz = -r; dz <= r; dz += 1) {
          if (dx * dx + dy * dy + dz * dz > r * r) continue;
          ++n;
          in += value_at(v, {c[0] + dx, c[1] + dy, c[2] + dz}) > 150;  // contrast-filled lumen (header)
        }
    return double(in) / n;
  };
  int checked = 0;
  for (const Case& c : s.cases) {
    const Scene sc = kiosk_scene(c, 64);
    const Volume& v = volume_of(sc);
    const std::array<double, 3> target{sc.camera.target->x, sc.camera.target->y, sc.camera.target->z};
    if (c.id.rfind("avm", 0) == 0) {
      const double f = vessel_fraction(v, target, 10);
      if (c.abnormal) EXPECT_GT(f, 0.4) << c.id;   // the nidus: about half the sphere is vessel
      else EXPECT_LT(f, 0.2) << c.id;              // normal cortical vessels
    } else {
      EXPECT_EQ(c.id.rfind("orbit-", 0), 0u) << c.id;
      EXPECT_EQ(c.abnormal, target[0] < 0) << c.id << ": 'yes' cases are the right orbit (LPS x < 0)";
      EXPECT_LT(value_at(v, target), 215) << c.id << ": the mark is in the orbit's opening, not on bone";
    }
    ++checked;
  }
  EXPECT_EQ(checked, 35);
}

// For each abnormal case: the mark's patient point projects to its screen mark with the case's camera, the
// camera is where the scene format says (SCENE.md: yaw = pitch = 0 looks from anterior, yaw 90 from the
// patient's right, i.e. LPS -x), and the kiosk's pick at the screen mark lands on opaque tissue near the mark.
TEST(RealCtStudy, AbnormalMarksAreUnderTheFindingAsRendered) {
  SKIP_WITHOUT_SCANS();
  const Study s = study::load_study(kStudy);
  constexpr int kSize = 160;
  // Orbit cases: a ring just outside the opening (about 40 mm across, a quarter of the 161 mm wide view).
  constexpr double kRing = 0.16;
  int checked = 0;
  for (const Case& c : s.cases) {
    if (!c.abnormal) continue;
    const Scene sc = kiosk_scene(c, kSize);
    const Volume& v = volume_of(sc);
    const RenderParams p = build_render_params(sc, v);
    const TransferTable t = build_transfer_table(sc, v);
    const Camera& cam = p.camera;
    const std::array<double, 3> mark = c.mark->patient_mm;
    // The camera from the documented orbit convention, computed here.
    const double yaw = sc.camera.yaw_deg * M_PI / 180, pitch = sc.camera.pitch_deg * M_PI / 180;
    const double dist_mm = *sc.camera.distance_mm;
    const double expect[3] = {mark[0] - dist_mm * std::sin(yaw) * std::cos(pitch),
                              mark[1] - dist_mm * std::cos(yaw) * std::cos(pitch), mark[2] + dist_mm * std::sin(pitch)};
    EXPECT_NEAR(cam.position.x, expect[0], 1e-3 * dist_mm) << c.id;
    EXPECT_NEAR(cam.position.y, expect[1], 1e-3 * dist_mm) << c.id;
    EXPECT_NEAR(cam.position.z, expect[2], 1e-3 * dist_mm) << c.id;
    // Pinhole projection of the mark with the camera's vectors.
    const Vec3 d{float(mark[0]) - cam.position.x, float(mark[1]) - cam.position.y, float(mark[2]) - cam.position.z};
    const double depth = dot(d, cam.forward);
    ASSERT_GT(depth, 0) << c.id;
    const double px = dot(d, cam.right) / (depth * cam.pixel_pitch) + 0.5 * cam.width;
    const double py = 0.5 * cam.height - dot(d, cam.up) / (depth * cam.pixel_pitch);
    EXPECT_NEAR(px, c.mark->screen.u * kSize, 1.5) << c.id;
    EXPECT_NEAR(py, c.mark->screen.v * kSize, 1.5) << c.id;
    // The click at the screen mark, as the kiosk picks it.
    const StudyPick k = pick_patient_point(p, v, t, c.mark->screen.u, c.mark->screen.v);
    ASSERT_TRUE(k.patient_mm) << c.id << ": the ray through the mark stays transparent";
    const double off = dist(*k.patient_mm, mark);
    const double value = value_at(v, *k.patient_mm);
    if (c.tolerance_unit == study::ToleranceUnit::Millimetres) {
      // AVM: the visible surface under the mark is a vessel of the nidus, inside the tolerance sphere, so a
      // reader's click there is a correct marking.
      EXPECT_LT(off, 0.5 * c.tolerance_diameter) << c.id;
      EXPECT_GT(value, 110) << c.id << ": the picked point is not contrast-filled lumen";
    } else {
      // Orbit (the right one: "yes" cases): the mark is in an opening ringed by bone. The ray through it goes
      // deep into the socket (to the orbit's wall, or past a thin wall or fissure into the skull), while picks
      // just beyond the orbit's radius towards the nose, above and below meet the rim and face well in front
      // of it. (Not the lateral side: the views turn towards it, so that ray grazes past the lateral rim.)
      (void)off;
      EXPECT_GT(k.depth_mm, depth + 12) << c.id << ": the ray through the mark does not enter a socket";
      EXPECT_GT(value, 200) << c.id << ": the picked point is not bone";
      for (const auto& uv : {std::array<double, 2>{0.5 + kRing, 0.5}, {0.5, 0.5 - kRing}, {0.5, 0.5 + kRing}}) {
        const StudyPick rim = pick_patient_point(p, v, t, uv[0], uv[1]);
        ASSERT_TRUE(rim.patient_mm) << c.id << " at " << uv[0] << "," << uv[1];
        EXPECT_LT(rim.depth_mm, k.depth_mm - 10) << c.id << " at " << uv[0] << "," << uv[1] << " (mark depth "
                                                 << depth << ")";
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, 21);
}

TEST(RealCtStudy, EveryCaseRendersWithoutNan) {
  SKIP_WITHOUT_SCANS();
  const Study s = study::load_study(kStudy);
  auto r = make_renderer(Backend::Cpu);
  for (const Case& c : s.cases) {
    const Scene sc = kiosk_scene(c, 24);
    const Volume& v = volume_of(sc);
    r->set_volume(v);
    r->set_transfer(build_transfer_table(sc, v));
    RenderParams p = build_render_params(sc, v);
    r->render(p, false);
    Image img;
    r->read_image(img);
    ASSERT_EQ(img.width, 24) << c.id;
    int finite = 0, lit = 0;
    for (const Vec4& q : img.pixels) {
      finite += std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
      lit += q.w > 0.5f;
    }
    EXPECT_EQ(finite, 24 * 24) << c.id;
    EXPECT_GT(lit, 24 * 24 / 4) << c.id << ": the case shows almost nothing";  // the finding fills the view
  }
}

// End to end in the kiosk: a reader who answers "yes" and clicks the screen mark of an AVM case and of a
// right-orbit case gets a correct marking for both (the AVM by the picked surface point's distance in mm, the
// orbit by the screen distance). Two cases of the study file, their scans by absolute path, a small window.
TEST(RealCtStudy, KioskScoresAClickAtTheMarkAsCorrect) {
  SKIP_WITHOUT_SCANS();
  std::ifstream in(kStudy);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  const size_t first = text.find("[[case]]");
  std::string out = text.substr(0, first);
  out.replace(out.find("name = \"demo-real-ct\""), 21, "name = \"two-real-cases\"");
  for (const std::string id : {"avm-ff-ncc", "orbit-right-ff-ncc"}) {
    const size_t at = text.rfind("[[case]]", text.find("id = \"" + id + "\""));
    const size_t end = text.find("[[case]]", at + 8);
    out += text.substr(at, end == std::string::npos ? std::string::npos : end - at);
  }
  for (size_t p; (p = out.find("../../../shared/data/")) != std::string::npos;) out.replace(p, 21, kShared + "/");
  const std::string dir = testing::temp_dir("real_ct_clicks");
  std::ofstream(dir + "/two.toml") << out;
  std::ofstream(dir + "/k.toml") << "[render]\nrefine_frames = 4\n";
  const std::string one =
      "converged study.show trigger\nconverged study.yes trigger\nconverged study.pointer_u set 0.5\n"
      "+0 study.pointer_v set 0.5\n+100 study.click trigger\n";
  std::ofstream(dir + "/s.script") << one << "+300 study.pointer_u add 0\n" << one;
  const std::string log = dir + "/log.txt";
  testing::Child k = testing::spawn({FOCUSDVR_KIOSK_BIN, "--config", dir + "/k.toml", "--display", "headless", "--size",
                                     "320x200", "--study", dir + "/two.toml", "--reader", "r1", "--script",
                                     dir + "/s.script"},
                                    log);
  const int rc = testing::wait_for(k, 300);
  const std::string text_log = testing::read_file(log);
  if (rc == 1 && text_log.find("headless display:") != std::string::npos)
    GTEST_SKIP() << "no headless EGL here (Mesa surfaceless or device platform): " << text_log;
  ASSERT_EQ(rc, 0) << text_log;
  study::StudyDb db(study::default_database_path(dir + "/two.toml"));
  const auto trials = db.trials("two-real-cases");
  ASSERT_EQ(trials.size(), 2u) << text_log;
  for (const auto& t : trials) {
    EXPECT_EQ(t.final_answer, study::Answer::Yes) << t.case_id;
    ASSERT_TRUE(t.click) << t.case_id;
    EXPECT_TRUE(t.marking_correct) << t.case_id << ": normalized distance "
                                   << (t.normalized_distance ? *t.normalized_distance : -1);
    ASSERT_TRUE(t.normalized_distance) << t.case_id;
    EXPECT_LT(*t.normalized_distance, 1.0) << t.case_id;
  }
}

// Without its scans (here: a copy of the file where the relative paths lead nowhere) the kiosk refuses the
// study before a session starts, naming the missing files, and writes no database.
TEST(RealCtStudy, KioskRefusesTheStudyWhenItsScansAreMissing) {
  const std::string dir = testing::temp_dir("real_ct_missing");
  std::filesystem::copy_file(kStudy, dir + "/demo-real-ct.toml");
  if (std::filesystem::exists(dir + "/../../../shared/data/nifti/ct-angio-avm.nii.gz"))
    GTEST_SKIP() << "the temporary folder has the scans beside it";
  const std::string log = dir + "/log.txt";
  testing::Child k = testing::spawn({FOCUSDVR_KIOSK_BIN, "--display", "headless", "--size", "64x48", "--study",
                                     dir + "/demo-real-ct.toml", "--reader", "r1"},
                                    log);
  const int rc = testing::wait_for(k, 60);
  const std::string text = testing::read_file(log);
  if (rc == 1 && text.find("headless display:") != std::string::npos)
    GTEST_SKIP() << "no headless EGL here (Mesa surfaceless or device platform): " << text;
  EXPECT_EQ(rc, 2) << text;
  EXPECT_THAT(text, HasSubstr("35 of 35 cases need a volume that does not exist"));
  EXPECT_THAT(text, HasSubstr("ct-angio-avm.nii.gz"));
  EXPECT_THAT(text, HasSubstr("ct-head-pitch.nii.gz"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/demo-real-ct.db"));
}

}  // namespace
}  // namespace fdvr
