#pragma once
// "Bad input gets a clear error that names the field": a call expected to throw E with a message that
// contains a given text (a field name, a size), checked the same way in every test.
#include <gtest/gtest.h>

#include <string>

namespace tidewatch::testing {

/// Calls f(); fails the test unless it throws an E whose what() contains `needle`.
template <class E, class F>
void expect_error_naming(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error naming \"" << needle << "\"";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace tidewatch::testing
