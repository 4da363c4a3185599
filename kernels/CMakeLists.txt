# The renderer. The per-pixel code lives in headers (raycast.h and what it includes) and is compiled twice:
# by the host compiler into the CPU backend and by nvcc into the CUDA backend.

# Host-side pieces both backends use: volume helpers, TF baking, sampling tables, variant selection.
add_library(focusdvr_kernels_common STATIC
  volume.cpp
  host_buffer.cpp
  transfer_function.cpp
  sampling_tables.cpp
  variant.cpp
  empty_space.cpp
  focal_plane.cpp
  prefilter_build.cpp)
target_include_directories(focusdvr_kernels_common PUBLIC ${CMAKE_SOURCE_DIR})
# The empty-space bricks are built in parallel (empty_space.cpp).
target_link_libraries(focusdvr_kernels_common PRIVATE OpenMP::OpenMP_CXX)

if(FOCUSDVR_CUDA)
  # The kernel variants are split over one translation unit per sampling method and counting flag (generated here,
  # each including cuda_raycast_variants.cuh) so they compile in parallel.
  set(fdvr_variant_sources)
  foreach(k 0 1 2 3 4 5 6)
    foreach(c 0 1)
      set(f ${CMAKE_CURRENT_BINARY_DIR}/raycast_variants_k${k}_c${c}.cu)
      file(CONFIGURE OUTPUT ${f} CONTENT "#define FDVR_SAMPLING ${k}\n#define FDVR_COUNT ${c}\n#include \"kernels/cuda_raycast_variants.cuh\"\n")
      list(APPEND fdvr_variant_sources ${f})
    endforeach()
  endforeach()
  add_library(focusdvr_cuda STATIC render_cuda.cu render_cuda_launch.cu cuda_green_context.cu ${fdvr_variant_sources})
  target_link_libraries(focusdvr_cuda PUBLIC focusdvr_kernels_common CUDA::cudart_static)
  target_compile_options(focusdvr_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)
  target_compile_definitions(focusdvr_cuda PUBLIC FOCUSDVR_HAVE_CUDA=1)
  if(FOCUSDVR_CUDA_MIN_BLOCKS)
    target_compile_definitions(focusdvr_cuda PRIVATE FDVR_RAYCAST_MIN_BLOCKS=${FOCUSDVR_CUDA_MIN_BLOCKS})
  endif()
endif()

# focusdvr_core: what tools link: both backends behind make_renderer().
# The CPU's SIMD packet caster: Highway compiles cpu_packet_caster.cpp once per target and picks one at run time.
add_library(focusdvr_core STATIC renderer.cpp render_cpu.cpp cpu_packet_tables.cpp)
target_link_libraries(focusdvr_core PUBLIC focusdvr_kernels_common OpenMP::OpenMP_CXX)
if(hwy_FOUND)
  target_sources(focusdvr_core PRIVATE cpu_packet_caster.cpp)
  target_link_libraries(focusdvr_core PUBLIC hwy::hwy)
  target_compile_definitions(focusdvr_core PUBLIC FOCUSDVR_HAVE_HWY=1)
endif()
if(FOCUSDVR_CUDA)
  target_link_libraries(focusdvr_core PUBLIC focusdvr_cuda)
endif()
