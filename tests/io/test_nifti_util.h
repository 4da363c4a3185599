// Hand-made NIfTI-1 files for the tests: the header is filled field by field (nifti1.h's struct is only the
// byte layout), so a test controls every number the loader sees.
#pragma once

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <nifti1.h>

namespace fdvr::test {

inline nifti_1_header make_header(int nx, int ny, int nz, short datatype, short bitpix) {
  nifti_1_header h;
  std::memset(&h, 0, sizeof h);
  h.sizeof_hdr = 348;
  h.dim[0] = 3;
  h.dim[1] = static_cast<short>(nx);
  h.dim[2] = static_cast<short>(ny);
  h.dim[3] = static_cast<short>(nz);
  for (int i = 4; i < 8; ++i) h.dim[i] = 1;
  h.datatype = datatype;
  h.bitpix = bitpix;
  for (int i = 0; i < 8; ++i) h.pixdim[i] = 1.f;
  h.vox_offset = 352.f;
  std::memcpy(h.magic, "n+1", 4);
  return h;
}

// Writes header, the 4-byte empty extension block and `data` as a single-file .nii.
inline void write_nii(const std::string& path, const nifti_1_header& h, const void* data, std::size_t bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(&h, sizeof h, 1, f);
  const char extension[4] = {0, 0, 0, 0};
  std::fwrite(extension, 1, 4, f);
  if (bytes) std::fwrite(data, 1, bytes, f);
  std::fclose(f);
}

template <typename T>
void write_nii(const std::string& path, const nifti_1_header& h, const std::vector<T>& data) {
  write_nii(path, h, data.data(), data.size() * sizeof(T));
}

}  // namespace fdvr::test
