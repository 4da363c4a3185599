# focusdvr-bench: needs only C++ (and CUDA when the backend is built): no display, input or DICOM libraries.
find_package(CLI11 QUIET CONFIG)
find_package(nlohmann_json QUIET)

# Image error metrics, a library of their own so the tests can check them against hand-computed values.
add_library(focusdvr_bench_metrics STATIC metrics.cpp)
target_include_directories(focusdvr_bench_metrics PUBLIC ${CMAKE_SOURCE_DIR})

add_executable(focusdvr-bench bench_main.cpp bench_runner.cpp bench_report.cpp rocking_bench.cpp)
target_link_libraries(focusdvr-bench PRIVATE focusdvr_bench_metrics focusdvr_scene focusdvr_image_io focusdvr_headers
                                             OpenMP::OpenMP_CXX)
target_compile_definitions(focusdvr-bench PRIVATE FOCUSDVR_BENCH_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes")
# The GPU texture microbench (the ceiling the renderer's fetch-only path is compared with), with the CUDA backend.
if(FOCUSDVR_CUDA)
  target_sources(focusdvr-bench PRIVATE texture_ceiling.cu)
  target_compile_definitions(focusdvr-bench PRIVATE FOCUSDVR_BENCH_TEXTURE_CEILING=1)
endif()
if(TARGET CLI11::CLI11)
  target_link_libraries(focusdvr-bench PRIVATE CLI11::CLI11)
endif()
if(TARGET nlohmann_json::nlohmann_json)
  target_link_libraries(focusdvr-bench PRIVATE nlohmann_json::nlohmann_json)
endif()

# focusdvr-bench-intake: open-to-first-frame of a study-store series (scripts/bench/dicom-intake.sh).
if(TARGET focusdvr_store)
  add_executable(focusdvr-bench-intake intake_bench.cpp)
  target_link_libraries(focusdvr-bench-intake PRIVATE focusdvr_store focusdvr_scene focusdvr_headers)
  foreach(dep CLI11::CLI11 nlohmann_json::nlohmann_json)
    if(TARGET ${dep})
      target_link_libraries(focusdvr-bench-intake PRIVATE ${dep})
    endif()
  endforeach()
endif()
