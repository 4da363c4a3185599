# focusdvr_os: operating-system plumbing shared by the loaders and the kiosk (isolated child processes, atomic file replacement).
add_library(focusdvr_os STATIC isolated_child.cpp atomic_file.cpp)
target_include_directories(focusdvr_os PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../..)
