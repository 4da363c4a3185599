#include "platform/dicomnet/transfer_syntaxes.h"

namespace fdvr::dicomnet {

const std::vector<TransferSyntaxName>& transfer_syntax_names() {
  static const std::vector<TransferSyntaxName> names = {
      {"implicit-little", "1.2.840.10008.1.2", "Implicit VR Little Endian (uncompressed)"},
      {"explicit-little", "1.2.840.10008.1.2.1", "Explicit VR Little Endian (uncompressed)"},
      {"deflate", "1.2.840.10008.1.2.1.99", "Deflated Explicit VR Little Endian (lossless)"},
      {"rle", "1.2.840.10008.1.2.5", "RLE Lossless"},
      {"jpeg-lossless", "1.2.840.10008.1.2.4.57", "JPEG Lossless, Non-Hierarchical (Process 14)"},
      {"jpeg-lossless-sv1", "1.2.840.10008.1.2.4.70", "JPEG Lossless, First-Order Prediction (Process 14 SV1)"},
      {"jpeg-ls-lossless", "1.2.840.10008.1.2.4.80", "JPEG-LS Lossless"},
      {"jpeg2000-lossless", "1.2.840.10008.1.2.4.90", "JPEG 2000 (Lossless Only)"},
      {"jpeg-baseline", "1.2.840.10008.1.2.4.50", "JPEG Baseline (lossy, 8 bit)"},
      {"jpeg-extended", "1.2.840.10008.1.2.4.51", "JPEG Extended (lossy, 12 bit)"},
      {"jpeg-ls-near-lossless", "1.2.840.10008.1.2.4.81", "JPEG-LS Near-Lossless (lossy)"},
      {"jpeg2000", "1.2.840.10008.1.2.4.91", "JPEG 2000 (may be lossy)"},
  };
  return names;
}

std::string transfer_syntax_uid(const std::string& name) {
  for (const auto& t : transfer_syntax_names())
    if (name == t.name) return t.uid;
  return {};
}

std::string transfer_syntax_name(const std::string& uid) {
  for (const auto& t : transfer_syntax_names())
    if (uid == t.uid) return t.name;
  return uid;
}

std::vector<std::string> default_transfer_syntaxes() {
  return {"explicit-little",   "implicit-little",  "deflate",         "rle",
          "jpeg-lossless",     "jpeg-lossless-sv1", "jpeg-ls-lossless", "jpeg2000-lossless"};
}

bool valid_ae_title(const std::string& ae) {
  if (ae.empty() || ae.size() > 16) return false;
  bool any = false;
  for (char c : ae) {
    if (c == '\\' || static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) return false;
    if (c != ' ') any = true;
  }
  return any;
}

}  // namespace fdvr::dicomnet
