# Numerical stability on stiff media, extreme geometry and extreme lens settings (CPU backend, small images).
focusdvr_add_test(test_stability
  stability_util.cpp test_stiff_media.cpp test_extreme_geometry.cpp test_extreme_lens.cpp test_long_rays.cpp)
target_link_libraries(test_stability PRIVATE focusdvr_scene)
