# Included from app/CMakeLists.txt after the kiosk, whose config reader it uses.
# focusdvr-dicom: the DICOM intake (echo, find, move, get, listen, import, list). Needs DCMTK, SQLite and the
# kiosk config reader.
if(TARGET focusdvr_dicomnet AND TARGET focusdvr_kiosk_core)
  add_executable(focusdvr-dicom ${CMAKE_CURRENT_LIST_DIR}/dicom_main.cpp)
  target_link_libraries(focusdvr-dicom PRIVATE focusdvr_dicomnet focusdvr_kiosk_core focusdvr_headers)
  foreach(dep CLI11::CLI11 nlohmann_json::nlohmann_json)
    if(TARGET ${dep})
      target_link_libraries(focusdvr-dicom PRIVATE ${dep})
    endif()
  endforeach()
endif()
