// A HID report descriptor parser (HID 1.11 section 6.2.2): turns the descriptor bytes into the list of
// fields of every input, output and feature report, so a generic mapper can read any device without
// knowing it. It handles short items, long items (skipped), Push/Pop, Usage Min/Max, 4-byte extended
// usages, report IDs (bit offsets restart per ID) and the Linux signedness rule for Logical/Physical Max.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace fdvr {

// Usage = page << 16 | id.
constexpr std::uint32_t hid_usage(std::uint16_t page, std::uint16_t id) { return (std::uint32_t(page) << 16) | id; }
constexpr std::uint16_t hid_usage_page(std::uint32_t usage) { return std::uint16_t(usage >> 16); }
constexpr std::uint16_t hid_usage_id(std::uint32_t usage) { return std::uint16_t(usage & 0xffff); }

enum class HidReportType { Input, Output, Feature };

struct HidField {
  HidReportType type = HidReportType::Input;
  std::uint8_t report_id = 0;      // 0 when the device declares no report IDs
  std::uint32_t bit_offset = 0;    // offset of element 0 in the report data, after the ID byte
  std::uint32_t bit_size = 0;      // Report Size
  std::uint32_t count = 0;         // Report Count
  std::uint32_t flags = 0;         // the Main item's data (bit 0 Constant, 1 Variable, 2 Relative, 3 Wrap, 6 Null)
  std::int32_t logical_min = 0, logical_max = 0;
  std::int32_t physical_min = 0, physical_max = 0;
  int unit_exponent = 0;
  std::uint32_t unit = 0;
  std::uint32_t application = 0;   // usage of the enclosing top-level (application) collection
  // The local usages in declaration order; a range comes from Usage Min/Max. Expanded with usage().
  std::vector<std::pair<std::uint32_t, std::uint32_t>> usage_ranges;

  bool is_constant() const { return flags & 0x01; }
  bool is_variable() const { return flags & 0x02; }
  bool is_relative() const { return flags & 0x04; }
  bool has_null_state() const { return flags & 0x40; }
  bool is_signed() const { return logical_min < 0; }
  // Usage of element i of a Variable field (the last usage repeats), or of array index i; 0 if none.
  std::uint32_t usage(std::uint32_t i) const;
  std::uint32_t usage_count() const;
};

struct ReportDescriptor {
  std::vector<HidField> fields;        // every Input, Output and Feature field, in descriptor order
  bool uses_report_ids = false;
  std::vector<std::uint32_t> applications;  // usages of the top-level collections

  // Total bytes of an input report as read from hidraw (including the ID byte when numbered).
  std::size_t report_bytes(HidReportType type, std::uint8_t report_id) const;
  bool has_input_report(std::uint8_t report_id) const;
};

// Throws fdvr::InputError naming the byte offset of the first malformed item.
ReportDescriptor parse_report_descriptor(const std::uint8_t* data, std::size_t size);
inline ReportDescriptor parse_report_descriptor(const std::vector<std::uint8_t>& bytes) {
  return parse_report_descriptor(bytes.data(), bytes.size());
}

// Reads `bits` (1..32) bits starting at `bit_offset`, LSB first, from `data` of `size` bytes. Returns false
// when the field lies outside the buffer. Sign-extends when `is_signed`.
bool extract_bits(const std::uint8_t* data, std::size_t size, std::uint32_t bit_offset, std::uint32_t bits,
                  bool is_signed, std::int64_t& value);

}  // namespace fdvr
