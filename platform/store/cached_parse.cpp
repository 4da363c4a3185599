// The once-at-arrival parse of a ready series: what the DICOM loader makes of its folder, kept as a float NIfTI
// (exactly what the renderer samples, see export_nifti) in root/cache/. Opening the series then reads one file.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <spdlog/spdlog.h>

#include "platform/store/study_store.h"

namespace fdvr::store {

bool parse_once(StudyStore& store, const SeriesInfo& s) {
  const std::string cache = store.config().root + "/cache/" + s.series_uid;
  try {
    LoadOptions o;
    o.series_uid = s.series_uid;
    const Volume v = load_volume(s.folder, o);
    // Written under a temporary name and renamed: a reader never sees half a cache.
    const std::string tmp = cache + ".part.nii";
    export_nifti(v, tmp);
    std::error_code ec;
    if (v.units != "HU") std::ofstream(cache + ".raw") << v.units << "\n";
    else std::filesystem::remove(cache + ".raw", ec);
    std::filesystem::rename(tmp, cache + ".nii");
    return true;
  } catch (const std::exception& e) {
    spdlog::warn("store: series {} does not load ({}); it stays in the store as received", s.series_uid, e.what());
    return false;
  }
}

}  // namespace fdvr::store
