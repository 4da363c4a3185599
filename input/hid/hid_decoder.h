// The interface every hidraw report decoder implements. A decoder turns the bytes of one report, exactly
// as read() on /dev/hidrawN returns them (report ID first when the device numbers its reports), into
// normalized DeviceEvents. Reports it does not understand (short, long, unknown ID, garbage) are counted
// and ignored: a flaky cable or an odd firmware must never crash or wedge the kiosk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "input/device_event.h"

namespace fdvr {

struct DecodeCounters {
  std::uint64_t reports = 0;  // every report offered to decode()
  std::uint64_t ignored = 0;  // reports that produced nothing because they were not understood
  std::string last_problem;   // why the latest ignored report was ignored (for the HUD and logs)
};

class HidDecoder {
 public:
  virtual ~HidDecoder() = default;

  // Appends the events of one report to `out`; returns false when the report was ignored.
  bool decode(const std::uint8_t* data, std::size_t size, std::int64_t time_ns, std::vector<DeviceEvent>& out) {
    ++counters_.reports;
    std::string problem;
    if (decode_report(data, size, time_ns, out, problem)) return true;
    ++counters_.ignored;
    counters_.last_problem = std::move(problem);
    return false;
  }
  bool decode(const std::vector<std::uint8_t>& report, std::int64_t time_ns, std::vector<DeviceEvent>& out) {
    return decode(report.data(), report.size(), time_ns, out);
  }

  // Output report that sets the device's LED (report ID first), or empty when it has none.
  virtual std::vector<std::uint8_t> led_report(bool /*on*/) const { return {}; }

  const DecodeCounters& counters() const { return counters_; }

 protected:
  virtual bool decode_report(const std::uint8_t* data, std::size_t size, std::int64_t time_ns,
                             std::vector<DeviceEvent>& out, std::string& problem) = 0;

 private:
  DecodeCounters counters_;
};

}  // namespace fdvr
