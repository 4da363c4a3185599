# Hardware controls. Two libraries:
#   focusdvr_input_core  decoders, descriptor parser, quadrature/debounce, bindings, recordings, replay and
#                        the InputHub facade: plain C++ (+ toml++), testable anywhere.
#   focusdvr_input       adds the live back ends (hidapi hidraw, libevdev, libgpiod 1.6, libusb hotplug).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(LIBEVDEV REQUIRED IMPORTED_TARGET libevdev)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
if(LIBGPIOD_VERSION VERSION_GREATER_EQUAL 2.0)
  message(FATAL_ERROR "libgpiod ${LIBGPIOD_VERSION} found; focusdvr's GPIO back end uses the 1.6 (v1) API")
endif()

add_library(focusdvr_input_core STATIC
  hid/report_descriptor.cpp
  hid/usage_names.cpp
  hid/generic_hid.cpp
  hid/spacemouse.cpp
  hid/shuttle.cpp
  evdev/evdev_decoder.cpp
  gpio/quadrature.cpp
  gpio/debouncer.cpp
  gpio/gpio_device.cpp
  bindings/control_names.cpp
  bindings/bindings_file.cpp
  bindings/binding_engine.cpp
  replay/recordings.cpp
  replay/replay_source.cpp
  hub/event_queue.cpp
  hub/coalesce.cpp
  hub/hub_core.cpp
  hub/decoder_factory.cpp
  hub/input_hub.cpp
)
# The project root, so includes read "input/...", "platform/..." (this folder's parent).
target_include_directories(focusdvr_input_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(focusdvr_input_core PUBLIC focusdvr_headers Threads::Threads)

add_library(focusdvr_input STATIC
  live/hidraw_device.cpp
  live/evdev_device.cpp
  live/gpiod_device.cpp
  live/usb_hotplug.cpp
  live/live_devices.cpp
)
target_link_libraries(focusdvr_input PUBLIC focusdvr_input_core
  PRIVATE PkgConfig::HIDAPI PkgConfig::LIBEVDEV PkgConfig::LIBGPIOD PkgConfig::LIBUSB)

add_executable(focusdvr-input-monitor tools/input_monitor.cpp)
find_package(CLI11 QUIET)
target_link_libraries(focusdvr-input-monitor PRIVATE focusdvr_input $<$<TARGET_EXISTS:CLI11::CLI11>:CLI11::CLI11>)
# The live back ends' enumeration is used by --list.
target_include_directories(focusdvr-input-monitor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)

# Captures played through the kernel (/dev/uhid): the same hidraw/evdev nodes a real device makes (vmlab tests).
add_executable(focusdvr-uhid-play tools/uhid_play.cpp)
target_link_libraries(focusdvr-uhid-play PRIVATE focusdvr_input_core $<$<TARGET_EXISTS:CLI11::CLI11>:CLI11::CLI11>)
