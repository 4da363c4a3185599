# test_io: volume loading (NIfTI, DICOM), resampling of tilted/unevenly spaced stacks, export, JSON.
set(io_tests test_io_util.cpp test_dicom_resample.cpp test_volume_json.cpp test_format_support.cpp test_isolated_child.cpp test_atomic_file.cpp)
if(FOCUSDVR_NIFTI)
  list(APPEND io_tests test_nifti_loader.cpp test_nifti_bad_input.cpp test_nifti_export.cpp)
endif()
if(FOCUSDVR_DICOM)
  list(APPEND io_tests test_dicom_util.cpp test_dicom_series.cpp test_dicom_bad_input.cpp test_dicom_transfer_syntaxes.cpp
       test_dicom_multiframe.cpp)
endif()
if(FOCUSDVR_NIFTI AND FOCUSDVR_DICOM)
  list(APPEND io_tests test_dicom_vs_dcm2niix.cpp)
endif()
focusdvr_add_test(test_io ${io_tests})
target_link_libraries(test_io PRIVATE focusdvr_io focusdvr_os)
find_package(nlohmann_json QUIET)
if(nlohmann_json_FOUND)
  target_link_libraries(test_io PRIVATE nlohmann_json::nlohmann_json)
endif()
target_compile_definitions(test_io PRIVATE FOCUSDVR_TEST_HAVE_NIFTI=$<BOOL:${FOCUSDVR_NIFTI}>
                                          FOCUSDVR_TEST_HAVE_DICOM=$<BOOL:${FOCUSDVR_DICOM}>)
if(FOCUSDVR_NIFTI)
  # The tests write hand-made headers with nifti1.h's struct and read gzip bytes themselves.
  target_link_libraries(test_io PRIVATE focusdvr_nifti)
endif()
if(FOCUSDVR_DICOM)
  # The tests make bad series (changed UIDs, other sizes) with GDCM.
  target_include_directories(test_io SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
  target_link_libraries(test_io PRIVATE gdcmMSFF gdcmDSED gdcmCommon)
endif()
