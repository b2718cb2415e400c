// Small helpers that several test files of one suite use. Each suite compiles as one
// translation unit (sert_unity in CMakeLists.txt), so a helper has one definition here rather
// than a copy in every file's anonymous namespace.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "sert/core/error.h"
#include "sert/world/types.h"

namespace sert::testutil {

// A grid position from ints.
inline world::Pos P(int r, int c) { return {static_cast<int16_t>(r), static_cast<int16_t>(c)}; }

// The message of the InputError that `f` throws, or "(no InputError)".
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace sert::testutil
