focusdvr_add_test(test_renderer
  test_permutation.cpp test_lens.cpp test_fbcc.cpp test_transfer_function.cpp
  test_raycast.cpp test_blur_modes.cpp test_convergence.cpp test_focal_plane.cpp test_prefilter.cpp)
target_link_libraries(test_renderer PRIVATE focusdvr_scene)

# CPU against CUDA: skips with a reason where no GPU is present (CI); runs on the device machine.
focusdvr_add_test(test_gpu_agreement test_gpu_agreement.cpp)
target_link_libraries(test_gpu_agreement PRIVATE focusdvr_scene)

# The CPU's SIMD packet caster against the reference caster, on every SIMD target this machine runs.
focusdvr_add_test(test_cpu_packet test_cpu_packet.cpp)
target_link_libraries(test_cpu_packet PRIVATE focusdvr_scene)
