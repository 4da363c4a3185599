// The once-at-arrival parse of a ready series: what the DICOM loader made of its folder (scan, decode, rescale,
// resample), kept in root/cache/<SeriesInstanceUID>.vol so that opening the series reads one file. The format is
// ours and minimal: a text header (dims, the index-to-patient affine, units, modality) and the voxels as int16 when
// every value is an integer in range (the usual CT in HU: half the bytes of float), else float32.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <spdlog/spdlog.h>

#include "platform/error.h"
#include "platform/store/study_store.h"

namespace fdvr::store {
namespace {

constexpr char kMagic[8] = {'F', 'D', 'V', 'R', 'V', 'O', 'L', '1'};

bool fits_int16(const std::vector<float>& v) {
  for (float x : v)
    if (!(x >= -32768.f && x <= 32767.f) || x != std::nearbyint(x)) return false;
  return true;
}

}  // namespace

void write_volume_cache(const Volume& v, const std::string& path) {
  const bool narrow = fits_int16(v.voxels);
  std::ostringstream h;
  h.precision(17);
  h << "dims " << v.dims.x << " " << v.dims.y << " " << v.dims.z << "\n";
  h << "affine";
  for (int r = 0; r < 3; ++r) h << " " << v.index_to_patient.A.m[r][0] << " " << v.index_to_patient.A.m[r][1] << " "
                                << v.index_to_patient.A.m[r][2] << " " << v.index_to_patient.t[r];
  h << "\nunits " << v.units << "\nmodality " << (v.modality.empty() ? "-" : v.modality) << "\nencoding "
    << (narrow ? "int16" : "float32") << "\n";
  const std::string header = h.str();
  const std::string tmp = path + ".part";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    const std::uint32_t n = std::uint32_t(header.size());
    f.write(kMagic, 8);
    f.write(reinterpret_cast<const char*>(&n), 4);
    f.write(header.data(), std::streamsize(header.size()));
    if (narrow) {
      std::vector<std::int16_t> s(v.voxels.size());
      for (std::size_t i = 0; i < s.size(); ++i) s[i] = std::int16_t(v.voxels[i]);
      f.write(reinterpret_cast<const char*>(s.data()), std::streamsize(s.size() * 2));
    } else {
      f.write(reinterpret_cast<const char*>(v.voxels.data()), std::streamsize(v.voxels.size() * 4));
    }
    if (!f) throw std::runtime_error(tmp + ": cannot write the series cache");
  }
  std::filesystem::rename(tmp, path);  // a reader never sees half a cache
}

Volume read_volume_cache(const std::string& path, const std::function<void(double)>& progress) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": no series cache");
  auto fail = [&](const char* why) {
    std::fclose(f);
    throw InputError(path + ": series cache " + why);
  };
  char magic[8];
  std::uint32_t n = 0;
  if (std::fread(magic, 1, 8, f) != 8 || std::memcmp(magic, kMagic, 8) != 0 || std::fread(&n, 4, 1, f) != 1 ||
      n > 65536)
    fail("has no valid header");
  std::string header(n, '\0');
  if (std::fread(&header[0], 1, n, f) != n) fail("is truncated");
  std::istringstream h(header);
  Volume v;
  std::string key, encoding;
  while (h >> key) {
    if (key == "dims") h >> v.dims.x >> v.dims.y >> v.dims.z;
    else if (key == "affine")
      for (int r = 0; r < 3; ++r) h >> v.index_to_patient.A.m[r][0] >> v.index_to_patient.A.m[r][1] >>
                                      v.index_to_patient.A.m[r][2] >> v.index_to_patient.t[r];
    else if (key == "units") h >> v.units;
    else if (key == "modality") h >> v.modality;
    else if (key == "encoding") h >> encoding;
  }
  if (v.modality == "-") v.modality.clear();
  if (v.dims.x < 1 || v.dims.y < 1 || v.dims.z < 1 || v.dims.x > 16384 || v.dims.y > 16384 || v.dims.z > 16384)
    fail("has invalid dimensions");
  allocate_voxels(v);
  if (encoding == "int16") {
    // In chunks: no second whole-volume buffer to allocate and fault in.
    std::vector<std::int16_t> s(std::size_t(1) << 21);
    for (std::size_t at = 0; at < v.voxels.size();) {
      const std::size_t n = std::min(s.size(), v.voxels.size() - at);
      if (std::fread(s.data(), 2, n, f) != n) fail("is truncated");
      float* out = v.voxels.data() + at;
      for (std::size_t i = 0; i < n; ++i) out[i] = float(s[i]);
      at += n;
      if (progress) progress(double(at) / double(v.voxels.size()));
    }
  } else if (encoding == "float32") {
    if (std::fread(v.voxels.data(), 4, v.voxels.size(), f) != v.voxels.size()) fail("is truncated");
  } else {
    fail("has an unknown encoding");
  }
  std::fclose(f);
  v.format = "DICOM";
  return v;
}

bool parse_once(StudyStore& store, const SeriesInfo& s) {
  const std::string cache = store.config().root + "/cache/" + s.series_uid + ".vol";
  try {
    LoadOptions o;
    o.series_uid = s.series_uid;
    write_volume_cache(load_volume(s.folder, o), cache);
    return true;
  } catch (const std::exception& e) {
    spdlog::warn("store: series {} does not load ({}); it stays in the store as received", s.series_uid, e.what());
    return false;
  }
}

}  // namespace fdvr::store
