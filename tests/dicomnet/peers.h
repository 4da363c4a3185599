// The real DICOM peers the tests start on loopback: an Orthanc PACS (Debian's orthanc, with a generated
// configuration on free ports) and DCMTK's command-line tools. Each is looked up on PATH and in /usr/sbin;
// tests skip with the reason when one is missing.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace fdvr::test {

int free_port();  // a TCP port on 127.0.0.1 nobody listens on now
std::string find_program(const std::string& name);  // "" when not installed

// Minimal HTTP/1.0 client for Orthanc's REST API (loopback only). Returns the body; status in *status.
std::string http(int port, const std::string& method, const std::string& path, const std::string& body = {},
                 int* status = nullptr);

class Orthanc {
 public:
  // Modalities Orthanc knows: AE title -> port on 127.0.0.1.
  struct Modality {
    std::string name, ae;
    int port;
  };
  Orthanc(const std::string& dir, const std::vector<Modality>& modalities);
  ~Orthanc();
  bool running() const { return pid_ > 0; }
  int dicom_port() const { return dicom_port_; }
  int http_port() const { return http_port_; }
  const std::string& log() const { return log_path_; }
  // Uploads a DICOM file through POST /instances; returns Orthanc's instance ID.
  std::string upload(const std::string& file);
  // The Orthanc study ID of a StudyInstanceUID (tools/lookup).
  std::string study_id(const std::string& study_uid);
  // POST /modalities/NAME/store with the resource IDs: Orthanc's C-STORE to that modality. Returns the HTTP status.
  int push(const std::string& modality, const std::string& resource_id, std::string* body = nullptr);

 private:
  pid_t pid_ = -1;
  int dicom_port_ = 0, http_port_ = 0;
  std::string log_path_;
};

// Runs a command line (sh -c) and returns its exit status; stdout+stderr into *output when given.
int run_command(const std::string& cmd, std::string* output = nullptr);

}  // namespace fdvr::test
