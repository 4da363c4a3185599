// CPU and CUDA render the same image for the same scene and seeds. Runs where a CUDA device is present (the
// device machine); skips with the reason elsewhere (CI has no GPU).
#include <gtest/gtest.h>

#include <cstdio>

#include "render_helpers.h"

namespace fdvr {
namespace {

struct Diff {
  double mean[3], max[3];
};

Diff compare(const Image& a, const Image& b) {
  Diff d{};
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const float pa[3] = {a.pixels[i].x, a.pixels[i].y, a.pixels[i].z};
    const float pb[3] = {b.pixels[i].x, b.pixels[i].y, b.pixels[i].z};
    for (int c = 0; c < 3; ++c) {
      double e = std::fabs(double(pa[c]) - double(pb[c]));
      d.mean[c] += e;
      d.max[c] = std::max(d.max[c], e);
    }
  }
  for (double& m : d.mean) m /= double(a.pixels.size());
  return d;
}

// GTEST_SKIP only leaves the function it is written in, so each test calls it itself with this reason.
std::string cuda_missing() {
  std::string why;
  return cuda_backend_available(&why) ? std::string() : "no CUDA backend: " + why;
}

// The 3D texture's trilinear weights have 8 fractional bits (CUDA programming guide, texture fetching), so
// GPU samples differ from the CPU's exact trilinear by up to 1/256 of a voxel step in value. Through a TF ramp
// that moves opacity, and where a sample sits on a blur-level boundary it can round to the neighbouring kernel
// size. Measured on an H100: mean |diff| <= 1e-4 per channel, max <= 0.06 without FBCC; discrete chroma coding
// turns a level flip (1 <-> 2) into a full colour change, so its max is allowed to be larger.
constexpr double kMeanTolerance = 1e-3, kMaxTolerance = 0.08, kMaxToleranceFbcc = 0.2;

void expect_agree(const char* name, const std::string& scene, const std::vector<std::string>& o,
                  double max_tolerance = kMaxTolerance) {
  test::Rendered cpu = test::render_scene(scene, o, Backend::Cpu);
  test::Rendered gpu = test::render_scene(scene, o, Backend::Cuda);
  ASSERT_TRUE(test::all_finite(gpu.image));
  Diff d = compare(cpu.image, gpu.image);
  std::printf("[cpu-vs-cuda] %-28s mean |diff| r,g,b = %.2e %.2e %.2e   max = %.3f %.3f %.3f\n", name, d.mean[0],
              d.mean[1], d.mean[2], d.max[0], d.max[1], d.max[2]);
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(d.mean[c], kMeanTolerance) << name << " channel " << c;
    EXPECT_LT(d.max[c], max_tolerance) << name << " channel " << c;
  }
}

TEST(CpuVsCuda, FullFocusAndEveryBlurMode) {
  if (std::string why = cuda_missing(); !why.empty()) GTEST_SKIP() << why;
  const std::string s = test::kSmallAngio;
  expect_agree("full focus", s, {"quality.width=128", "quality.height=128"});
  expect_agree("full focus + shading", s, {"quality.width=128", "quality.height=128", "effects.shading=true"});
  for (const char* m :
       {"stochastic", "random", "stochastic-no-reflection", "full-kernel", "stochastic-coherent", "prefiltered"})
    expect_agree(m, s, {"quality.width=96", "quality.height=96", std::string("effects.dof=\"") + m + "\""});
  expect_agree("dof+tfbb+fbcc", s, {"quality.width=96", "quality.height=96", "effects.dof=\"stochastic\"",
                                    "effects.tfbb=true", "tf.blur.bone=6", "effects.fbcc=\"discrete-red-blue\""},
               kMaxToleranceFbcc);
}

// The tilted plane of focus is one more number per ray (kernels/focal_plane.h): both backends must agree on it.
TEST(CpuVsCuda, TiltedPlaneOfFocus) {
  if (std::string why = cuda_missing(); !why.empty()) GTEST_SKIP() << why;
  for (const char* m : {"stochastic", "full-kernel"}) {
    const std::string name = std::string("tilted ") + m;
    expect_agree(name.c_str(), test::kSmallAngio,
                 {"quality.width=96", "quality.height=96", std::string("effects.dof=\"") + m + "\"",
                  "lens.tilt_x_deg=35", "lens.tilt_y_deg=-25", "lens.half_range_mm=5"});
  }
}

TEST(CpuVsCuda, ProgressiveFramesAgree) {
  if (std::string why = cuda_missing(); !why.empty()) GTEST_SKIP() << why;
  std::vector<std::string> o = {"quality.width=96", "quality.height=96", "effects.dof=\"stochastic\""};
  Image cpu = test::render_scene(test::kSmallAngio, o, Backend::Cpu, 8).image;
  Image gpu = test::render_scene(test::kSmallAngio, o, Backend::Cuda, 8).image;
  Diff d = compare(cpu, gpu);
  for (int c = 0; c < 3; ++c) EXPECT_LT(d.mean[c], kMeanTolerance);
}

TEST(CpuVsCuda, CountingTwinCountsTheStepsTheCpuTakes) {
  if (std::string why = cuda_missing(); !why.empty()) GTEST_SKIP() << why;
  // The GPU's RenderStats come from the counting twin of the frame's variant: the same rays and skipping decisions
  // as the CPU's, so the counts agree up to the few steps a float rounding of a ray's ends can add or drop.
  for (std::vector<std::string> o : {std::vector<std::string>{"quality.width=96", "quality.height=96"},
                                     {"quality.width=96", "quality.height=96", "effects.dof=\"stochastic\""},
                                     {"quality.width=64", "quality.height=64", "effects.dof=\"full-kernel\""}}) {
    test::Rendered cpu = test::render_scene(test::kSmallAngio, o, Backend::Cpu);
    test::Rendered gpu = test::render_scene(test::kSmallAngio, o, Backend::Cuda);
    std::printf("[cpu-vs-cuda] counts %-14s steps %llu / %llu, fetches %llu / %llu, kernel %llu / %llu\n",
                o.size() > 2 ? o[2].c_str() : "full focus", (unsigned long long)cpu.stats.steps,
                (unsigned long long)gpu.stats.steps, (unsigned long long)cpu.stats.volume_fetches,
                (unsigned long long)gpu.stats.volume_fetches, (unsigned long long)cpu.stats.kernel_fetches,
                (unsigned long long)gpu.stats.kernel_fetches);
    ASSERT_GT(cpu.stats.steps, 0u);
    EXPECT_NEAR(double(gpu.stats.steps), double(cpu.stats.steps), 0.01 * double(cpu.stats.steps));
    EXPECT_NEAR(double(gpu.stats.volume_fetches), double(cpu.stats.volume_fetches),
                0.02 * double(cpu.stats.volume_fetches));
    EXPECT_NEAR(double(gpu.stats.kernel_fetches), double(cpu.stats.kernel_fetches),
                0.02 * double(cpu.stats.kernel_fetches) + 1.0);
  }
}

TEST(CudaGreenContext, SixteenSmsRenderTheSameImage) {
  if (std::string why = cuda_missing(); !why.empty()) GTEST_SKIP() << why;
  // The embedded proxy runs the same kernels on fewer SMs: the image must not change at all.
  std::vector<std::string> o = {"quality.width=96", "quality.height=96", "effects.dof=\"stochastic\""};
  Scene s = parse_scene_text(apply_overrides(test::kSmallAngio, o), "test-scene");
  Volume v = load_scene_volume(s);
  RenderParams p = build_render_params(s, v);
  TransferTable t = build_transfer_table(s, v);
  auto render_on = [&](int sms, std::string* name) {
    RendererOptions ro;
    ro.gpu_sm_limit = sms;
    auto r = make_renderer(Backend::Cuda, ro);
    *name = r->device_name();
    r->set_volume(v);
    r->set_transfer(t);
    r->render(p, false);
    Image img;
    r->read_image(img);
    return img;
  };
  std::string whole_name, green_name;
  Image whole = render_on(0, &whole_name);
  Image green;
  try {
    green = render_on(16, &green_name);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "no green context of 16 SMs here: " << e.what();
  }
  std::printf("[green-context] %s\n", green_name.c_str());
  EXPECT_NE(green_name.find("green context"), std::string::npos);
  EXPECT_TRUE(test::bit_identical(whole, green));
}

TEST(CudaMemory, AVolumeLargerThanTheGpuIsRenderedDownsampled) {
  if (std::string why = cuda_missing(); !why.empty()) GTEST_SKIP() << why;
  // Pretend the GPU has 1 MiB free: the 64^3 float phantom (1 MiB) must be rendered downsampled 2x, not fail.
  setenv("FOCUSDVR_GPU_MEMORY_LIMIT_MB", "1", 1);
  std::vector<std::string> o = {"quality.width=96", "quality.height=96", "quality.empty_space_skipping=false"};
  Image gpu = test::render_scene(test::kSmallAngio, o, Backend::Cuda).image;
  unsetenv("FOCUSDVR_GPU_MEMORY_LIMIT_MB");
  Image cpu = test::render_scene(test::kSmallAngio, o, Backend::Cpu).image;
  ASSERT_TRUE(test::all_finite(gpu));
  Diff d = compare(cpu, gpu);
  std::printf("[cpu-vs-cuda] downsampled 2x: mean |diff| r,g,b = %.2e %.2e %.2e\n", d.mean[0], d.mean[1], d.mean[2]);
  EXPECT_LT(d.mean[0], 0.05) << "a half-resolution rendering of the same scene";
  EXPECT_GT(test::rmse(cpu, gpu), 1e-4) << "the GPU image must come from the reduced volume";
}

}  // namespace
}  // namespace fdvr
