if(NOT TARGET focusdvr_kiosk_core)
  return()
endif()
find_package(nlohmann_json QUIET)
focusdvr_add_test(test_kiosk
  test_controls.cpp test_script.cpp test_kms_select.cpp test_kiosk_config.cpp test_quality_focus.cpp
  test_kiosk_runs.cpp test_present.cpp test_kiosk_replay.cpp test_kiosk_default_devices.cpp test_sample_window.cpp
  test_console_lock.cpp test_kiosk_watchdog.cpp test_kiosk_still_view.cpp child_process.cpp test_rocking.cpp
  test_focus_along.cpp test_browser_model.cpp test_kiosk_messages.cpp test_skip_choice.cpp
  ${CMAKE_SOURCE_DIR}/app/kiosk/study_layout.cpp)
target_include_directories(test_kiosk PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_kiosk PRIVATE focusdvr_kiosk_core focusdvr_image_io)
if(TARGET nlohmann_json::nlohmann_json)
  target_link_libraries(test_kiosk PRIVATE nlohmann_json::nlohmann_json)
endif()
# The end-to-end tests run the real program as a child process.
add_dependencies(test_kiosk focusdvr)
target_compile_definitions(test_kiosk PRIVATE FOCUSDVR_KIOSK_BIN="$<TARGET_FILE:focusdvr>"
                                              FOCUSDVR_TEST_HAVE_SYSTEMD=$<BOOL:${FDVR_SYSTEMD_FOUND}>)

# Study mode in the kiosk (app/kiosk/study_*): unit tests and scripted headless sessions against the database.
if(TARGET focusdvr_study)
  focusdvr_add_test(test_study_mode test_study_mode.cpp test_study_mode_runs.cpp test_study_trust.cpp
    test_study_real_ct.cpp child_process.cpp
    ${CMAKE_SOURCE_DIR}/app/kiosk/study_pick.cpp ${CMAKE_SOURCE_DIR}/app/kiosk/study_scene_toml.cpp
    ${CMAKE_SOURCE_DIR}/app/kiosk/study_layout.cpp)
  target_include_directories(test_study_mode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_study_mode PRIVATE focusdvr_kiosk_core focusdvr_study focusdvr_image_io)
  add_dependencies(test_study_mode focusdvr)
  target_compile_definitions(test_study_mode PRIVATE FOCUSDVR_KIOSK_BIN="$<TARGET_FILE:focusdvr>")
  # The author's question editor: its text field alone, and edited on screen in a window (Xvfb, xdotool).
  target_sources(test_study_mode PRIVATE test_question_editor.cpp test_study_questions.cpp
    ${CMAKE_SOURCE_DIR}/app/kiosk/question_editor.cpp)
endif()

# The study browser on a real study store (platform/store), series made with GDCM from the shared CT head.
if(TARGET focusdvr_store)
  # The PACS test starts Orthanc with tests/dicomnet's helper.
  focusdvr_add_test(test_kiosk_browser test_kiosk_browser.cpp child_process.cpp ../dicomnet/peers.cpp)
  target_include_directories(test_kiosk_browser PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}
                                                        ${CMAKE_SOURCE_DIR}/tests/dicomnet)
  target_include_directories(test_kiosk_browser SYSTEM PRIVATE ${GDCM_INCLUDE_DIRS})
  target_link_libraries(test_kiosk_browser PRIVATE focusdvr_store gdcmMSFF gdcmDSED gdcmCommon)
  if(TARGET nlohmann_json::nlohmann_json)
    target_link_libraries(test_kiosk_browser PRIVATE nlohmann_json::nlohmann_json)
  endif()
  add_dependencies(test_kiosk_browser focusdvr)
  target_compile_definitions(test_kiosk_browser PRIVATE FOCUSDVR_KIOSK_BIN="$<TARGET_FILE:focusdvr>")
endif()
