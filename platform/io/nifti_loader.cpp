// NIfTI-1 loading through niftilib. niftilib prints its own complaints to stderr and returns NULL or -1, so
// every call is checked and the header is validated here first: a corrupt header must produce an InputError
// that says what is wrong, before anything is allocated from its numbers.
#include "platform/io/loaders.h"
#include "platform/error.h"

#if FOCUSDVR_HAVE_NIFTI

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <spdlog/spdlog.h>

#include <nifti1_io.h>

#include "kernels/host_buffer.h"
#include "platform/io/value_mapping.h"

namespace fdvr {
namespace {

struct HeaderFree {
  void operator()(nifti_1_header* h) const { std::free(h); }
};
struct ImageFree {
  void operator()(nifti_image* n) const { nifti_image_free(n); }
};

// Bytes per voxel of the datatypes converted to float; 0 for those refused (complex, RGB, float128).
int supported_bytes_per_voxel(int datatype) {
  switch (datatype) {
    case NIFTI_TYPE_UINT8: case NIFTI_TYPE_INT8: return 1;
    case NIFTI_TYPE_INT16: case NIFTI_TYPE_UINT16: return 2;
    case NIFTI_TYPE_INT32: case NIFTI_TYPE_UINT32: case NIFTI_TYPE_FLOAT32: return 4;
    case NIFTI_TYPE_INT64: case NIFTI_TYPE_UINT64: case NIFTI_TYPE_FLOAT64: return 8;
    default: return 0;
  }
}

template <typename T>
void convert(const void* data, std::size_t n, const ValueMapping& m, std::vector<float>& out) {
  const T* p = static_cast<const T*>(data);
  resize_fresh(out, n, 0.f);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(m.slope * static_cast<double>(p[i]) + m.intercept);
}

void convert_any(int datatype, const void* data, std::size_t n, const ValueMapping& m, std::vector<float>& out) {
  switch (datatype) {
    case NIFTI_TYPE_UINT8: return convert<std::uint8_t>(data, n, m, out);
    case NIFTI_TYPE_INT8: return convert<std::int8_t>(data, n, m, out);
    case NIFTI_TYPE_INT16: return convert<std::int16_t>(data, n, m, out);
    case NIFTI_TYPE_UINT16: return convert<std::uint16_t>(data, n, m, out);
    case NIFTI_TYPE_INT32: return convert<std::int32_t>(data, n, m, out);
    case NIFTI_TYPE_UINT32: return convert<std::uint32_t>(data, n, m, out);
    case NIFTI_TYPE_FLOAT32: return convert<float>(data, n, m, out);
    case NIFTI_TYPE_INT64: return convert<std::int64_t>(data, n, m, out);
    case NIFTI_TYPE_UINT64: return convert<std::uint64_t>(data, n, m, out);
    case NIFTI_TYPE_FLOAT64: return convert<double>(data, n, m, out);
  }
}

bool is_gzip_name(const std::string& path) {
  return path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
}

// Validates the raw header; returns the number of voxel-data bytes the file must hold (all volumes, though
// only the first is read).
unsigned long long validate_header(const nifti_1_header& h, const LoadOptions& options, const std::string& path) {
  if (h.sizeof_hdr != 348 || (std::strcmp(h.magic, "n+1") != 0 && std::strcmp(h.magic, "ni1") != 0))
    throw InputError(path + ": not a NIfTI-1 file (sizeof_hdr " + std::to_string(h.sizeof_hdr) + ", magic missing)");
  int ndim = h.dim[0];
  if (ndim < 1 || ndim > 7) throw InputError(path + ": invalid dimensions (dim[0] = " + std::to_string(ndim) + ")");
  long long d[8];
  for (int i = 1; i <= 7; ++i) d[i] = i <= ndim ? h.dim[i] : 1;
  check_grid_size(d[1], d[2], d[3], options.max_bytes, path);
  unsigned long long volumes = 1;
  for (int i = 4; i <= 7; ++i) {
    if (d[i] < 1) throw InputError(path + ": invalid dimensions (dim[" + std::to_string(i) + "] = " +
                                   std::to_string(d[i]) + ")");
    volumes *= static_cast<unsigned long long>(d[i]);
  }
  int bpv = supported_bytes_per_voxel(h.datatype);
  if (bpv == 0)
    throw InputError(path + ": unsupported NIfTI datatype " + std::to_string(h.datatype) + " (" +
                     nifti_datatype_string(h.datatype) + "); scalar integer or float voxels are needed");
  unsigned long long bytes = static_cast<unsigned long long>(d[1]) * d[2] * d[3] * bpv;
  if (volumes > 1) spdlog::warn("{}: {} volumes; using the first", path, volumes);
  if (volumes > (1ULL << 40) / bytes)  // only for the file-size check below, which must not overflow
    throw InputError(path + ": absurd number of volumes (" + std::to_string(volumes) + ")");
  return bytes * volumes;
}

Affine nifti_affine_lps(const nifti_image& nim, const std::string& path) {
  // niftilib has already built both matrices: qto_xyz falls back to pixdim scaling when qform_code is 0.
  const mat44& m = nim.sform_code > 0 ? nim.sto_xyz : nim.qto_xyz;
  Affine a;
  for (int r = 0; r < 3; ++r) {
    float sign = r < 2 ? -1.f : 1.f;  // RAS -> LPS
    for (int c = 0; c < 3; ++c) a.A.m[r][c] = sign * m.m[r][c];
    a.t[r] = sign * m.m[r][3];
  }
  Affine inverse;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(a.A.m[r][c])) throw InputError(path + ": the voxel-to-world matrix is not finite");
  if (!std::isfinite(a.t.x) || !std::isfinite(a.t.y) || !std::isfinite(a.t.z) || !invert(a, inverse))
    throw InputError(path + ": the voxel-to-world matrix is singular or not finite (check pixdim and sform)");
  return a;
}


// Deflate cannot expand data by more than about 1032:1 (zlib's documented bound for a stream of zeros), so a
// gzip file of S bytes holds at most this many bytes; a header promising more is corrupt, whatever it says.
unsigned long long gzip_capacity(unsigned long long compressed_bytes) { return 1032ULL * compressed_bytes + 65536; }

// Reads the first volume's bytes with znzlib. Not nifti_image_load: that silently turns NaN/Inf floats
// into 0 (hiding them from sanitize_voxels' count) and zero-fills a short gzip stream.
// A gzip stream's length is known only once it is read, so its buffer grows with the data actually read (in
// steps of 64 MiB, at most to what the header promises): a corrupt header in a small file cannot make the
// loader allocate gigabytes. An uncompressed file's length has been checked against the header already.
std::vector<char> read_first_volume(const nifti_image& nim, const std::string& data_file, bool gzip) {
  const std::size_t bytes = static_cast<std::size_t>(nim.nx) * nim.ny * nim.nz * nim.nbyper;
  constexpr std::size_t kStep = std::size_t(64) << 20;
  std::vector<char> data(gzip ? std::min(bytes, kStep) : bytes);
  znzFile fp = znzopen(data_file.c_str(), "rb", nifti_is_gzfile(data_file.c_str()));
  if (znz_isnull(fp)) throw InputError(data_file + ": cannot open the voxel data");
  std::size_t got = 0;
  if (znzseek(fp, nim.iname_offset, SEEK_SET) >= 0) {  // fseek gives 0, gzseek the new offset
    while (got < bytes) {
      if (got == data.size()) data.resize(std::min(bytes, std::max(data.size() * 2, data.size() + kStep)));
      // gzip reads are limited to what fits an int: read in chunks
      std::size_t chunk = std::min<std::size_t>(data.size() - got, std::size_t(1) << 30);
      std::size_t n = znzread(data.data() + got, 1, chunk, fp);
      if (n == 0 || n == static_cast<std::size_t>(-1)) break;
      got += n;
    }
  }
  znzclose(fp);
  if (got < bytes)
    throw InputError(data_file + ": truncated or corrupt voxel data (read " + std::to_string(got) + " of the " +
                     std::to_string(bytes) + " bytes the header promises)");
  if (nim.byteorder != nifti_short_order() && nim.nbyper > 1)
    nifti_swap_Nbytes(static_cast<std::size_t>(nim.nx) * nim.ny * nim.nz, nim.nbyper, data.data());
  return data;
}

}  // namespace

Volume load_nifti(const std::string& path, const LoadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such file");

  int swapped = 0;
  std::unique_ptr<nifti_1_header, HeaderFree> header(nifti_read_header(path.c_str(), &swapped, 0));
  if (!header) throw InputError(path + ": cannot read a NIfTI-1 header (file too short, corrupt or not NIfTI)");
  unsigned long long data_bytes = validate_header(*header, options, path);

  nifti_set_debug_level(0);
  std::unique_ptr<nifti_image, ImageFree> nim(nifti_image_read(path.c_str(), 0));
  if (!nim) throw InputError(path + ": niftilib refused the header (see its message above)");

  // Compare the file's length with what the header promises, for a clear message: exactly for uncompressed
  // data, through deflate's largest expansion for gzip.
  std::string data_file = nim->iname ? nim->iname : path;
  const bool gzip = is_gzip_name(data_file);
  const auto size = static_cast<unsigned long long>(std::filesystem::file_size(data_file, ec));
  const unsigned long long need = static_cast<unsigned long long>(nim->iname_offset) + data_bytes;
  if (ec)
    throw InputError(data_file + ": cannot read the voxel data file (" + ec.message() + ")");
  if (!gzip && size < need)
    throw InputError(data_file + ": truncated: the header needs " + std::to_string(need) +
                     " bytes (voxel data from offset " + std::to_string(nim->iname_offset) + "), the file has " +
                     std::to_string(size));
  if (gzip && gzip_capacity(size) < need)
    throw InputError(data_file + ": truncated or corrupt: the header promises " + std::to_string(need) +
                     " bytes, more than a " + std::to_string(size) + "-byte gzip file can hold");
  std::vector<char> data = read_first_volume(*nim, data_file, gzip);

  Volume v;
  v.format = "NIfTI";
  v.source = path;
  v.dims = {nim->nx, nim->ny, nim->nz};
  v.index_to_patient = nifti_affine_lps(*nim, path);
  ValueMapping mapping = resolve_mapping(options, nim->scl_slope, nim->scl_inter, false, path);
  v.units = mapping.units;
  convert_any(nim->datatype, data.data(), v.voxel_count(), mapping, v.voxels);
  sanitize_and_report(v);
  return v;
}

}  // namespace fdvr

#else

namespace fdvr {
Volume load_nifti(const std::string& path, const LoadOptions&) {
  throw InputError(path + ": focusdvr was built without NIfTI support (FOCUSDVR_NIFTI=OFF)");
}
}  // namespace fdvr

#endif
