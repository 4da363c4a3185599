# test_render_cli: focusdvr-render as a user runs it (stdout only JSON, the series choice on every path, messages
# naming the source kind). The DICOM copies are edited with the io tests' GDCM helpers.
if(TARGET focusdvr-render AND FOCUSDVR_DICOM)
  focusdvr_add_test(test_render_cli test_render_cli.cpp ../io/test_dicom_util.cpp ../io/test_io_util.cpp)
  target_include_directories(test_render_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../io ${CMAKE_SOURCE_DIR})
  target_include_directories(test_render_cli SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
  target_link_libraries(test_render_cli PRIVATE focusdvr_io gdcmMSFF gdcmDSED gdcmCommon focusdvr_headers)
  find_package(nlohmann_json QUIET)
  if(nlohmann_json_FOUND)
    target_link_libraries(test_render_cli PRIVATE nlohmann_json::nlohmann_json)
  endif()
  target_compile_definitions(test_render_cli PRIVATE FOCUSDVR_RENDER_BIN="$<TARGET_FILE:focusdvr-render>")
  add_dependencies(test_render_cli focusdvr-render)
endif()
