#pragma once
// Checks shared by the NLopt and Ipopt driver tests: refusals name their field, and every native
// return code is translated to its own words.
#include <gtest/gtest.h>

#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "qbal/driver_support.hpp"
#include "qbal/errors.hpp"
#include "qbal/solver_result.hpp"

namespace qbal::test {

template <class Run>
void expect_input_error(Run&& run, const std::string& field, const std::vector<std::string>& mentions) {
  try {
    run();
    ADD_FAILURE() << "no InputError for " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    for (const std::string& m : mentions) EXPECT_NE(std::string(e.what()).find(m), std::string::npos) << e.what();
  }
}

// Each native code of `table` gets its termination and a message of its own; `unknown`, a code the
// library does not have, is a failure whose message names it.
template <class Describe>
void expect_every_code_in_own_words(std::span<const std::pair<int, Termination>> table, Describe describe, int unknown) {
  std::set<std::string> messages;
  for (const auto& [code, termination] : table) {
    const NativeStatus status = describe(code);
    EXPECT_EQ(status.termination, termination) << code;
    EXPECT_FALSE(status.message.empty()) << code;
    messages.insert(status.message);
  }
  EXPECT_EQ(messages.size(), table.size()) << "two codes share a message";
  const NativeStatus status = describe(unknown);
  EXPECT_EQ(status.termination, Termination::failure);
  EXPECT_NE(status.message.find(std::to_string(unknown)), std::string::npos);
}

}  // namespace qbal::test
