// Design section 3: the mean of k stochastic frames approaches the full-kernel ground truth as k grows, and the
// baselines are measured against it (error figures are printed for the record).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "render_helpers.h"

namespace fdvr {
namespace {

// Error that survives a 5x5 box low-pass: structure (aliasing, bands) rather than pixel noise, which averages out.
double structured_error(const Image& a, const Image& b) {
  const int w = a.width, h = a.height, r = 2;
  double s = 0.0;
  int n = 0;
  for (int y = r; y < h - r; ++y)
    for (int x = r; x < w - r; ++x) {
      double e = 0.0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const Vec4 &p = a.at(x + dx, y + dy), &q = b.at(x + dx, y + dy);
          e += (p.x - q.x) + (p.y - q.y) + (p.z - q.z);
        }
      e /= 3.0 * (2 * r + 1) * (2 * r + 1);
      s += e * e;
      ++n;
    }
  return std::sqrt(s / n);
}

struct Curve {
  double rmse[4], structured[4];
};

Curve measure(const std::string& scene, const std::vector<std::string>& extra, const char* method, const Image& truth) {
  Curve c{};
  const int ks[4] = {1, 4, 16, 64};
  for (int i = 0; i < 4; ++i) {
    std::vector<std::string> o = extra;
    o.push_back(std::string("effects.dof=\"") + method + "\"");
    Image img = test::render_scene(scene, o, Backend::Cpu, ks[i]).image;
    c.rmse[i] = test::rmse(img, truth);
    c.structured[i] = structured_error(img, truth);
  }
  return c;
}

void report(const char* scene, const char* method, const Curve& c) {
  std::printf("[convergence] %s %-26s RMSE k=1,4,16,64: %.5f %.5f %.5f %.5f | low-pass error: %.5f %.5f %.5f %.5f\n",
              scene, method, c.rmse[0], c.rmse[1], c.rmse[2], c.rmse[3], c.structured[0], c.structured[1],
              c.structured[2], c.structured[3]);
}

void check_convergence(const char* name, const std::string& scene, const std::vector<std::string>& extra) {
  std::vector<std::string> gt = extra;
  gt.push_back("effects.dof=\"full-kernel\"");
  Image truth = test::render_scene(scene, gt).image;
  Curve st = measure(scene, extra, "stochastic", truth);
  Curve rnd = measure(scene, extra, "random", truth);
  Curve nr = measure(scene, extra, "stochastic-no-reflection", truth);
  report(name, "stochastic", st);
  report(name, "random", rnd);
  report(name, "stochastic-no-reflection", nr);
  // The error falls as frames accumulate, down to a floor: the stochastic mean converges to its own expectation,
  // which differs from the full kernel because RGBA is averaged unpremultiplied (a single kernel point carries
  // colour and opacity together, the full kernel averages them apart: that is what tints blurred edges).
  for (const Curve* c : {&st, &rnd}) {
    EXPECT_LT(c->rmse[1], c->rmse[0]);
    EXPECT_LT(c->rmse[2], c->rmse[1]);
    EXPECT_LT(c->rmse[3], c->rmse[2] * 1.02);
    EXPECT_LT(c->rmse[3], 0.02) << "the converged stochastic image stays close to the full kernel";
  }
  // Central reflection averages two points per step, so its floor is far closer to the full kernel than one
  // point alone, and its single frame is less noisy.
  EXPECT_LT(st.rmse[3], 0.5 * nr.rmse[3]);
  EXPECT_LT(st.rmse[0], nr.rmse[0]);
}

TEST(Convergence, PhantomStochasticFramesApproachTheFullKernel) {
  check_convergence("phantom", test::kSmallAngio, {"lens.aperture_mm=80", "quality.width=48", "quality.height=48"});
}

// The tilted plane of focus changes only the blur level per step: the full kernel is still the ground truth,
// and the stochastic frames approach it like those of the untilted lens.
TEST(Convergence, PhantomTiltedLensStochasticFramesApproachTheFullKernel) {
  check_convergence("phantom-tilted", test::kSmallAngio,
                    {"lens.aperture_mm=80", "quality.width=48", "quality.height=48", "lens.tilt_x_deg=35",
                     "lens.tilt_y_deg=-25"});
}

TEST(Convergence, AvmScanStochasticFramesApproachTheFullKernel) {
  const std::string path = std::string(FOCUSDVR_SHARED_DATA) + "/nifti/ct-angio-avm.nii.gz";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared scan not found: " << path;
  std::string scene = "[volume]\nsource = \"" + path + "\"\nmapping = \"hu\"\n[tf]\npreset = \"ct-angiography\"\n"
                      "level_shift = -60\n[lens]\naperture_mm = 60\n[quality]\nwidth = 48\nheight = 48\nstep_mm = 1.5\n";
  check_convergence("ct-angio-avm", scene, {});
}

}  // namespace
}  // namespace fdvr
