// Focus-based chroma coding (design section 6, thesis Algorithm 4.2), applied to a step's colour after blurring
// and before compositing. The thesis works in [0, 255]; so does this code, on colours given in [0, 1].
#pragma once

#include "common.h"

namespace fdvr {

enum class FbccMode : int { None = 0, GradientRedBlue = 1, DiscreteRedBlue = 2, DiscreteYellowCyan = 3 };

// c: RGB in [0, 1]; b: the step's blur level (1 = in focus); cs: strength in (0, 5].
FDVR_HD FDVR_INLINE Vec3 apply_fbcc(FbccMode mode, Vec3 c, int b, int n_max, float cs) {
  float r = c.x * 255.f, g = c.y * 255.f, bl = c.z * 255.f;
  switch (mode) {
    case FbccMode::None:
      return c;
    case FbccMode::GradientRedBlue: {
      float k = n_max > 1 ? 256.f / float(n_max - 1) : 256.f;
      r = float(n_max - b) * k;
      g = g / cs;
      bl = float(b) * k;
      break;
    }
    case FbccMode::DiscreteRedBlue:
      if (b <= 1) {
        r = (r + 256.f) * 0.5f;
        g = g / (2.f * cs);
        bl = bl / (2.f * cs);
      } else {
        r = r / (2.f * cs);
        g = g / (2.f * cs);
        bl = (bl + 256.f) * 0.5f;
      }
      break;
    case FbccMode::DiscreteYellowCyan:
      if (b <= 1) bl = 0.f;
      else r = 0.f;
      break;
  }
  return {clampf(r, 0.f, 255.f) / 255.f, clampf(g, 0.f, 255.f) / 255.f, clampf(bl, 0.f, 255.f) / 255.f};
}

}  // namespace fdvr
