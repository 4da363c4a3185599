// Image error metrics for the bench: how far a method's image is from the full-kernel ground truth.
// Both compare the displayed colour (RGB clamped to [0, 1]; alpha is ignored, the background is composited).
#pragma once

#include "kernels/image.h"

namespace fdvr {

// Mean squared error over the RGB channels of all pixels. Throws std::invalid_argument on a size mismatch.
double mean_squared_error(const Image& a, const Image& b);

// Peak signal-to-noise ratio for a peak of 1: 10 log10(1 / MSE) in dB; +inf for identical images.
double psnr_db(const Image& a, const Image& b);

// Structural similarity (Wang, Bovik, Sheikh, Simoncelli 2004) with its standard settings: an 11x11 Gaussian
// window of sigma 1.5 (normalized), K1 = 0.01, K2 = 0.03, dynamic range 1. Computed per RGB channel over the
// windows that fit entirely inside the image (no padding) and averaged over windows and channels; 1 means
// identical. Images smaller than the window use one window of the whole image, with the same Gaussian
// truncated and renormalized.
double ssim(const Image& a, const Image& b);

// The SSIM window's 1D weights (11 taps, sum 1), exposed for tests.
constexpr int kSsimRadius = 5;
void ssim_gaussian_weights(double out[2 * kSsimRadius + 1]);

}  // namespace fdvr
