// Helpers for the DICOM tests: copies of the shared series in a temp folder, edited with GDCM.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace fdvr::test {

// The series' file names (sorted), empty when the shared data is absent.
std::vector<std::string> series_files();

// Copies each file of the shared series to dir/<new_names[i]>.
void copy_series(const std::string& dir, const std::vector<std::string>& new_names);

// In-place edits of one copied slice, through GDCM.
void set_series_uid(const std::string& file, const std::string& uid);
void shrink_to(const std::string& file, int cols, int rows);  // also cuts the pixel data to match
void set_orientation(const std::string& file, const std::string& iop);
void set_patient(const std::string& file, const std::string& name, const std::string& id, const std::string& date);
void set_modality(const std::string& file, const std::string& modality);
// Keeps only the first `bytes` of the pixel data element's value (its length says so: a "short" slice).
void shorten_pixel_data(const std::string& file, std::size_t bytes);
std::string read_tag_string(const std::string& file, unsigned short group, unsigned short element);

// One slice as HU (raw * RescaleSlope + RescaleIntercept), read here with GDCM, cols x rows.
struct TestSlice {
  int cols = 0, rows = 0;
  double position[3] = {0, 0, 0}, row_dir[3] = {0, 0, 0}, col_dir[3] = {0, 0, 0}, spacing[2] = {0, 0};
  std::vector<float> hu;
};
TestSlice read_slice(const std::string& file);

}  // namespace fdvr::test
