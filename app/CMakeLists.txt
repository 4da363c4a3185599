add_subdirectory(scene)
add_subdirectory(cli)
foreach(part bench study kiosk)  # study before kiosk: the kiosk links it when present
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
include(cli/dicom.cmake)  # focusdvr-dicom needs the kiosk's config reader
