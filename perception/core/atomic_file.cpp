#include "perception/core/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <system_error>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

void RemoveQuietly(const std::string& path) {
  std::error_code ignored;
  fs::remove(path, ignored);
}

}  // namespace

std::string TemporaryPathFor(const std::string& path, const std::string& extension) {
  return path + ".tmp" + extension;
}

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temporary)>& write,
                         const std::string& temporary_extension) {
  const std::string temporary = TemporaryPathFor(path, temporary_extension);
  try {
    write(temporary);
  } catch (...) {
    RemoveQuietly(temporary);
    throw;
  }
  std::error_code error;
  if (!fs::is_regular_file(temporary, error)) {
    RemoveQuietly(temporary);
    throw InputError(path, "", "cannot be written (the writer made no file)");
  }
  fs::rename(temporary, path, error);
  if (error) {
    RemoveQuietly(temporary);
    throw InputError(path, "", "cannot be replaced: " + error.message());
  }
}

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& temporary) {
    std::ofstream stream(temporary);
    if (!stream) throw InputError(path, "", "cannot be opened for writing");
    stream << text;
    stream.close();
    if (!stream) throw InputError(path, "", "write failed");
  });
}

}  // namespace meshgrasp
