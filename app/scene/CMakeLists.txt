# The scene model: TOML scene files, presets (embedded from config/presets), phantoms, and the step from a
# scene to render parameters.
set(preset_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_presets.cpp)
file(GLOB preset_files ${CMAKE_SOURCE_DIR}/config/presets/*.toml)
list(SORT preset_files)
string(REPLACE ";" "," preset_files_arg "${preset_files}")
add_custom_command(OUTPUT ${preset_cpp}
  COMMAND ${CMAKE_COMMAND} -DFILES=${preset_files_arg} -DFUNCTION=embedded_presets -DNAMES=stem
          -DFROM=config/presets/*.toml -DOUT=${preset_cpp} -P ${CMAKE_SOURCE_DIR}/cmake/embed_text_files.cmake
  DEPENDS ${preset_files} ${CMAKE_SOURCE_DIR}/cmake/embed_text_files.cmake
  COMMENT "Embedding TF presets")

add_library(focusdvr_scene STATIC
  toml_reader.cpp scene_parse.cpp scene_overrides.cpp presets.cpp ${preset_cpp}
  phantoms.cpp scene_build.cpp rock_pose.cpp)
target_include_directories(focusdvr_scene PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(focusdvr_scene PUBLIC focusdvr_core focusdvr_io focusdvr_headers OpenMP::OpenMP_CXX)
