// The one error type for bad input (files, configs, reports, settings). Its message names the problem
// (the file, the key, the value) so a user can fix it; tools print it and exit non-zero, never crash.
#pragma once

#include <stdexcept>
#include <string>

namespace fdvr {

struct InputError : std::runtime_error {
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace fdvr
