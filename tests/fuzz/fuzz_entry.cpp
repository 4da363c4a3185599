// libFuzzer's entry point for one harness, chosen at compile time (FOCUSDVR_FUZZ_HARNESS, a function of
// harnesses.h). One small executable per harness keeps each fuzzer's coverage map to its own parser.
#include <cstddef>
#include <cstdint>

#include <spdlog/spdlog.h>

#include "fuzz_util.h"
#include "harnesses.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // The loaders' warnings would flood the fuzzer's output (FOCUSDVR_FUZZ_VERBOSE keeps them).
  if (!fdvr::fuzz::verbose()) spdlog::set_level(spdlog::level::off);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fdvr::fuzz::FOCUSDVR_FUZZ_HARNESS(data, size);
  return 0;
}
