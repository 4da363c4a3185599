# The kiosk's displays: headless EGL (always), GLFW window (FOCUSDVR_WINDOW), DRM/KMS (FOCUSDVR_KMS).
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(FDVR_EGL QUIET IMPORTED_TARGET GLOBAL egl glesv2)
endif()
if(NOT TARGET PkgConfig::FDVR_EGL)
  # No pkg-config or no .pc files: a bare GPU machine with carried headers (FOCUSDVR_HEADERS_DIR) and only the
  # runtime libraries, which FDVR_EGL_LIBRARY / FDVR_GLES_LIBRARY may name directly (e.g. libEGL.so.1).
  find_path(FDVR_EGL_INCLUDE_DIR EGL/egl.h HINTS ${FOCUSDVR_HEADERS_DIR})
  find_library(FDVR_EGL_LIBRARY NAMES EGL libEGL.so.1)
  find_library(FDVR_GLES_LIBRARY NAMES GLESv2 libGLESv2.so.2)
  if(NOT FDVR_EGL_INCLUDE_DIR OR NOT FDVR_EGL_LIBRARY OR NOT FDVR_GLES_LIBRARY)
    message(FATAL_ERROR "EGL/GLES not found (include ${FDVR_EGL_INCLUDE_DIR}, libEGL ${FDVR_EGL_LIBRARY}, "
      "libGLESv2 ${FDVR_GLES_LIBRARY}): install libegl-dev libgles-dev, or set FDVR_EGL_LIBRARY and FDVR_GLES_LIBRARY")
  endif()
  add_library(PkgConfig::FDVR_EGL INTERFACE IMPORTED GLOBAL)
  set_target_properties(PkgConfig::FDVR_EGL PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${FDVR_EGL_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${FDVR_EGL_LIBRARY};${FDVR_GLES_LIBRARY}")
  message(STATUS "EGL/GLES without pkg-config: ${FDVR_EGL_LIBRARY} ${FDVR_GLES_LIBRARY}")
endif()

# Connector/mode and backend selection and the VT lock are plain C++: their own library so tests need no DRM or EGL.
add_library(focusdvr_kms_select STATIC kms_select.cpp display_kind.cpp console_lock.cpp)
target_include_directories(focusdvr_kms_select PUBLIC ${CMAKE_SOURCE_DIR})

add_library(focusdvr_display STATIC display_common.cpp egl_util.cpp headless_display.cpp gl_presenter.cpp)
target_include_directories(focusdvr_display PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(focusdvr_display PUBLIC PkgConfig::FDVR_EGL focusdvr_kms_select focusdvr_headers)

if(FOCUSDVR_WINDOW)
  find_package(glfw3 QUIET)
  if(TARGET glfw)
    target_sources(focusdvr_display PRIVATE window_display.cpp)
    target_link_libraries(focusdvr_display PRIVATE glfw)
    target_compile_definitions(focusdvr_display PRIVATE FOCUSDVR_HAVE_WINDOW=1)
  else()
    message(WARNING "GLFW not found: the kiosk's window backend is off (install libglfw3-dev)")
  endif()
endif()

if(FOCUSDVR_KMS)
  pkg_check_modules(FDVR_KMS QUIET IMPORTED_TARGET libdrm gbm)
  if(FDVR_KMS_FOUND)
    target_sources(focusdvr_display PRIVATE kms_display.cpp)
    target_link_libraries(focusdvr_display PRIVATE PkgConfig::FDVR_KMS)
    target_compile_definitions(focusdvr_display PRIVATE FOCUSDVR_HAVE_KMS=1)
  else()
    message(WARNING "libdrm/gbm not found: the kiosk's KMS backend is off (install libdrm-dev libgbm-dev)")
  endif()
endif()
