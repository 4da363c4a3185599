add_subdirectory(io)
if(FOCUSDVR_KIOSK AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/display/CMakeLists.txt)
  add_subdirectory(display)
endif()
