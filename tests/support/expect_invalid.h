// A test helper of the libraries' validation tests: a config check must throw
// std::invalid_argument naming the field that is wrong.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>

namespace tentacle::testing {

/// Expects `what` to throw std::invalid_argument whose message contains `field`.
inline void ExpectInvalid(const std::function<void()>& what, const std::string& field) {
  try {
    what();
    ADD_FAILURE() << "no exception; expected one naming " << field;
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
  }
}

}  // namespace tentacle::testing
