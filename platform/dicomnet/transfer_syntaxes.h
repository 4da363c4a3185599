// The transfer syntaxes by the names the kiosk config uses. Free of DCMTK, so that the config can be validated
// by a build without DICOM networking.
#pragma once

#include <string>
#include <vector>

namespace fdvr::dicomnet {

struct TransferSyntaxName {
  const char* name;  // "explicit-little", "jpeg-ls-lossless", ...
  const char* uid;
  const char* what;
};
const std::vector<TransferSyntaxName>& transfer_syntax_names();
std::string transfer_syntax_uid(const std::string& name);  // "" for an unknown name
std::string transfer_syntax_name(const std::string& uid);  // the UID itself when it has no name here
// What the SCP accepts when the config does not say: the uncompressed and every lossless compressed syntax.
std::vector<std::string> default_transfer_syntaxes();

// A DICOM AE title: 1 to 16 characters of the default repertoire, no backslash, not only spaces.
bool valid_ae_title(const std::string& ae);

}  // namespace fdvr::dicomnet
