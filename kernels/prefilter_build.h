// Builds the classified pyramid the prefiltered estimator reads (prefilter.h), on the host, for either backend.
#pragma once

#include <cstdint>
#include <vector>

#include "prefilter.h"
#include "render_params.h"
#include "transfer_function.h"
#include "volume.h"

namespace fdvr {

struct PrefilterPyramid {
  std::vector<std::vector<Vec4>> levels;  // level m: dims[m] texels, i fastest
  std::vector<Int3> dims;
  Int3 volume_dims;
  float support = 6.f;  // PrefilterView::support, measured on these levels' cells
  PrefilterView view() const;
};

// What a pyramid depends on besides the volume and the TF: a frame whose key differs needs a new one.
struct PrefilterKey {
  uint64_t transfer_generation = ~uint64_t(0);
  float step_mm = -1.f;
  Vec3 crop_lo, crop_hi;
  int clip_plane_count = 0;
  ClipPlane clip_planes[kMaxClipPlanes] = {};
  Vec4 empty_rgba;
  bool operator==(const PrefilterKey& o) const;
  static PrefilterKey of(const RenderParams& p, uint64_t transfer_generation);
};

// Classifies every voxel centre at the frame's nominal step (tf must carry rgba_nominal for p.step_mm): colour minus
// the empty-space colour and opacity, both zero outside the crop box and clip planes or where the TF is
// transparent; then box-averages it into levels 1, 2, ... (each texel the mean of the finer cells whose centres
// fall inside it). No levels when the volume has fewer than 8 voxels on a side.
void build_prefilter_pyramid(const Volume& v, const TransferTableView& tf, const RenderParams& p,
                             PrefilterPyramid& out);

}  // namespace fdvr
