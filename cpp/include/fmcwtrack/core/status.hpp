// Status values: the core's only error channel (no exceptions, no RTTI).
#pragma once

#include <cstdint>

namespace fmcwtrack {

enum class StatusCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,   // a parameter or input is out of its documented domain
  kParseError,        // a text input (e.g. a TI .cfg) is malformed
  kCapacityExceeded,  // more items than the configured capacity; see the stage's policy
  kNotConfigured,     // process/step called before a successful configure()
  kNumericalError,    // a non-finite or non-positive-definite intermediate result
  kIoError,           // the caller's buffer is too small or truncated
};

// A status carries only static strings, so it never allocates. `field` names the parameter,
// config field or column at fault; `line` is a 1-based text line where that applies (else 0).
class [[nodiscard]] Status {
 public:
  constexpr Status() = default;
  constexpr Status(StatusCode code, const char* field, const char* message, int line = 0)
      : code_(code), field_(field), message_(message), line_(line) {}

  static constexpr Status ok() { return Status(); }
  static constexpr Status invalid(const char* field, const char* message) {
    return Status(StatusCode::kInvalidArgument, field, message);
  }

  constexpr bool is_ok() const { return code_ == StatusCode::kOk; }
  constexpr explicit operator bool() const { return is_ok(); }
  constexpr StatusCode code() const { return code_; }
  constexpr const char* field() const { return field_; }
  constexpr const char* message() const { return message_; }
  constexpr int line() const { return line_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  const char* field_ = "";
  const char* message_ = "";
  int line_ = 0;
};

const char* status_code_name(StatusCode code);

}  // namespace fmcwtrack

// Propagates a non-OK status to the caller.
#define FMCWTRACK_RETURN_IF_ERROR(expr)         \
  do {                                          \
    const ::fmcwtrack::Status status_ = (expr); \
    if (!status_.is_ok()) return status_;       \
  } while (0)
