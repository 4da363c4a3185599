# focusdvr_dicomnet: the storage SCP and the query/retrieve SCU (DCMTK dcmnet), writing into focusdvr_store.
# focusdvr_dicom_names: the transfer-syntax names and AE-title check alone (no DCMTK), for config validation.
add_library(focusdvr_dicom_names STATIC transfer_syntaxes.cpp)
target_include_directories(focusdvr_dicom_names PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
if(NOT TARGET focusdvr_store)
  return()
endif()
add_library(focusdvr_dicomnet STATIC storage_scp.cpp qr_scu.cpp importer.cpp)
target_include_directories(focusdvr_dicomnet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
target_link_libraries(focusdvr_dicomnet PUBLIC focusdvr_store focusdvr_dicom_names PRIVATE DCMTK::dcmnet DCMTK::dcmdata focusdvr_headers
                      Threads::Threads)
