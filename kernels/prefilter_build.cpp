#include "prefilter_build.h"

#include <algorithm>

#include "raycast.h"

namespace fdvr {

PrefilterView PrefilterPyramid::view() const {
  PrefilterView v;
  v.levels = int(levels.size());
  for (int m = 0; m < v.levels; ++m) {
    v.level[m] = levels[size_t(m)].data();
    v.dims[m] = dims[size_t(m)];
  }
  v.inv_volume_dims = {1.f / float(volume_dims.x), 1.f / float(volume_dims.y), 1.f / float(volume_dims.z)};
  v.support = support;
  return v;
}

bool PrefilterStamp::current(const RenderParams& p) const {
  auto same3 = [](Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
  if (!valid_ || step_mm_ != p.step_mm || clip_plane_count_ != p.clip_plane_count) return false;
  if (!same3(crop_lo_, p.crop_lo) || !same3(crop_hi_, p.crop_hi)) return false;
  if (!same3({empty_rgba_.x, empty_rgba_.y, empty_rgba_.z}, {p.empty_rgba.x, p.empty_rgba.y, p.empty_rgba.z}))
    return false;
  for (int i = 0; i < clip_plane_count_; ++i)
    if (!same3(clip_planes_[i].normal, p.clip_planes[i].normal) || clip_planes_[i].offset != p.clip_planes[i].offset)
      return false;
  return true;
}

void PrefilterStamp::set(const RenderParams& p) {
  valid_ = true;
  step_mm_ = p.step_mm;
  crop_lo_ = p.crop_lo;
  crop_hi_ = p.crop_hi;
  clip_plane_count_ = p.clip_plane_count;
  for (int i = 0; i < p.clip_plane_count; ++i) clip_planes_[i] = p.clip_planes[i];
  empty_rgba_ = p.empty_rgba;
}

namespace {

// Per coarse cell along one axis: the first and one-past-last fine cell whose centre lies inside it. Coarse cell i
// of c spans fine coordinates [i f / c, (i + 1) f / c) (every level spans the same box), so fine cell x belongs to
// i = floor((2x + 1) c / (2 f)): each fine cell to exactly one coarse cell.
std::vector<int> cell_starts(int fine, int coarse) {
  std::vector<int> start(size_t(coarse) + 1, fine);
  for (int x = fine - 1; x >= 0; --x) {
    const int i = int((int64_t(2 * x + 1) * coarse) / (int64_t(2) * fine));
    start[size_t(i)] = x;
  }
  start[size_t(coarse)] = fine;
  for (int i = coarse - 1; i >= 0; --i)  // a coarse cell with no fine centre (not for c <= f / 2) stays empty
    if (start[size_t(i)] > start[size_t(i) + 1]) start[size_t(i)] = start[size_t(i) + 1];
  return start;
}

// Box-averages `fine` (dims fd, read through at(i, j, k)) into a level of dims cd.
template <class At>
void reduce(Int3 fd, Int3 cd, At at, std::vector<Vec4>& out) {
  const std::vector<int> sx = cell_starts(fd.x, cd.x), sy = cell_starts(fd.y, cd.y), sz = cell_starts(fd.z, cd.z);
  out.assign(size_t(cd.x) * size_t(cd.y) * size_t(cd.z), Vec4{});
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < cd.z; ++k)
    for (int j = 0; j < cd.y; ++j)
      for (int i = 0; i < cd.x; ++i) {
        double r = 0, g = 0, b = 0, a = 0;
        int count = 0;
        for (int z = sz[size_t(k)]; z < sz[size_t(k) + 1]; ++z)
          for (int y = sy[size_t(j)]; y < sy[size_t(j) + 1]; ++y)
            for (int x = sx[size_t(i)]; x < sx[size_t(i) + 1]; ++x) {
              const Vec4 v = at(x, y, z);
              r += v.x, g += v.y, b += v.z, a += v.w;
              ++count;
            }
        if (count == 0) continue;
        const double inv = 1.0 / count;
        out[(size_t(k) * size_t(cd.y) + size_t(j)) * size_t(cd.x) + size_t(i)] = {
            float(r * inv), float(g * inv), float(b * inv), float(a * inv)};
      }
}

// Along one axis of D voxels: each level's texels' voxel-index ranges, and from them the level's reach in units of
// 2^m voxels (PrefilterView::support). A read at x takes the texels whose centres lie within one texel width of x.
class AxisReach {
 public:
  explicit AxisReach(int voxels) : voxels_(voxels) {}
  // The next level, of `cells` texels made of the previous level's (or the voxels') cells.
  float add_level(int cells) {
    const int fine = lo_.empty() ? voxels_ : int(lo_.size());
    const std::vector<int> start = cell_starts(fine, cells);
    std::vector<int> lo(static_cast<size_t>(cells)), hi(static_cast<size_t>(cells));
    for (int c = 0; c < cells; ++c) {
      const int a = start[size_t(c)], b = start[size_t(c) + 1] - 1;
      lo[size_t(c)] = lo_.empty() ? a : lo_[size_t(a)];
      hi[size_t(c)] = lo_.empty() ? b : hi_[size_t(b)];
    }
    lo_.swap(lo);
    hi_.swap(hi);
    const double width = double(voxels_) / cells;
    double far = 0.0;
    for (int c = 0; c < cells; ++c) {
      const double centre = (c + 0.5) * width - 0.5;
      far = std::max(far, std::max(centre - lo_[size_t(c)], hi_[size_t(c)] - centre));
    }
    const int m = level_++;
    return float((width + far) / double(1 << m));
  }

 private:
  int voxels_, level_ = 0;
  std::vector<int> lo_, hi_;
};

}  // namespace

void build_prefilter_pyramid(const Volume& v, const TransferTableView& tf, const RenderParams& p,
                             PrefilterPyramid& out) {
  out.levels.clear();
  out.dims.clear();
  out.volume_dims = v.dims;
  Int3 d{v.dims.x / 2, v.dims.y / 2, v.dims.z / 2};
  if (d.x < 4 || d.y < 4 || d.z < 4) return;
  // Level 1 straight from the voxels, each classified where it is sampled (finish_sample's rule: a transparent
  // sample carries the empty-space colour, i.e. zero here).
  auto classified = [&](int i, int j, int k) -> Vec4 {
    const Vec3 x{float(i), float(j), float(k)};
    if (!inside_visible(p, x)) return {};
    const Sample s = classify(tf, v.at(i, j, k), p.step_mm);
    if (!(s.a > 0.f)) return {};
    return {s.c.x - p.empty_rgba.x, s.c.y - p.empty_rgba.y, s.c.z - p.empty_rgba.z, s.a};
  };
  AxisReach rx(v.dims.x), ry(v.dims.y), rz(v.dims.z);
  auto measure = [&](Int3 c) {
    out.support = std::max(out.support, std::max(rx.add_level(c.x), std::max(ry.add_level(c.y), rz.add_level(c.z))));
  };
  out.support = 0.f;
  out.levels.emplace_back();
  reduce(v.dims, d, classified, out.levels.back());
  out.dims.push_back(d);
  measure(d);
  while (int(out.levels.size()) < kMaxPrefilterLevels) {
    const Int3 f = out.dims.back(), c{f.x / 2, f.y / 2, f.z / 2};
    if (c.x < 4 || c.y < 4 || c.z < 4) break;
    measure(c);
    std::vector<Vec4> next;
    const std::vector<Vec4>& fine = out.levels.back();
    reduce(f, c, [&](int i, int j, int k) { return fine[(size_t(k) * size_t(f.y) + size_t(j)) * size_t(f.x) + size_t(i)]; },
           next);
    out.levels.push_back(std::move(next));
    out.dims.push_back(c);
  }
}

}  // namespace fdvr
