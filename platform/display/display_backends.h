// The backends' factories (one file each); open_display() picks among them.
#pragma once

#include <memory>

#include "display.h"

namespace fdvr {

std::unique_ptr<Display> open_headless_display(const DisplayOptions& options);
std::unique_ptr<Display> open_window_display(const DisplayOptions& options);
std::unique_ptr<Display> open_kms_display(const DisplayOptions& options);
// Whether a DRM card with a connected connector can be opened (for Auto); `why` says why not.
bool kms_usable(const DisplayOptions& options, std::string* why);

}  // namespace fdvr
