# focusdvr_os: operating-system plumbing shared by the loaders and the kiosk (isolated child processes, atomic file replacement).
add_library(focusdvr_os STATIC isolated_child.cpp atomic_file.cpp)
target_include_directories(focusdvr_os PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)

# focusdvr_service: signals as flags and systemd notifications for long-running programs (service.h). The
# notifier is chosen here, once: libsystemd's when it is found (pkg-config), else a no-op one.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(FDVR_SYSTEMD QUIET IMPORTED_TARGET libsystemd)
endif()
if(FDVR_SYSTEMD_FOUND)
  add_library(focusdvr_service STATIC service.cpp service_notify_systemd.cpp)
  target_link_libraries(focusdvr_service PRIVATE PkgConfig::FDVR_SYSTEMD)
else()
  add_library(focusdvr_service STATIC service.cpp service_notify_none.cpp)
endif()
target_include_directories(focusdvr_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
