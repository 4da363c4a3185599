if(TARGET focusdvr_study)
  focusdvr_add_test(test_study
    statistics_test.cpp
    study_file_test.cpp
    question_edit_test.cpp
    session_test.cpp
    storage_test.cpp
    analysis_test.cpp)
  target_link_libraries(test_study PRIVATE focusdvr_study)
endif()
