# test_store: the study store alone. test_dicomnet: the SCP and the SCU against real peers on loopback (Orthanc,
# DCMTK's storescu/echoscu/findscu, focusdvr-dicom itself for the kill -9 test). Label "dicomnet".
if(NOT TARGET focusdvr_dicomnet)
  return()
endif()
set(util ../io/test_dicom_util.cpp ../io/test_io_util.cpp)
focusdvr_add_test(test_store test_store.cpp ${util})
focusdvr_add_test(test_dicomnet test_dicomnet.cpp test_import.cpp peers.cpp ../kiosk/child_process.cpp ${util})
foreach(t test_store test_dicomnet)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../io ${CMAKE_CURRENT_SOURCE_DIR}/../kiosk
                                          ${CMAKE_SOURCE_DIR})
  target_include_directories(${t} SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
  target_link_libraries(${t} PRIVATE focusdvr_dicomnet focusdvr_io gdcmMSFF gdcmDSED gdcmCommon focusdvr_headers)
endforeach()
if(TARGET focusdvr-dicom)
  target_compile_definitions(test_dicomnet PRIVATE FOCUSDVR_DICOM_BIN="$<TARGET_FILE:focusdvr-dicom>")
  add_dependencies(test_dicomnet focusdvr-dicom)
endif()
