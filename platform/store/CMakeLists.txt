# focusdvr_store: the study store (files + SQLite index, see README.md). Needs SQLite and DCMTK's dcmdata (headers
# of received or imported instances); switched off with a warning when either is missing.
if(NOT SQLite3_FOUND OR NOT DCMTK_FOUND)
  message(WARNING "SQLite3 or DCMTK not found: the study store and DICOM networking are off "
                  "(install libsqlite3-dev libdcmtk-dev)")
  return()
endif()
add_library(focusdvr_store STATIC study_store.cpp instance_header.cpp cached_parse.cpp)
target_include_directories(focusdvr_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
target_link_libraries(focusdvr_store PUBLIC focusdvr_io PRIVATE SQLite::SQLite3 DCMTK::dcmdata focusdvr_headers)
