#include "perception/core/error.h"

namespace meshgrasp {
namespace {

std::string FormatInputError(const std::string& file, const std::string& field,
                             const std::string& message) {
  std::string text;
  if (!file.empty()) text += file + ": ";
  if (!field.empty()) text += "field '" + field + "': ";
  return text + message;
}

}  // namespace

InputError::InputError(std::string file, std::string field, const std::string& message)
    : std::runtime_error(FormatInputError(file, field, message)),
      file_(std::move(file)),
      field_(std::move(field)),
      message_(message) {}

void ThrowInternalError(const char* condition, const char* file, int line) {
  throw InternalError(std::string("internal invariant failed: ") + condition + " at " + file + ":" +
                      std::to_string(line));
}

}  // namespace meshgrasp
