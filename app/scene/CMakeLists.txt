# The scene model: TOML scene files, presets (embedded from config/presets), phantoms, and the step from a
# scene to render parameters.
set(preset_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_presets.cpp)
file(GLOB preset_files ${CMAKE_SOURCE_DIR}/config/presets/*.toml)
add_custom_command(OUTPUT ${preset_cpp}
  COMMAND ${CMAKE_COMMAND} -DPRESET_DIR=${CMAKE_SOURCE_DIR}/config/presets -DOUT=${preset_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake
  DEPENDS ${preset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake
  COMMENT "Embedding TF presets")

add_library(focusdvr_scene STATIC
  toml_reader.cpp scene_parse.cpp scene_overrides.cpp presets.cpp ${preset_cpp}
  phantoms.cpp scene_build.cpp rock_pose.cpp)
target_include_directories(focusdvr_scene PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(focusdvr_scene PUBLIC focusdvr_core focusdvr_io focusdvr_headers OpenMP::OpenMP_CXX)
