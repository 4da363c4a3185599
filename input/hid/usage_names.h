// Names the generic mapper gives HID usages, so bindings files can say `input = "dial"` or
// `input = "consumer.volume_up"` instead of page/usage numbers. Unknown usages get a numeric name
// ("usage.000c.0123") that always works.
#pragma once

#include <cstdint>
#include <string>

namespace fdvr {

std::string hid_input_name(std::uint32_t usage);

}  // namespace fdvr
