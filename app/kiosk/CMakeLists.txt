# focusdvr: the kiosk program. focusdvr_kiosk_core is the testable part (controls, scripts, config, state,
# adaptive quality, focus tools); focusdvr_kiosk adds the loop, HUD and display.
if(NOT FOCUSDVR_KIOSK)
  return()
endif()
find_package(CLI11 QUIET CONFIG)
find_package(nlohmann_json QUIET)
find_package(PkgConfig QUIET)  # optional: a bare GPU machine has neither pkg-config nor .pc files
if(PKG_CONFIG_FOUND)
  pkg_check_modules(FDVR_SYSTEMD QUIET IMPORTED_TARGET libsystemd)  # tests/kiosk: whether the watchdog test can run
endif()

# The shipped bindings of the default kiosk (default_bindings.h says which and why), embedded at build time.
set(shipped_bindings spacemouse.toml shuttle.toml powermate.toml surface_dial.toml foot_pedal.toml)
list(TRANSFORM shipped_bindings PREPEND ${CMAKE_SOURCE_DIR}/config/bindings/)
string(REPLACE ";" "," shipped_bindings_arg "${shipped_bindings}")
set(bindings_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_bindings.cpp)
add_custom_command(OUTPUT ${bindings_cpp}
  COMMAND ${CMAKE_COMMAND} -DFILES=${shipped_bindings_arg} -DFUNCTION=embedded_bindings -DNAMES=file
          -DFROM=config/bindings -DOUT=${bindings_cpp} -P ${CMAKE_SOURCE_DIR}/cmake/embed_text_files.cmake
  DEPENDS ${shipped_bindings} ${CMAKE_SOURCE_DIR}/cmake/embed_text_files.cmake
  COMMENT "Embedding the shipped bindings")

add_library(focusdvr_kiosk_core STATIC
  controls.cpp script.cpp kiosk_config.cpp state_file.cpp adaptive_quality.cpp focus_tools.cpp view_state.cpp
  keyboard_mouse.cpp platform_report.cpp first_run_scene.cpp default_bindings.cpp view_model.cpp input_pump.cpp
  rocking.cpp browser_model.cpp binding_help.cpp skip_choice.cpp ${bindings_cpp})
target_include_directories(focusdvr_kiosk_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(focusdvr_kiosk_core PUBLIC focusdvr_scene focusdvr_kms_select focusdvr_headers focusdvr_os
                      focusdvr_dicom_names focusdvr_image_io)

# Dear ImGui for the HUD, with its OpenGL 3 (ES 3) backend. Either Debian's libimgui-dev (pkg-config; it ships
# the backends' sources as examples), or a folder FOCUSDVR_IMGUI_SOURCE_DIR holding imgui.h and
# backends/imgui_impl_opengl3.{h,cpp}, plus either ImGui's core sources (imgui.cpp, imgui_draw.cpp,
# imgui_tables.cpp, imgui_widgets.cpp: compiled here) or, where only Debian's package was available,
# lib/libimgui.a and lib/libstb.a (scripts/device/gather-kiosk-deps.sh carries those to a bare GPU machine).
set(FOCUSDVR_IMGUI_SOURCE_DIR "" CACHE PATH "Dear ImGui folder to build the HUD from instead of libimgui-dev")
if(FOCUSDVR_IMGUI_SOURCE_DIR)
  set(imgui_dir ${FOCUSDVR_IMGUI_SOURCE_DIR})
  if(NOT EXISTS ${imgui_dir}/imgui.h OR NOT EXISTS ${imgui_dir}/backends/imgui_impl_opengl3.cpp)
    message(FATAL_ERROR "FOCUSDVR_IMGUI_SOURCE_DIR=${imgui_dir}: needs imgui.h and backends/imgui_impl_opengl3.cpp")
  endif()
  set(imgui_core)
  foreach(f imgui.cpp imgui_draw.cpp imgui_tables.cpp imgui_widgets.cpp)
    if(EXISTS ${imgui_dir}/${f})
      list(APPEND imgui_core ${imgui_dir}/${f})
    endif()
  endforeach()
  add_library(focusdvr_imgui_gles3 STATIC ${imgui_dir}/backends/imgui_impl_opengl3.cpp ${imgui_core})
  target_include_directories(focusdvr_imgui_gles3 SYSTEM PUBLIC ${imgui_dir})
  if(NOT imgui_core)
    find_library(FDVR_IMGUI_ARCHIVE NAMES imgui PATHS ${imgui_dir}/lib NO_DEFAULT_PATH)
    find_library(FDVR_STB_ARCHIVE NAMES stb PATHS ${imgui_dir}/lib NO_DEFAULT_PATH)
    if(NOT FDVR_IMGUI_ARCHIVE)
      message(FATAL_ERROR "FOCUSDVR_IMGUI_SOURCE_DIR=${imgui_dir}: neither ImGui's core sources nor lib/libimgui.a")
    endif()
    target_link_libraries(focusdvr_imgui_gles3 PUBLIC ${FDVR_IMGUI_ARCHIVE})
    if(FDVR_STB_ARCHIVE)  # Debian builds ImGui against its own stb (stb_truetype, stb_rect_pack)
      target_link_libraries(focusdvr_imgui_gles3 PUBLIC ${FDVR_STB_ARCHIVE})
    endif()
  endif()
else()
  if(NOT PKG_CONFIG_FOUND)
    message(FATAL_ERROR "Dear ImGui: install pkg-config and libimgui-dev, or set FOCUSDVR_IMGUI_SOURCE_DIR")
  endif()
  pkg_check_modules(FDVR_IMGUI REQUIRED IMPORTED_TARGET imgui)
  # Debian's libimgui-dev ships the backends' sources as examples; the HUD needs only the OpenGL 3 (ES 3) one.
  find_file(FDVR_IMGUI_GL3_BACKEND imgui_impl_opengl3.cpp
    PATHS /usr/share/doc/libimgui-dev/examples/backends ${FDVR_IMGUI_INCLUDE_DIRS}/backends NO_DEFAULT_PATH)
  if(NOT FDVR_IMGUI_GL3_BACKEND)
    message(FATAL_ERROR "imgui_impl_opengl3.cpp not found (libimgui-dev ships it under /usr/share/doc/libimgui-dev)")
  endif()
  add_library(focusdvr_imgui_gles3 STATIC ${FDVR_IMGUI_GL3_BACKEND})
  target_include_directories(focusdvr_imgui_gles3 SYSTEM PUBLIC ${FDVR_IMGUI_INCLUDE_DIRS})
  find_path(FDVR_IMGUI_BACKEND_HEADERS imgui_impl_opengl3.h PATH_SUFFIXES imgui/backends)
  target_include_directories(focusdvr_imgui_gles3 SYSTEM PRIVATE ${FDVR_IMGUI_BACKEND_HEADERS})
  target_link_libraries(focusdvr_imgui_gles3 PUBLIC PkgConfig::FDVR_IMGUI)
endif()
target_compile_definitions(focusdvr_imgui_gles3 PUBLIC IMGUI_IMPL_OPENGL_ES3)
target_link_libraries(focusdvr_imgui_gles3 PUBLIC PkgConfig::FDVR_EGL)
target_compile_options(focusdvr_imgui_gles3 PRIVATE -w)

# The loop's stages (kiosk_app.cpp wires them): control sources, frame renderer, present stage.
add_executable(focusdvr main.cpp kiosk_app.cpp hud.cpp frame_transfer.cpp control_sources.cpp frame_renderer.cpp
  present_stage.cpp browser_mode.cpp)
target_link_libraries(focusdvr PRIVATE focusdvr_kiosk_core focusdvr_display focusdvr_image_io focusdvr_imgui_gles3
  focusdvr_service)
foreach(dep CLI11::CLI11 nlohmann_json::nlohmann_json)
  if(TARGET ${dep})
    target_link_libraries(focusdvr PRIVATE ${dep})
  endif()
endforeach()
# Reader study mode (study_*.cpp) when the study library is built (app/CMakeLists.txt adds it first).
# Optional parts, chosen once here: each has a stand-in that refuses its options with the reason.
if(TARGET focusdvr_study)
  target_sources(focusdvr PRIVATE study_kiosk_mode.cpp study_mode.cpp study_screen.cpp study_layout.cpp study_pick.cpp
    study_scene_toml.cpp question_editor.cpp)
  target_link_libraries(focusdvr PRIVATE focusdvr_study)
else()
  target_sources(focusdvr PRIVATE study_kiosk_mode_none.cpp study_pick.cpp)
endif()
if(TARGET focusdvr_store)
  target_sources(focusdvr PRIVATE store_catalog.cpp)
  target_link_libraries(focusdvr PRIVATE focusdvr_store)
else()
  target_sources(focusdvr PRIVATE store_catalog_none.cpp)
endif()
if(TARGET focusdvr_dicomnet)
  target_sources(focusdvr PRIVATE pacs_access.cpp)
  target_link_libraries(focusdvr PRIVATE focusdvr_dicomnet)
else()
  target_sources(focusdvr PRIVATE pacs_access_none.cpp)
endif()
if(TARGET focusdvr_input)
  target_sources(focusdvr PRIVATE hub_source.cpp)
  target_link_libraries(focusdvr PRIVATE focusdvr_input)
else()
  target_sources(focusdvr PRIVATE hub_source_none.cpp)
endif()
if(FOCUSDVR_CUDA)
  add_library(focusdvr_cuda_present STATIC cuda_present.cu)
  target_include_directories(focusdvr_cuda_present PRIVATE ${CMAKE_SOURCE_DIR})
  # cuda_gl_interop.h includes <GL/gl.h> on x86 (carried with the EGL headers to a bare GPU machine).
  target_link_libraries(focusdvr_cuda_present PRIVATE focusdvr_headers)
  target_compile_definitions(focusdvr_cuda_present PUBLIC FOCUSDVR_HAVE_CUDA=1)
  target_link_libraries(focusdvr_cuda_present PUBLIC CUDA::cudart_static PkgConfig::FDVR_EGL)
  target_link_libraries(focusdvr PRIVATE focusdvr_cuda_present)
endif()
