// rsd::Error and RSD_CHECK: the one way rsd reports bad input, bad files and broken invariants.
//
// Every failure a user can cause (a malformed dataset, a typo in a config key, a NaN loss) throws
// rsd::Error with a message that says what was wrong and what to do; `rsd` prints it as `error: ...`
// and exits 1. Never use assert() for such checks: it vanishes in Release builds.
//
//   RSD_CHECK(rows == expected, "dataset {}: key '{}' has {} rows, 'observations' has {}",
//             path, key, rows, expected);
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace rsd {

// An error the user can act on. what() holds the message followed by " [file:line]".
class Error : public std::runtime_error {
 public:
  Error(const std::string& message, const char* file, int line);
  // The message alone, without the source location.
  const std::string& message() const { return message_; }

 private:
  std::string message_;
};

namespace core::internal {
[[noreturn]] void ThrowError(const char* file, int line, const std::string& message);
}  // namespace core::internal

}  // namespace rsd

// Throws rsd::Error with a fmt-formatted message when `condition` is false.
#define RSD_CHECK(condition, ...)                                                        \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      ::rsd::core::internal::ThrowError(__FILE__, __LINE__, ::fmt::format(__VA_ARGS__)); \
    }                                                                                    \
  } while (false)

// Throws rsd::Error unconditionally.
#define RSD_FAIL(...) ::rsd::core::internal::ThrowError(__FILE__, __LINE__, ::fmt::format(__VA_ARGS__))
