if(NOT TARGET focusdvr_input)
  return()  # FOCUSDVR_INPUT is off
endif()
focusdvr_add_test(test_input
  test_report_descriptor.cpp
  test_hid_decoders.cpp
  test_evdev_decoder.cpp
  test_gpio.cpp
  test_bindings.cpp
  test_recordings.cpp
  test_hub.cpp
)
target_link_libraries(test_input PRIVATE focusdvr_input)
target_compile_definitions(test_input PRIVATE FOCUSDVR_INPUT_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
                                              FOCUSDVR_INPUT_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/../../config")
