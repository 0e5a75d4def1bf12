#pragma once
// The error policy (docs/architecture.md, "Errors"): bad input throws a typed
// exception derived from nde5d::InputError naming the file, field, line or
// index at fault; the CLI maps it to exit code 2. Anything else derived from
// nde5d::Error is an internal failure (exit 1).

#include <stdexcept>
#include <string>

namespace nde5d {

/// Base of every exception nde5d throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input from the user: a file, a job field or a flag. Exit code 2.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A file that cannot be read, is malformed, or cannot be written.
/// The message starts with the path.
class FileError : public InputError {
 public:
  FileError(const std::string& path, const std::string& what)
      : InputError(path + ": " + what), path_(path) {}
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// An option out of range or of the wrong type. It holds the option's dotted
/// name as written in the job file (`plan.standoff`), the message, and the
/// file it came from (if any) apart: context is added by prefixing the field
/// (`within`) or naming the file (`in_file`), never by rewriting the message.
/// what() is "[file: ]field: message".
class OptionError : public InputError {
 public:
  OptionError(const std::string& field, const std::string& message, const std::string& file = "")
      : InputError((file.empty() ? "" : file + ": ") + field + ": " + message),
        field_(field),
        message_(message),
        file_(file) {}
  [[nodiscard]] const std::string& field() const { return field_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  [[nodiscard]] const std::string& file() const { return file_; }
  /// The same error one level down: `within("reconstruct")` turns
  /// `filters.spatial.alpha` into `reconstruct.filters.spatial.alpha`.
  [[nodiscard]] OptionError within(const std::string& prefix) const {
    if (prefix.empty()) return *this;
    const bool is_index = !field_.empty() && field_.front() == '[';
    return {prefix + (field_.empty() || is_index ? "" : ".") + field_, message_, file_};
  }
  /// The same error, raised while reading `file`.
  [[nodiscard]] OptionError in_file(const std::string& file) const {
    return {field_, message_, file};
  }

 private:
  std::string field_, message_, file_;
};

/// A broken internal invariant: a bug in nde5d, never the user's input.
class InternalError : public Error {
 public:
  using Error::Error;
};

}  // namespace nde5d

/// Invariant check that stays on in release builds (docs/architecture.md, "Errors").
#define NDE5D_ASSERT(cond)                                                                     \
  do {                                                                                         \
    if (!(cond))                                                                               \
      throw ::nde5d::InternalError(std::string("internal invariant failed: ") + #cond + " (" + \
                                   __FILE__ + ":" + std::to_string(__LINE__) + ")");           \
  } while (0)
