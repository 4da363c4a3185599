// The CPU's SIMD packet caster against the per-pixel reference caster (cast_ray), on phantoms and the shared
// scans, for every SIMD target Highway compiled that this machine runs. The packet caster differs from the
// reference only by the 16-bit volume and the direct table's bins (kernels/cpu_packet.h); the tolerances below
// bound that: per channel at most kMaxDiff at any pixel and an RMSE of at most kMaxRmse, and the same ray steps
// within kStepSlack (early termination may fall one step earlier or later on a few rays).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "kernels/cpu_packet.h"
#include "platform/error.h"
#include "render_helpers.h"

#if defined(FOCUSDVR_HAVE_HWY)
#include <hwy/targets.h>
#endif

namespace fdvr {
namespace {

// Built without Highway there is no packet caster: every frame is the reference caster's, nothing to compare.
#define SKIP_WITHOUT_PACKET_CASTER() \
  if (packet_caster_targets().empty()) GTEST_SKIP() << "built without Highway: no packet caster"

constexpr double kMaxDiff = 0.01;   // one image channel, any pixel (measured: at most 0.006)
constexpr double kMaxRmse = 0.0005;  // over RGB (measured: at most 0.00014)
constexpr double kStepSlack = 0.002;

double max_abs_diff(const Image& a, const Image& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const Vec4 &p = a.pixels[i], &q = b.pixels[i];
    m = std::max({m, double(std::fabs(p.x - q.x)), double(std::fabs(p.y - q.y)), double(std::fabs(p.z - q.z)),
                  double(std::fabs(p.w - q.w))});
  }
  return m;
}

// Renders the scene with the packet caster and with the reference caster and checks they agree.
void expect_agreement(const std::string& what, const test::Rendered& fast, const test::Rendered& ref) {
  ASSERT_EQ(fast.image.pixels.size(), ref.image.pixels.size()) << what;
  EXPECT_TRUE(test::all_finite(fast.image)) << what;
  std::fprintf(stderr, "%s: max %.5f rmse %.6f steps %.0f / %.0f\n", what.c_str(), max_abs_diff(fast.image, ref.image),
               test::rmse(fast.image, ref.image), double(fast.stats.steps), double(ref.stats.steps));
  EXPECT_LE(max_abs_diff(fast.image, ref.image), kMaxDiff) << what;
  EXPECT_LE(test::rmse(fast.image, ref.image), kMaxRmse) << what;
  const double s_fast = double(fast.stats.steps), s_ref = double(ref.stats.steps);
  EXPECT_NEAR(s_fast, s_ref, kStepSlack * s_ref + 2.0) << what << ": ray steps";
  // The comparison means something only if the reference drew something.
  double lit = 0.0;
  for (const Vec4& p : ref.image.pixels) lit += p.x + p.y + p.z;
  EXPECT_GT(lit, 0.01 * double(ref.image.pixels.size())) << what << ": the reference image is black";
}

void compare_scene(const std::string& what, const std::string& scene, std::vector<std::string> o) {
  test::Rendered fast = test::render_scene(scene, o);
  o.push_back("quality.cpu_caster=\"reference\"");
  test::Rendered ref = test::render_scene(scene, o);
  expect_agreement(what, fast, ref);
}

void compare_volume(const std::string& what, const Volume& v, const std::string& scene, std::vector<std::string> o) {
  test::Rendered fast = test::render_volume(v, scene, o);
  o.push_back("quality.cpu_caster=\"reference\"");
  test::Rendered ref = test::render_volume(v, scene, o);
  expect_agreement(what, fast, ref);
}

// Every case on the phantoms: skipping on and off, jitter off, crop and a clip plane, an image whose size is not a
// multiple of the packet, a camera inside the volume.
void phantom_cases() {
  const std::vector<std::vector<std::string>> cases = {
      {"effects.dof=\"off\""},
      {"effects.dof=\"off\"", "quality.empty_space_skipping=false"},
      {"effects.dof=\"off\"", "quality.jitter=false", "quality.step_mm=0.37"},
      {"effects.dof=\"off\"", "clip.crop_min=[0.2, 0.1, 0.3]", "clip.crop_max=[0.9, 0.8, 1.0]"},
      {"effects.dof=\"off\"", "quality.width=37", "quality.height=23", "quality.early_termination=0.9"},
      {"effects.dof=\"off\"", "camera.distance=20", "camera.fov=80"},
  };
  for (const auto& o : cases) {
    std::string name;
    for (const auto& s : o) name += s + " ";
    compare_scene("angiography phantom: " + name, test::kSmallAngio, o);
  }
  compare_volume("two blocks", test::two_blocks(), test::kTwoBlocksScene, {"effects.dof=\"off\""});
}

TEST(CpuPacketCaster, MatchesTheReferenceOnPhantoms) {
  SKIP_WITHOUT_PACKET_CASTER();
  phantom_cases();
}

// The packet caster must agree with the reference on every target this machine runs, not only the one the
// dispatcher picks (AVX-512 here; AVX2, SSE4, scalar or NEON elsewhere).
TEST(CpuPacketCaster, EveryCompiledTargetMatchesTheReference) {
  SKIP_WITHOUT_PACKET_CASTER();
#if defined(FOCUSDVR_HAVE_HWY)
  const std::vector<int64_t> targets = packet_caster_targets();
  ASSERT_FALSE(targets.empty());
  for (int64_t t : targets) {
    hwy::SetSupportedTargetsForTest(t);
    SCOPED_TRACE(hwy::TargetName(t));
    std::fprintf(stderr, "target %s\n", hwy::TargetName(t));
    EXPECT_EQ(packet_caster_target(), std::string(hwy::TargetName(t)));
    compare_scene("phantom", test::kSmallAngio, {"effects.dof=\"off\""});
    compare_scene("phantom, odd size, no skipping", test::kSmallAngio,
                  {"effects.dof=\"off\"", "quality.width=37", "quality.height=23",
                   "quality.empty_space_skipping=false"});
  }
  hwy::SetSupportedTargetsForTest(0);
#endif
}

// Skipping drops only samples the reference composites with opacity exactly 0; the direct table keeps those at 0
// too (DirectTable::build), so skipping never changes the packet caster's image either.
TEST(CpuPacketCaster, EmptySpaceSkippingNeverChangesItsImage) {
  SKIP_WITHOUT_PACKET_CASTER();
  for (std::vector<std::string> o : {std::vector<std::string>{"effects.dof=\"off\""},
                                     {"effects.dof=\"off\"", "clip.crop_min=[0.2, 0.1, 0.3]"}}) {
    test::Rendered on = test::render_scene(test::kSmallAngio, o);
    o.push_back("quality.empty_space_skipping=false");
    test::Rendered off = test::render_scene(test::kSmallAngio, o);
    EXPECT_TRUE(test::bit_identical(on.image, off.image)) << o.back();
    EXPECT_LT(on.stats.steps, off.stats.steps * 3 / 4);
  }
}

// The scene key that selects the caster: the reference renders the reference path's image, a typo is an error
// naming the key.
TEST(CpuPacketCaster, SceneKeySelectsTheCaster) {
  SKIP_WITHOUT_PACKET_CASTER();
  Scene s = parse_scene_text(std::string(test::kSmallAngio) + "", "t");
  EXPECT_EQ(s.quality.cpu_caster, "simd");
  try {
    parse_scene_text(apply_overrides(test::kSmallAngio, {"quality.cpu_caster=\"fast\""}), "t");
    ADD_FAILURE() << "an unknown caster must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quality.cpu_caster"), std::string::npos) << e.what();
  }
  const std::vector<std::string> o = {"effects.dof=\"off\"", "quality.cpu_caster=\"reference\""};
  test::Rendered a = test::render_scene(test::kSmallAngio, o), b = test::render_scene(test::kSmallAngio, o);
  EXPECT_TRUE(test::bit_identical(a.image, b.image));
  EXPECT_TRUE(a.params.cpu_reference_path);
  EXPECT_FALSE(test::bit_identical(a.image, test::render_scene(test::kSmallAngio, {"effects.dof=\"off\""}).image))
      << "the key must change the caster (the packet caster's 16-bit quantization shows in the last bits)";
}

// A transfer table baked over a narrower range than the volume's values has entries finer than the direct table's
// bins over the volume's range: the reference caster must render such a frame (bit-identical to asking for it).
TEST(CpuPacketCaster, FallsBackWhereItsBinsWouldBeCoarserThanTheTable) {
  SKIP_WITHOUT_PACKET_CASTER();
  Volume v = test::two_blocks();  // values in [-1.4, 2.4]: bins of 9.3e-4
  Scene s = parse_scene_text(apply_overrides(test::kTwoBlocksScene, {"effects.dof=\"off\""}), "t");
  const RenderParams p = build_render_params(s, v);
  auto both = [&](const TransferTable& t, Image& fast, Image& ref) {
    auto r = make_renderer(Backend::Cpu);
    r->set_volume(v);
    r->set_transfer(t);
    r->render(p, false);
    r->read_image(fast);
    RenderParams q = p;
    q.cpu_reference_path = true;
    r->render(q, false);
    r->read_image(ref);
  };
  Image fast, ref;
  both(bake(s.tf, -1.5f, 2.5f, 4096), fast, ref);  // entries of 9.8e-4: the packet caster renders
  EXPECT_FALSE(test::bit_identical(fast, ref));
  EXPECT_LE(max_abs_diff(fast, ref), kMaxDiff);
  both(bake(s.tf, -1.5f, -0.5f, 4096), fast, ref);  // entries of 2.4e-4: finer than the bins, reference caster
  EXPECT_TRUE(test::bit_identical(fast, ref));
}

// The scans the CPU-vs-VTK comparison uses, with the bench's transfer functions, at 0.5 mm.
std::string bench_scene(const std::string& name) {
  std::ifstream f(std::string(FOCUSDVR_SOURCE_DIR) + "/app/bench/scenes/" + name + ".toml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(CpuPacketCaster, MatchesTheReferenceOnTheSharedScans) {
  SKIP_WITHOUT_PACKET_CASTER();
  for (const std::string name : {"engine", "ct-angio-avm"}) {
    const std::string path = std::string(FOCUSDVR_SHARED_DATA) + "/nifti/" + name + ".nii.gz";
    if (!std::ifstream(path)) GTEST_SKIP() << path << " not found";
    const std::string scene = bench_scene(name);
    ASSERT_FALSE(scene.empty());
    const std::vector<std::string> o = {"volume.source=\"" + path + "\"", "effects.dof=\"off\"",
                                        "quality.samples_per_ray=0", "quality.step_mm=0.5", "quality.width=128",
                                        "quality.height=128"};
    compare_scene(name, scene, o);
  }
}

}  // namespace
}  // namespace fdvr
