// Builds the classified pyramid the prefiltered estimator reads (prefilter.h), on the host, for either backend.
#pragma once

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

// What a renderer's pyramid was built for besides the volume and the TF (whose changes call invalidate()): the
// step, crop box, clip planes and edge colour. A frame for which current() is false needs a new pyramid.
class PrefilterStamp {
 public:
  bool current(const RenderParams& p) const;
  void set(const RenderParams& p);
  void invalidate() { valid_ = false; }

 private:
  bool valid_ = false;
  float step_mm_ = 0.f;
  Vec3 crop_lo_, crop_hi_;
  int clip_plane_count_ = 0;
  ClipPlane clip_planes_[kMaxClipPlanes] = {};
  Vec4 empty_rgba_;
};

// Classifies every voxel centre at the frame's nominal step (tf must carry rgba_nominal for p.step_mm): colour minus
// the empty-space colour and opacity, both zero outside the crop box and clip planes or where the TF is
// transparent; then box-averages it into levels 1, 2, ... (each texel the mean of the finer cells whose centres
// fall inside it). No levels when the volume has fewer than 8 voxels on a side.
void build_prefilter_pyramid(const Volume& v, const TransferTableView& tf, const RenderParams& p,
                             PrefilterPyramid& out);

}  // namespace fdvr
