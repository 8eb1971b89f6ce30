#pragma once
// Shared by the libFuzzer targets: the loaders take paths, so each input is written to a file in
// a directory of the process's own (made once, removed at exit), and an InputError is the
// expected answer to a bad file; anything else (a crash, a hang, another exception) is a finding.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace meshgrasp::fuzz {

inline const std::string& InputDir() {
  static const std::string dir = [] {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "meshgrasp-fuzz-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    static const std::string removed = pattern;
    std::atexit([] { std::filesystem::remove_all(removed); });
    return pattern;
  }();
  return dir;
}

/// Writes `size` bytes at `data` to NAME in InputDir() and returns its path.
inline std::string WriteInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = InputDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline std::string WriteText(const std::string& name, const std::string& text) {
  return WriteInput(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace meshgrasp::fuzz
