# focusdvr_io: volume loading (NIfTI through niftilib, DICOM series through GDCM), NIfTI export and the
# JSON volume description. Either format may be switched off (FOCUSDVR_NIFTI / FOCUSDVR_DICOM); the
# loader then still builds and says "built without ... support" when asked for that format.
get_filename_component(focusdvr_io_root "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

# kernels/volume.cpp belongs to the renderer's libraries (focusdvr_kernels_common, inside focusdvr_core).
# Link the lightest one that exists; without either (a partial tree), compile it privately here. The root
# adds kernels before platform, so the real targets win when present.
if(NOT TARGET focusdvr_kernels_common AND NOT TARGET focusdvr_core)
  add_library(focusdvr_io_volume OBJECT ${focusdvr_io_root}/kernels/volume.cpp)
  target_include_directories(focusdvr_io_volume PUBLIC ${focusdvr_io_root})
  set(focusdvr_io_core $<TARGET_OBJECTS:focusdvr_io_volume>)
endif()

add_library(focusdvr_io STATIC
  load_volume.cpp
  value_mapping.cpp
  volume_json.cpp
  nifti_loader.cpp
  nifti_export.cpp
  dicom_series.cpp
  dicom_resample.cpp
  ${focusdvr_io_core})
target_include_directories(focusdvr_io PUBLIC ${focusdvr_io_root})
target_link_libraries(focusdvr_io PUBLIC focusdvr_headers PRIVATE OpenMP::OpenMP_CXX focusdvr_os)
if(TARGET focusdvr_kernels_common)
  target_link_libraries(focusdvr_io PUBLIC focusdvr_kernels_common)
elseif(TARGET focusdvr_core)
  target_link_libraries(focusdvr_io PUBLIC focusdvr_core)
endif()

find_package(nlohmann_json QUIET)
if(nlohmann_json_FOUND)
  target_link_libraries(focusdvr_io PRIVATE nlohmann_json::nlohmann_json)
endif()  # else from FOCUSDVR_HEADERS_DIR through focusdvr_headers

if(FOCUSDVR_NIFTI)
  target_link_libraries(focusdvr_io PRIVATE focusdvr_nifti)
  target_compile_definitions(focusdvr_io PRIVATE FOCUSDVR_HAVE_NIFTI=1)
endif()
if(FOCUSDVR_DICOM)
  target_include_directories(focusdvr_io SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
  target_link_libraries(focusdvr_io PRIVATE gdcmMSFF gdcmDSED gdcmCommon)
  target_compile_definitions(focusdvr_io PRIVATE FOCUSDVR_HAVE_DICOM=1)
endif()
