// NIfTI-1 export of exactly what the renderer samples: float32 values, the volume's grid and geometry.
// Patient LPS is written back as NIfTI RAS. sform and qform carry the same matrix with code 1
// (NIFTI_XFORM_SCANNER_ANAT: scanner-based patient coordinates, as for DICOM-derived data); a sheared grid
// cannot be a qform (rotation + scaling only), so then only the sform is set.
#include "platform/error.h"
#include "platform/io/volume_io.h"

#if FOCUSDVR_HAVE_NIFTI

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <spdlog/spdlog.h>

#include <nifti1_io.h>

namespace fdvr {
namespace {

mat44 ras_matrix(const Affine& lps) {
  mat44 m{};
  for (int r = 0; r < 3; ++r) {
    float sign = r < 2 ? -1.f : 1.f;
    for (int c = 0; c < 3; ++c) m.m[r][c] = sign * lps.A.m[r][c];
    m.m[r][3] = sign * lps.t[r];
  }
  m.m[3][3] = 1.f;
  return m;
}

}  // namespace

void export_nifti(const Volume& volume, const std::string& path) {
  const Int3 d = volume.dims;
  if (d.x < 1 || d.y < 1 || d.z < 1 || d.x > 32767 || d.y > 32767 || d.z > 32767)
    throw InputError(path + ": cannot export a " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" +
                     std::to_string(d.z) + " volume as NIfTI-1 (each dimension must be 1..32767)");
  if (volume.voxels.size() != volume.voxel_count())
    throw InputError(path + ": volume has " + std::to_string(volume.voxels.size()) + " voxels for dims " +
                     std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z));
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  bool gz = lower.size() > 7 && lower.compare(lower.size() - 7, 7, ".nii.gz") == 0;
  bool nii = lower.size() > 4 && lower.compare(lower.size() - 4, 4, ".nii") == 0;
  if (!gz && !nii) throw InputError(path + ": export name must end in .nii or .nii.gz");
  {
    std::ofstream probe(path, std::ios::binary | std::ios::trunc);  // a clear message for a bad folder
    if (!probe) throw InputError(path + ": cannot create the file");
  }

  int dims[8] = {3, d.x, d.y, d.z, 1, 1, 1, 1};
  nifti_image* nim = nifti_make_new_nim(dims, NIFTI_TYPE_FLOAT32, 0);
  if (!nim) throw InputError(path + ": niftilib could not create an image header");
  struct Release {
    nifti_image* nim;
    ~Release() {
      nim->data = nullptr;  // borrowed from the volume
      nifti_image_free(nim);
    }
  } release{nim};

  Vec3 spacing = volume.spacing();
  nim->dx = nim->pixdim[1] = spacing.x;
  nim->dy = nim->pixdim[2] = spacing.y;
  nim->dz = nim->pixdim[3] = spacing.z;
  nim->xyz_units = NIFTI_UNITS_MM;
  nim->scl_slope = 0.f;  // values are stored as they are
  nim->scl_inter = 0.f;
  float lo, hi;
  value_range(volume, lo, hi);
  nim->cal_min = lo;
  nim->cal_max = hi;
  std::snprintf(nim->descrip, sizeof nim->descrip, "focusdvr export, units %s", volume.units.c_str());

  nim->sform_code = NIFTI_XFORM_SCANNER_ANAT;
  nim->sto_xyz = ras_matrix(volume.index_to_patient);
  nim->sto_ijk = nifti_mat44_inverse(nim->sto_xyz);
  float qfac, dx, dy, dz;
  nifti_mat44_to_quatern(nim->sto_xyz, &nim->quatern_b, &nim->quatern_c, &nim->quatern_d, &nim->qoffset_x,
                         &nim->qoffset_y, &nim->qoffset_z, &dx, &dy, &dz, &qfac);
  nim->qfac = qfac;
  nim->qto_xyz = nifti_quatern_to_mat44(nim->quatern_b, nim->quatern_c, nim->quatern_d, nim->qoffset_x,
                                        nim->qoffset_y, nim->qoffset_z, nim->dx, nim->dy, nim->dz, qfac);
  nim->qto_ijk = nifti_mat44_inverse(nim->qto_xyz);
  float worst = 0.f;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(nim->qto_xyz.m[r][c] - nim->sto_xyz.m[r][c]));
  nim->qform_code = worst <= 1e-4f * std::max({spacing.x, spacing.y, spacing.z}) ? NIFTI_XFORM_SCANNER_ANAT : 0;
  if (nim->qform_code == 0) spdlog::warn("{}: sheared grid, written as sform only (no qform)", path);

  nim->nifti_type = NIFTI_FTYPE_NIFTI1_1;
  if (nifti_set_filenames(nim, path.c_str(), 0, 1) != 0)
    throw InputError(path + ": niftilib does not accept this file name");
  nim->data = const_cast<float*>(volume.voxels.data());
  nifti_image_write(nim);  // void: success is checked on the file below

  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  unsigned long long expected = 352ULL + 4ULL * volume.voxel_count();
  if (nii && (ec || size != expected))
    throw InputError(path + ": writing failed (" + std::to_string(ec ? 0ULL : (unsigned long long)size) +
                     " bytes written of " + std::to_string(expected) + "; disk full?)");
  if (gz) {
    nifti_image* back = nifti_image_read(path.c_str(), 1);
    bool ok = back && back->data && back->nvox == volume.voxel_count();
    if (back) nifti_image_free(back);
    if (!ok) throw InputError(path + ": writing failed (the file does not read back; disk full?)");
  }
}

}  // namespace fdvr

#else

namespace fdvr {
void export_nifti(const Volume&, const std::string& path) {
  throw InputError(path + ": focusdvr was built without NIfTI support (FOCUSDVR_NIFTI=OFF)");
}
}  // namespace fdvr

#endif
