// The one way every focusdvr program turns errors into exit codes: bad input (InputError) -> a message naming the
// problem and exit 2; out of memory -> a message and exit 3; anything else -> exit 1. Never an uncaught exception.
// It also sends every log line to stderr: stdout carries only the data a tool was asked for (JSON, CSV), so that
// `focusdvr-render --describe-volume DIR | python3 -m json.tool` works. spdlog's default logger writes to stdout.
#pragma once

#include <cstdio>
#include <exception>
#include <memory>
#include <new>
#include <spdlog/sinks/stdout_color_sinks.h>  // declares stderr_color_mt too
#include <spdlog/spdlog.h>

#include "platform/error.h"

namespace fdvr {

// Replaces spdlog's default (stdout) logger by an unnamed one on stderr (same line format, same level).
inline void send_logs_to_stderr() {
  static bool done = false;
  if (done) return;
  done = true;
  auto logger = std::make_shared<spdlog::logger>("", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_level(spdlog::default_logger()->level());
  spdlog::set_default_logger(std::move(logger));
}

template <class Body>
int run_tool(const char* name, Body&& body) {
  try {
    send_logs_to_stderr();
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
