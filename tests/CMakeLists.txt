include(GoogleTest)
# Shared scan data lives beside the checkout; tests that need it skip with a reason when it is absent.
set(FOCUSDVR_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder with the shared CT scans")

# One folder of suites per area; each folder's CMakeLists defines its test executables.
function(focusdvr_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE FOCUSDVR_SHARED_DATA="${FOCUSDVR_SHARED_DATA}"
                                             FOCUSDVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

file(GLOB test_areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${test_areas})
  if(IS_DIRECTORY ${area} AND EXISTS ${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
