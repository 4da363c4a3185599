// Connector and mode selection for the KMS backend, as pure functions over plain data so they are
// unit-tested with synthetic connector lists (no DRM device needed).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fdvr {

struct KmsMode {
  int width = 0, height = 0;
  double refresh_hz = 0;
  bool preferred = false;  // DRM_MODE_TYPE_PREFERRED: what the monitor's EDID asks for
  int index = 0;           // position in the connector's mode list (to find the drmModeModeInfo again)
};

struct KmsConnector {
  std::uint32_t id = 0;
  std::string name;        // type-and-number as the kernel names it: HDMI-A-1, DP-2, DSI-1
  bool connected = false;
  std::vector<KmsMode> modes;
};

// "preferred" (or empty), "WIDTHxHEIGHT" or "WIDTHxHEIGHT@HZ"; throws InputError naming the text.
struct KmsModeRequest {
  bool preferred = true;
  int width = 0, height = 0;
  double refresh_hz = 0;  // 0: the highest refresh at that size
};
KmsModeRequest parse_kms_mode(const std::string& text);

// Index of the connector to use: the one named `wanted` (must be connected), or the first connected one.
// Throws InputError naming the connector (or listing those present) when none fits.
int select_connector(const std::vector<KmsConnector>& connectors, const std::string& wanted);

// Index into `modes`: the request's size (refresh within 0.5 Hz, or the highest), or the preferred mode;
// without a preferred mode, the largest area with the highest refresh. Throws InputError listing the modes.
int select_mode(const std::vector<KmsMode>& modes, const KmsModeRequest& request);

std::string describe_mode(const KmsMode& mode);

}  // namespace fdvr
