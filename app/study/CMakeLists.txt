# Reader study mode (thesis chapter 5) without a display: study files, the session state machine, crash-safe
# storage and the analysis. The kiosk draws and feeds input; everything else lives here.
if(NOT FOCUSDVR_STUDY)
  return()
endif()

find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math
find_package(CLI11 CONFIG QUIET)   # header-only; /usr/include is enough when the config package is missing
if(NOT tomlplusplus_FOUND)
  find_package(tomlplusplus REQUIRED)
endif()

add_library(focusdvr_study STATIC
  method_code.cpp
  study_file.cpp
  study_file_edit.cpp
  authoring.cpp
  session.cpp
  study_db.cpp
  measures.cpp
  statistics.cpp
  report.cpp
  simulated_reader.cpp)
target_include_directories(focusdvr_study PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(focusdvr_study PUBLIC focusdvr_headers focusdvr_os SQLite::SQLite3 Boost::headers tomlplusplus::tomlplusplus)

add_executable(focusdvr-study-analyze analyze_main.cpp)
target_link_libraries(focusdvr-study-analyze PRIVATE focusdvr_study)
if(TARGET CLI11::CLI11)
  target_link_libraries(focusdvr-study-analyze PRIVATE CLI11::CLI11)
endif()

add_executable(focusdvr-study-simulate simulate_main.cpp)
target_link_libraries(focusdvr-study-simulate PRIVATE focusdvr_study)
if(TARGET CLI11::CLI11)
  target_link_libraries(focusdvr-study-simulate PRIVATE CLI11::CLI11)
endif()
