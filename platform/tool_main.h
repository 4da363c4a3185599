// The one way every focusdvr program turns errors into exit codes: bad input (InputError) -> a message naming the
// problem and exit 2; out of memory -> a message and exit 3; anything else -> exit 1. Never an uncaught exception.
#pragma once

#include <cstdio>
#include <exception>
#include <new>

#include "platform/error.h"

namespace fdvr {

template <class Body>
int run_tool(const char* name, Body&& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory (the volume or image is larger than this machine can hold; try a "
                         "smaller image, a smaller phantom_size or a downsampled volume)\n", name);
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", name, e.what());
    return 1;
  }
}

}  // namespace fdvr
