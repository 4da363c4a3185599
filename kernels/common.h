// Shared definitions for code compiled both by the host C++ compiler and by nvcc.
// In the spirit of pbrt-v4: one source, annotated FDVR_HD, built for the CPU backend and the CUDA backend.
#pragma once

#include <cmath>
#include <cstdint>

#if defined(__CUDACC__)
#define FDVR_HD __host__ __device__
#define FDVR_INLINE __forceinline__
#else
#define FDVR_HD
// Forced, as nvcc's __forceinline__ is: left to itself gcc kept classify and the trilinear fetch out of line in
// the CPU's per-pixel caster, and forcing them in made its stochastic DoF and full pipeline about 9% faster, with
// bit-identical images (results/cpu-dof-ab-2026-12-15).
#if defined(__GNUC__)
#define FDVR_INLINE inline __attribute__((always_inline))
#else
#define FDVR_INLINE inline
#endif
#endif

namespace fdvr {

struct Vec3 {
  float x = 0, y = 0, z = 0;
  FDVR_HD constexpr Vec3() = default;
  FDVR_HD constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  FDVR_HD float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  FDVR_HD float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

FDVR_HD FDVR_INLINE Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
FDVR_HD FDVR_INLINE Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
FDVR_HD FDVR_INLINE Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
FDVR_HD FDVR_INLINE Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
FDVR_HD FDVR_INLINE Vec3 operator*(float s, Vec3 a) { return {a.x * s, a.y * s, a.z * s}; }
FDVR_HD FDVR_INLINE Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
FDVR_HD FDVR_INLINE Vec3 operator/(Vec3 a, float s) { return {a.x / s, a.y / s, a.z / s}; }
FDVR_HD FDVR_INLINE float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
FDVR_HD FDVR_INLINE Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
FDVR_HD FDVR_INLINE float length(Vec3 a) { return sqrtf(dot(a, a)); }
FDVR_HD FDVR_INLINE Vec3 normalize(Vec3 a) {
  float l = length(a);
  return l > 0.f ? a / l : Vec3{0.f, 0.f, 0.f};
}
FDVR_HD FDVR_INLINE float clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }
FDVR_HD FDVR_INLINE int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }
FDVR_HD FDVR_INLINE float minf(float a, float b) { return a < b ? a : b; }
FDVR_HD FDVR_INLINE float maxf(float a, float b) { return a > b ? a : b; }
FDVR_HD FDVR_INLINE float lerpf(float a, float b, float t) { return a + (b - a) * t; }

struct Vec4 {
  float x = 0, y = 0, z = 0, w = 0;  // r, g, b, a
};

// Row-major 3x3 matrix.
struct Mat3 {
  float m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  FDVR_HD Vec3 operator*(Vec3 v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  FDVR_HD Vec3 column(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
};

// Affine map p = A x + t.
struct Affine {
  Mat3 A;
  Vec3 t;
  FDVR_HD Vec3 point(Vec3 x) const { return A * x + t; }
  FDVR_HD Vec3 vector(Vec3 x) const { return A * x; }
};

struct Int3 {
  int x = 0, y = 0, z = 0;
  FDVR_HD int operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

}  // namespace fdvr
