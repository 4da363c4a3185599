// Runs the kiosk binary as a child process (end-to-end tests): spawn, wait with a timeout, kill.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace fdvr::testing {

struct Child {
  pid_t pid = -1;
  std::string log;  // stdout+stderr go here
};

// `env` entries "NAME=value" are added to the environment.
Child spawn(const std::vector<std::string>& args, const std::string& log_path, const std::vector<std::string>& env = {});
// Exit code, or -signal; -1000 on timeout (the child is then killed).
int wait_for(Child& c, double timeout_s);
std::string read_file(const std::string& path);
bool file_exists(const std::string& path);
std::string temp_dir(const std::string& name);  // a fresh, empty folder for one test

}  // namespace fdvr::testing
