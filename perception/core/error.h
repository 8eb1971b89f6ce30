#pragma once
// One failure policy for the whole project (STYLE habit 6):
//  * bad input from a user (a file, a field, a flag) throws InputError, whose message names the
//    file, the field and the offending value;
//  * a broken internal invariant throws InternalError through MESHGRASP_DEMAND;
//  * expected outcomes (nothing found, grasp missed) are ordinary result values, never exceptions.

#include <stdexcept>
#include <string>

namespace meshgrasp {

/// Bad input: a missing or malformed file, an invalid field, an out-of-range option.
class InputError : public std::runtime_error {
 public:
  /// `file` may be empty for inputs that are not files (a command-line flag, an Options struct);
  /// `field` may be empty when the whole file is at fault (missing, unreadable).
  InputError(std::string file, std::string field, const std::string& message);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  /// The message alone, without the file and field what() puts before it.
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  std::string field_;
  std::string message_;
};

/// A broken internal invariant: a bug in meshgrasp, not in the caller's input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void ThrowInternalError(const char* condition, const char* file, int line);

}  // namespace meshgrasp

/// Always-on internal invariant check (Drake's DRAKE_DEMAND): never compiled out.
#define MESHGRASP_DEMAND(condition)                                    \
  do {                                                                 \
    if (!(condition)) {                                                \
      ::meshgrasp::ThrowInternalError(#condition, __FILE__, __LINE__); \
    }                                                                  \
  } while (false)
