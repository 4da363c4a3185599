// The CPU's fast full-focus path: packets of rays marched in SIMD lanes (Highway, target picked at run time),
// over a 16-bit copy of the volume and a transfer table indexed directly by the 16-bit sample value. It renders
// what cast_ray<None, no DoF, no TFBB, no shading> renders (same rays, segments, jitter, skipping, early
// termination); the only differences are the volume's 16-bit quantization and the table's bin width (see
// kDirectTableShift), bounded by tests/kernels/test_cpu_packet.cpp against the reference caster.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common.h"
#include "empty_space.h"
#include "render_params.h"
#include "renderer.h"
#include "transfer_function.h"
#include "volume.h"

namespace fdvr {

// The volume as unsigned 16-bit codes u = round((v - lo) * scale), with one replicated layer past the last voxel
// along each axis: a trilinear fetch then never clamps its far neighbours, and one 32-bit load at voxel
// (i, j, k) returns voxels i and i + 1 of that row (two corners of the cell per load).
struct Volume16 {
  std::vector<uint16_t> codes;
  int nx = 0, ny = 0, nz = 0;       // the volume's own dims (positions are clamped to [0, n - 1])
  int64_t row = 0, slice = 0;       // strides of the padded array, in codes
  float lo = 0.f, scale = 1.f;      // value = lo + u / scale
  bool fits = false;                // false when the padded volume is too large for 32-bit gather offsets
  void build(const Volume& v);
};

// The direct table: 2^(16 - kDirectTableShift) bins over the 16-bit code range, each holding the reference
// classification (raycast.h classify) at the bin's centre value. A sample's bin is code >> shift: no search,
// no interpolation between entries. With shift 4 a bin spans 16 codes, i.e. (value range) / 4096.
constexpr int kDirectTableShift = 4;
constexpr int kDirectTableSize = 65536 >> kDirectTableShift;

struct DirectTable {
  // Opacity of a full step, colour, extinction per mm. Colours stay float: packing them into one 32-bit word
  // (tried: 11/11/10 bits) saved a gather but broke the exact colours tests/stability asserts.
  std::vector<float> alpha, r, g, b, sigma;
  float step_mm = -1.f;
  void build(const TransferTableView& tf, const Volume16& vol, float step_mm);
};

// Everything the packet caster reads for one frame.
struct PacketFrame {
  const RenderParams* p = nullptr;
  const Volume16* vol = nullptr;
  const DirectTable* table = nullptr;
  SkipGridView skip;                      // distance == nullptr: skipping off
  const int32_t* brick_distance = nullptr;  // the skip grid's distances widened to 32 bits for gathers
  Vec4* out = nullptr;                    // width * height pixels, top row first
};

// Whether the packet caster renders this frame (else the reference caster does): full focus without shading or
// FBCC, on a volume whose 16-bit copy fits 32-bit offsets and whose direct-table bins are no wider than the baked
// table's entries (true whenever the table covers the volume's value range, as build_transfer_table makes it),
// unless the scene asks for the reference path.
bool packet_caster_renders(const RenderParams& p, const KernelVariant& variant, const Volume16& vol,
                           const TransferTableView& tf);

// Renders the pixels [x0, x1) x [y0, y1) (clipped to the image); returns the ray steps taken (the reference's
// RenderStats.steps: sampled steps, not skipped ones). Threads take such tiles dynamically.
uint64_t render_packet_tile(const PacketFrame& f, int x0, int y0, int x1, int y1);

// The SIMD target the dispatcher picks on this machine ("AVX3", "AVX2", "SSE4", "SCALAR", "NEON", ...).
std::string packet_caster_target();
// The Highway targets (bits of HWY_TARGETS) compiled here that this machine runs, best first; for tests that run
// every one (hwy::SetSupportedTargetsForTest). Empty without Highway.
std::vector<int64_t> packet_caster_targets();

}  // namespace fdvr
