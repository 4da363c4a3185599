# Finds the libraries focusdvr uses. Header-only ones (toml++, CLI11, nlohmann-json, spdlog+fmt in
# header-only mode) may also come from a folder named by FOCUSDVR_HEADERS_DIR, which is how the
# headless tools are built on a bare GPU machine (see scripts/device-headers.sh).
set(FOCUSDVR_HEADERS_DIR "" CACHE PATH "Extra include folder with header-only dependencies")

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
# Highway (libhwy-dev): the CPU packet caster's SIMD with run-time target dispatch (kernels/cpu_packet_caster.cpp).
find_package(hwy QUIET)
if(NOT hwy_FOUND)
  message(STATUS "Highway (libhwy-dev) not found: the CPU renders full focus with the per-pixel reference caster only")
endif()

add_library(focusdvr_headers INTERFACE)
if(FOCUSDVR_HEADERS_DIR)
  target_include_directories(focusdvr_headers SYSTEM INTERFACE ${FOCUSDVR_HEADERS_DIR})
endif()

# spdlog: the compiled Debian library when present, else header-only with header-only fmt.
find_package(spdlog QUIET)
if(spdlog_FOUND)
  target_link_libraries(focusdvr_headers INTERFACE spdlog::spdlog)
else()
  target_compile_definitions(focusdvr_headers INTERFACE SPDLOG_HEADER_ONLY SPDLOG_FMT_EXTERNAL FMT_HEADER_ONLY)
endif()
find_package(tomlplusplus QUIET)
if(tomlplusplus_FOUND)
  target_link_libraries(focusdvr_headers INTERFACE tomlplusplus::tomlplusplus)
endif()

find_package(PNG QUIET)
find_package(ZLIB QUIET)

if(FOCUSDVR_NIFTI)
  find_path(NIFTI_INCLUDE_DIR nifti1_io.h PATH_SUFFIXES nifti)
  find_library(NIFTI_IO_LIBRARY niftiio)
  find_library(NIFTI_ZNZ_LIBRARY znz)
  if(NIFTI_INCLUDE_DIR AND NIFTI_IO_LIBRARY AND NIFTI_ZNZ_LIBRARY AND ZLIB_FOUND)
    add_library(focusdvr_nifti INTERFACE)
    target_include_directories(focusdvr_nifti SYSTEM INTERFACE ${NIFTI_INCLUDE_DIR})
    target_link_libraries(focusdvr_nifti INTERFACE ${NIFTI_IO_LIBRARY} ${NIFTI_ZNZ_LIBRARY} ZLIB::ZLIB m)
  else()
    message(WARNING "niftilib not found: NIfTI loading is off (install libnifti-dev)")
    set(FOCUSDVR_NIFTI OFF)
  endif()
endif()

if(FOCUSDVR_DICOM)
  find_package(GDCM QUIET)
  if(NOT GDCM_FOUND)
    message(WARNING "GDCM not found: DICOM loading is off (install libgdcm-dev)")
    set(FOCUSDVR_DICOM OFF)
  endif()
endif()

# GoogleTest: the installed package, or its sources (FOCUSDVR_GTEST_SOURCE_DIR, e.g. Debian's /usr/src/googletest
# carried to a bare GPU machine).
set(FOCUSDVR_GTEST_SOURCE_DIR "" CACHE PATH "GoogleTest sources to build when no installed GoogleTest is found")
find_package(GTest QUIET)
if(FOCUSDVR_TESTS AND NOT GTest_FOUND AND FOCUSDVR_GTEST_SOURCE_DIR)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(${FOCUSDVR_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest_main ALIAS gtest_main)
    add_library(GTest::gmock ALIAS gmock)
  endif()
  set(GTest_FOUND TRUE)
endif()
if(FOCUSDVR_TESTS AND NOT GTest_FOUND)
  message(WARNING "GoogleTest not found: tests are off")
  set(FOCUSDVR_TESTS OFF)
endif()

# The study store and DICOM networking (platform/store, platform/dicomnet): SQLite for the index, DCMTK (dcmnet
# for the network, dcmdata for instance headers). Found here so that the tests see the same imported targets.
find_package(SQLite3 QUIET)
if(FOCUSDVR_DICOM)
  find_package(DCMTK QUIET CONFIG)
endif()
