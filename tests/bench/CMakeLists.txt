# The bench's image metrics against hand-computed values.
if(TARGET focusdvr_bench_metrics)
  focusdvr_add_test(test_bench_metrics test_metrics.cpp)
  target_link_libraries(test_bench_metrics PRIVATE focusdvr_bench_metrics)
endif()
