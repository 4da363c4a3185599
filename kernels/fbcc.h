// Focus-based chroma coding (design section 6, thesis Algorithm 4.2), applied to a step's colour after blurring
// and before compositing. The thesis works in [0, 255]; so does this code, on colours given in [0, 1].
#pragma once

#include "common.h"

namespace fdvr {

enum class FbccMode : int { None = 0, GradientRedBlue = 1, DiscreteRedBlue = 2, DiscreteYellowCyan = 3 };

// The frame's chroma coder: the mode's constants are worked out once a frame, so a step pays multiplications only
// (a float division is a dozen instructions on the GPU, and the coder runs at every visible step of every ray).
struct FbccCoder {
  FbccMode mode = FbccMode::None;
  float level_to_255 = 256.f;  // GradientRedBlue: 256 / (n_max - 1), the colour step per blur level
  float inv_cs = 1.f;          // 1 / cs
  float inv_2cs = 0.5f;        // 1 / (2 cs)
  int n_max = 1;

  // n_max: the lens's largest blur level; cs: strength in (0, 5].
  FDVR_HD static FbccCoder make(FbccMode mode, int n_max, float cs) {
    FbccCoder f;
    f.mode = mode;
    f.n_max = n_max;
    f.level_to_255 = n_max > 1 ? 256.f / float(n_max - 1) : 256.f;
    f.inv_cs = 1.f / cs;
    f.inv_2cs = 1.f / (2.f * cs);
    return f;
  }
  FDVR_HD bool on() const { return mode != FbccMode::None; }

  // c: RGB in [0, 1]; b: the step's blur level (1 = in focus).
  FDVR_HD FDVR_INLINE Vec3 code(Vec3 c, int b) const {
    constexpr float k255 = 255.f, kInv255 = 1.f / 255.f;
    float r = c.x * k255, g = c.y * k255, bl = c.z * k255;
    switch (mode) {
      case FbccMode::None:
        return c;
      case FbccMode::GradientRedBlue:
        r = float(n_max - b) * level_to_255;
        g = g * inv_cs;
        bl = float(b) * level_to_255;
        break;
      case FbccMode::DiscreteRedBlue:
        if (b <= 1) {
          r = (r + 256.f) * 0.5f;
          g = g * inv_2cs;
          bl = bl * inv_2cs;
        } else {
          r = r * inv_2cs;
          g = g * inv_2cs;
          bl = (bl + 256.f) * 0.5f;
        }
        break;
      case FbccMode::DiscreteYellowCyan:
        if (b <= 1) bl = 0.f;
        else r = 0.f;
        break;
    }
    return {clampf(r, 0.f, k255) * kInv255, clampf(g, 0.f, k255) * kInv255, clampf(bl, 0.f, k255) * kInv255};
  }
};

// One step's chroma coding with the thesis's arguments: c: RGB in [0, 1]; b: the step's blur level (1 = in focus);
// cs: strength in (0, 5].
FDVR_HD FDVR_INLINE Vec3 apply_fbcc(FbccMode mode, Vec3 c, int b, int n_max, float cs) {
  return FbccCoder::make(mode, n_max, cs).code(c, b);
}

}  // namespace fdvr
