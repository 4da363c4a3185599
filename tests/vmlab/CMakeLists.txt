# The virtual hardware lab (scripts/vmlab/): the kiosk and the input stack on a real Linux kernel in a QEMU guest
# that runs this machine's root read-only. CTest label `vmlab`. vmlab_setup fetches Debian's kernel package and
# builds the initramfs (cached in the build folder); without QEMU or the package every vmlab test skips with the
# reason. Each test group boots the guest once: one CTest test per group, not per GoogleTest case.
if(NOT TARGET focusdvr OR NOT TARGET focusdvr_image_io)
  return()
endif()
find_package(nlohmann_json QUIET)
if(NOT TARGET nlohmann_json::nlohmann_json)
  return()
endif()
set(FOCUSDVR_VMLAB_CACHE "${CMAKE_BINARY_DIR}/vmlab")

add_executable(vmlab-vt-state vt_state.cpp)
add_executable(vmlab-uinput uinput_devices.cpp)

add_executable(test_vmlab test_vmlab_display.cpp test_vmlab_hid.cpp test_vmlab_evdev.cpp test_vmlab_udev.cpp vm_lab.cpp rgb_image.cpp)
target_link_libraries(test_vmlab PRIVATE GTest::gtest_main focusdvr_image_io nlohmann_json::nlohmann_json)
target_include_directories(test_vmlab PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(test_vmlab PRIVATE FOCUSDVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FOCUSDVR_BUILD_DIR="${CMAKE_BINARY_DIR}" FOCUSDVR_VMLAB_CACHE="${FOCUSDVR_VMLAB_CACHE}")
add_dependencies(test_vmlab focusdvr vmlab-vt-state vmlab-uinput)
if(TARGET focusdvr-uhid-play)
  add_dependencies(test_vmlab focusdvr-uhid-play)
endif()

add_test(NAME vmlab_setup COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/vmlab/setup.sh ${FOCUSDVR_VMLAB_CACHE})
set_tests_properties(vmlab_setup PROPERTIES LABELS vmlab FIXTURES_SETUP vmlab SKIP_RETURN_CODE 77 TIMEOUT 300)

function(focusdvr_vmlab_group name suite)
  add_test(NAME vmlab.${name} COMMAND test_vmlab --gtest_filter=${suite}.*)
  # RUN_SERIAL: an emulated guest is CPU bound; two at once (or beside the other suites) only slow each other.
  set_tests_properties(vmlab.${name} PROPERTIES LABELS vmlab FIXTURES_REQUIRED vmlab RUN_SERIAL TRUE TIMEOUT 600
                       SKIP_REGULAR_EXPRESSION "vmlab unavailable")
endfunction()
focusdvr_vmlab_group(display VmLabDisplay)
# The input groups need the input hub in the kiosk (FOCUSDVR_INPUT) and the uhid player.
if(TARGET focusdvr-uhid-play)
  focusdvr_vmlab_group(hid VmLabHid)
  focusdvr_vmlab_group(evdev VmLabEvdev)
  focusdvr_vmlab_group(udev VmLabUdev)
endif()
