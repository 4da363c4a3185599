#include "input/hub/decoder_factory.h"

#include "input/hid/generic_hid.h"
#include "input/hid/shuttle.h"
#include "input/hid/spacemouse.h"

namespace fdvr {

const DeviceConfig* find_device_config(const BindingsConfig& config, const DeviceIdentity& id, DeviceFamily family) {
  for (const DeviceConfig& d : config.devices) {
    bool right_family = family == DeviceFamily::Hidraw ? is_hidraw(d.driver)
                        : family == DeviceFamily::Evdev ? d.driver == DriverKind::Evdev
                                                        : is_gpio(d.driver);
    if (!right_family) continue;
    if (family == DeviceFamily::Gpio ? d.name == id.name : d.matches(id)) return &d;
  }
  return nullptr;
}

std::unique_ptr<HidDecoder> make_hid_decoder(const DeviceConfig& config, const DeviceIdentity& id,
                                             const std::vector<std::uint8_t>& descriptor) {
  switch (config.driver) {
    case DriverKind::SpaceMouse: return std::make_unique<SpaceMouseDecoder>();
    case DriverKind::Shuttle: {
      ShuttleModel model = ShuttleModel::ProV2;
      contour_shuttle_model(id.vid, id.pid, model);
      return std::make_unique<ShuttleDecoder>(model);
    }
    case DriverKind::Radial:
      return std::make_unique<GenericHidDecoder>(make_radial_decoder(parse_report_descriptor(descriptor), config.hid));
    default:
      return std::make_unique<GenericHidDecoder>(parse_report_descriptor(descriptor), config.hid);
  }
}

}  // namespace fdvr
