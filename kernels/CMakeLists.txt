# The renderer. The per-pixel code lives in headers (raycast.h and what it includes) and is compiled twice:
# by the host compiler into the CPU backend and by nvcc into the CUDA backend.

# Host-side pieces both backends use: volume helpers, TF baking, sampling tables, variant selection.
add_library(focusdvr_kernels_common STATIC
  volume.cpp
  transfer_function.cpp
  sampling_tables.cpp
  variant.cpp
  empty_space.cpp
  focal_plane.cpp)
target_include_directories(focusdvr_kernels_common PUBLIC ${CMAKE_SOURCE_DIR})
# The empty-space bricks are built in parallel (empty_space.cpp).
target_link_libraries(focusdvr_kernels_common PRIVATE OpenMP::OpenMP_CXX)

if(FOCUSDVR_CUDA)
  add_library(focusdvr_cuda STATIC render_cuda.cu)
  target_link_libraries(focusdvr_cuda PUBLIC focusdvr_kernels_common CUDA::cudart_static)
  target_compile_options(focusdvr_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)
  target_compile_definitions(focusdvr_cuda PUBLIC FOCUSDVR_HAVE_CUDA=1)
endif()

# focusdvr_core: what tools link: both backends behind make_renderer().
add_library(focusdvr_core STATIC renderer.cpp render_cpu.cpp)
target_link_libraries(focusdvr_core PUBLIC focusdvr_kernels_common OpenMP::OpenMP_CXX)
if(FOCUSDVR_CUDA)
  target_link_libraries(focusdvr_core PUBLIC focusdvr_cuda)
endif()
