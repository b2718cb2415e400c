// Errors of the whole system. SERT distinguishes bad input from the user (a malformed map,
// an unknown config key, a value out of range, a truncated checkpoint), which the command
// line reports as one line and exit code 2, from internal failures (bugs), which are
// reported with exit code 1.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace sert {

// Bad input: the message names the file, key or value and what was expected.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Training diverged (NaN/Inf in a loss) or another numerical failure.
class NumericError : public std::runtime_error {
 public:
  explicit NumericError(const std::string& message) : std::runtime_error(message) {}
};

template <typename... Args>
[[noreturn]] void ThrowInput(fmt::format_string<Args...> format, Args&&... args) {
  throw InputError(fmt::format(format, std::forward<Args>(args)...));
}

// Internal invariant: a failure is a bug, not bad input.
#define SERT_CHECK(cond)                                                                \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      throw std::logic_error(                                                           \
          fmt::format("internal check failed: {} ({}:{})", #cond, __FILE__, __LINE__)); \
    }                                                                                   \
  } while (false)

}  // namespace sert
