#pragma once
// Runs a shell command, or the meshgrasp binary (path in MESHGRASP_BINARY), and captures its
// output and exit code.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace meshgrasp::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs `command` in the shell, stdout and stderr captured together.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  size_t count = 0;
  while ((count = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    result.output.append(buffer.data(), count);
  }
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

#ifdef MESHGRASP_BINARY
inline CommandResult RunMeshgrasp(const std::string& arguments) {
  return RunCommand(std::string(MESHGRASP_BINARY) + " " + arguments);
}
#endif

}  // namespace meshgrasp::testing
