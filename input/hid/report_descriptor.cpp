#include "input/hid/report_descriptor.h"

#include <map>
#include <string>

#include "platform/error.h"

namespace fdvr {

std::uint32_t HidField::usage(std::uint32_t i) const {
  std::uint32_t last = 0;
  for (const auto& [lo, hi] : usage_ranges) {
    std::uint32_t n = hi - lo + 1;
    if (i < n) return lo + i;
    i -= n;
    last = hi;
  }
  // Variable fields repeat the last usage for the remaining elements (HID 1.11 6.2.2.8).
  return is_variable() ? last : 0;
}

std::uint32_t HidField::usage_count() const {
  std::uint32_t n = 0;
  for (const auto& [lo, hi] : usage_ranges) n += hi - lo + 1;
  return n;
}

std::size_t ReportDescriptor::report_bytes(HidReportType type, std::uint8_t report_id) const {
  std::uint32_t bits = 0;
  for (const HidField& f : fields)
    if (f.type == type && f.report_id == report_id) bits = std::max(bits, f.bit_offset + f.bit_size * f.count);
  return (bits + 7) / 8 + (uses_report_ids ? 1 : 0);
}

bool ReportDescriptor::has_input_report(std::uint8_t report_id) const {
  for (const HidField& f : fields)
    if (f.type == HidReportType::Input && f.report_id == report_id) return true;
  return false;
}

bool extract_bits(const std::uint8_t* data, std::size_t size, std::uint32_t bit_offset, std::uint32_t bits,
                  bool is_signed, std::int64_t& value) {
  if (bits == 0 || bits > 32) return false;
  if (std::uint64_t(bit_offset) + bits > std::uint64_t(size) * 8) return false;
  std::uint64_t raw = 0;
  for (std::uint32_t b = 0; b < bits; ++b) {
    std::uint32_t pos = bit_offset + b;
    if (data[pos / 8] & (1u << (pos % 8))) raw |= std::uint64_t(1) << b;
  }
  if (is_signed && bits < 64 && (raw & (std::uint64_t(1) << (bits - 1)))) raw |= ~std::uint64_t(0) << bits;
  value = std::int64_t(raw);
  return true;
}

namespace {

struct Globals {
  std::uint16_t usage_page = 0;
  std::int64_t logical_min = 0, logical_max = 0, physical_min = 0, physical_max = 0;
  std::uint32_t logical_max_raw = 0, physical_max_raw = 0;
  int logical_max_size = 0, physical_max_size = 0;
  int unit_exponent = 0;
  std::uint32_t unit = 0;
  std::uint32_t report_size = 0, report_count = 0;
  std::uint8_t report_id = 0;
};

struct Locals {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> usages;
  bool have_min = false;
  std::uint32_t usage_min = 0;
  void clear() { *this = Locals{}; }
};

std::int64_t signed_value(std::uint32_t raw, int size) {
  switch (size) {
    case 1: return std::int8_t(raw);
    case 2: return std::int16_t(raw);
    case 4: return std::int32_t(raw);
    default: return 0;
  }
}

// Linux hid-core reads Logical/Physical Maximum as unsigned when the minimum is non-negative, because
// many descriptors declare e.g. 0..255 as `26 ff 00` but others as `25 ff` (which signed would be -1).
std::int64_t max_value(std::int64_t min, std::uint32_t raw, int size) {
  return min >= 0 ? std::int64_t(raw) : signed_value(raw, size);
}

std::string hex_offset(std::size_t offset) { return "descriptor byte " + std::to_string(offset); }

std::string hex_byte(std::uint8_t b) {
  const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[b >> 4] + digits[b & 15];
}

}  // namespace

ReportDescriptor parse_report_descriptor(const std::uint8_t* data, std::size_t size) {
  ReportDescriptor desc;
  Globals g;
  std::vector<Globals> stack;
  Locals locals;
  int collection_depth = 0;
  std::uint32_t application = 0;
  // Bit offsets restart per (report type, report ID).
  std::map<std::pair<int, std::uint8_t>, std::uint32_t> bit_offsets;

  std::size_t pos = 0;
  while (pos < size) {
    std::size_t item_start = pos;
    std::uint8_t prefix = data[pos++];
    if (prefix == 0xFE) {  // long item: size, tag, data; no standard long items exist, skip it
      if (pos + 2 > size) throw InputError("HID report descriptor: truncated long item at " + hex_offset(item_start));
      std::size_t len = data[pos];
      pos += 2 + len;
      if (pos > size) throw InputError("HID report descriptor: truncated long item at " + hex_offset(item_start));
      continue;
    }
    int size_code = prefix & 0x03;
    int len = size_code == 3 ? 4 : size_code;
    int type = (prefix >> 2) & 0x03;
    int tag = (prefix >> 4) & 0x0F;
    if (pos + len > size)
      throw InputError("HID report descriptor: item " + hex_byte(prefix) + " at " + hex_offset(item_start) +
                       " needs " + std::to_string(len) + " data bytes past the end");
    std::uint32_t raw = 0;
    for (int i = 0; i < len; ++i) raw |= std::uint32_t(data[pos + i]) << (8 * i);
    pos += len;
    std::int64_t sval = signed_value(raw, len);

    if (type == 0) {  // Main
      switch (tag) {
        case 0x8: case 0x9: case 0xB: {  // Input, Output, Feature
          HidReportType rt = tag == 0x8 ? HidReportType::Input : tag == 0x9 ? HidReportType::Output : HidReportType::Feature;
          if (g.report_size == 0 || g.report_size > 32)
            throw InputError("HID report descriptor: Report Size " + std::to_string(g.report_size) +
                             " unsupported at " + hex_offset(item_start));
          if (g.report_count > 4096)
            throw InputError("HID report descriptor: Report Count " + std::to_string(g.report_count) +
                             " too large at " + hex_offset(item_start));
          HidField f;
          f.type = rt;
          f.report_id = g.report_id;
          std::uint32_t& offset = bit_offsets[{int(rt), g.report_id}];
          f.bit_offset = offset;
          f.bit_size = g.report_size;
          f.count = g.report_count;
          f.flags = raw;
          f.logical_min = std::int32_t(g.logical_min);
          f.logical_max = std::int32_t(max_value(g.logical_min, g.logical_max_raw, g.logical_max_size));
          f.physical_min = std::int32_t(g.physical_min);
          f.physical_max = std::int32_t(max_value(g.physical_min, g.physical_max_raw, g.physical_max_size));
          if (f.physical_min == 0 && f.physical_max == 0) {  // HID 1.11: undefined physical = logical
            f.physical_min = f.logical_min;
            f.physical_max = f.logical_max;
          }
          f.unit_exponent = g.unit_exponent;
          f.unit = g.unit;
          f.application = application;
          f.usage_ranges = locals.usages;
          offset += g.report_size * g.report_count;
          if (g.report_count > 0) desc.fields.push_back(std::move(f));
          break;
        }
        case 0xA:  // Collection
          if (collection_depth == 0) {
            application = locals.usages.empty() ? 0 : locals.usages.front().first;
            desc.applications.push_back(application);
          }
          ++collection_depth;
          break;
        case 0xC:  // End Collection
          if (collection_depth == 0)
            throw InputError("HID report descriptor: End Collection without Collection at " + hex_offset(item_start));
          --collection_depth;
          break;
        default:
          throw InputError("HID report descriptor: unknown main item tag " + std::to_string(tag) + " at " +
                           hex_offset(item_start));
      }
      locals.clear();
    } else if (type == 1) {  // Global
      switch (tag) {
        case 0x0: g.usage_page = std::uint16_t(raw); break;
        case 0x1: g.logical_min = sval; break;
        case 0x2: g.logical_max_raw = raw; g.logical_max_size = len; break;
        case 0x3: g.physical_min = sval; break;
        case 0x4: g.physical_max_raw = raw; g.physical_max_size = len; break;
        case 0x5: g.unit_exponent = (raw & 0x08) ? int(raw & 0x0F) - 16 : int(raw & 0x0F); break;
        case 0x6: g.unit = raw; break;
        case 0x7: g.report_size = raw; break;
        case 0x8:
          if (raw == 0 || raw > 255)
            throw InputError("HID report descriptor: Report ID " + std::to_string(raw) + " invalid at " + hex_offset(item_start));
          g.report_id = std::uint8_t(raw);
          desc.uses_report_ids = true;
          break;
        case 0x9: g.report_count = raw; break;
        case 0xA: stack.push_back(g); break;
        case 0xB:
          if (stack.empty()) throw InputError("HID report descriptor: Pop without Push at " + hex_offset(item_start));
          g = stack.back();
          stack.pop_back();
          break;
        default:
          throw InputError("HID report descriptor: unknown global item tag " + std::to_string(tag) + " at " +
                           hex_offset(item_start));
      }
    } else if (type == 2) {  // Local
      // A 4-byte usage carries its own page in the high 16 bits; shorter ones take the current page.
      std::uint32_t usage = len == 4 ? raw : hid_usage(g.usage_page, std::uint16_t(raw));
      switch (tag) {
        case 0x0: locals.usages.push_back({usage, usage}); break;
        case 0x1: locals.have_min = true; locals.usage_min = usage; break;
        case 0x2:
          if (locals.have_min && usage >= locals.usage_min && usage - locals.usage_min < 65536)
            locals.usages.push_back({locals.usage_min, usage});
          locals.have_min = false;
          break;
        default: break;  // designators, strings, delimiters: not needed for mapping
      }
    } else {
      throw InputError("HID report descriptor: reserved item type at " + hex_offset(item_start));
    }
  }
  return desc;
}

}  // namespace fdvr
