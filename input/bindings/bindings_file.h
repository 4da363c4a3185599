// Reads bindings files (TOML, toml++). Every mistake - a syntax error, an unknown key, a wrong type, an
// unknown driver, mode or control, a value out of range - throws fdvr::InputError naming the file and the
// key path, e.g. `spacemouse.toml: device[0].bind[3].deadzone: 1.5 is outside [0, 1)`.
#pragma once

#include <string>
#include <string_view>

#include "input/bindings/device_config.h"

namespace fdvr {

BindingsConfig load_bindings_file(const std::string& path);
// `origin` names the text in messages (a file name).
BindingsConfig parse_bindings(std::string_view toml_text, const std::string& origin);

}  // namespace fdvr
