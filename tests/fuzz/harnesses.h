// The fuzz harnesses: one entry point per parser that reads outside data (files, configs, device reports,
// captures). Each takes the raw fuzz input, feeds it through the same functions the programs use, and
// swallows only fdvr::InputError (the documented way to reject bad input). Anything else escaping - another
// exception type, a crash, a sanitizer report - is a bug. libFuzzer drives them through fuzz_entry.cpp; the
// regression test (test_fuzz_regressions) replays the committed crash inputs and seeds through them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace fdvr::fuzz {

using HarnessFn = void (*)(const std::uint8_t* data, std::size_t size);

struct Harness {
  const char* name;  // also the folder name under tests/fuzz/regressions/ and seeds/
  HarnessFn run;
};

// The harnesses this build has (the NIfTI/DICOM/input/study/kiosk parts may be switched off).
const std::vector<Harness>& all_harnesses();
const Harness* find_harness(const std::string& name);

// Volume loaders (platform/io): the bytes as a .nii file, as the content of a .nii.gz file, and as one
// DICOM slice that is replicated into a small mutated series (see harness_io.cpp).
void nifti(const std::uint8_t* data, std::size_t size);
void nifti_gz(const std::uint8_t* data, std::size_t size);
void dicom_series(const std::uint8_t* data, std::size_t size);
// Text formats.
void scene(const std::uint8_t* data, std::size_t size);
void scene_overrides(const std::uint8_t* data, std::size_t size);
void kiosk_config(const std::uint8_t* data, std::size_t size);
void study_file(const std::uint8_t* data, std::size_t size);
void bindings(const std::uint8_t* data, std::size_t size);
// Hardware input (input/): report descriptors, each report decoder, and the capture (replay) formats.
void report_descriptor(const std::uint8_t* data, std::size_t size);
void generic_hid(const std::uint8_t* data, std::size_t size);
void spacemouse(const std::uint8_t* data, std::size_t size);
void shuttle(const std::uint8_t* data, std::size_t size);
void evdev(const std::uint8_t* data, std::size_t size);
void gpio(const std::uint8_t* data, std::size_t size);
void hid_recording(const std::uint8_t* data, std::size_t size);
void evemu_recording(const std::uint8_t* data, std::size_t size);
void gpio_recording(const std::uint8_t* data, std::size_t size);

}  // namespace fdvr::fuzz
