#pragma once
// The message of the error a call throws, for tests that check what an error names.

#include <string>
#include <typeinfo>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"

namespace pzt::test_support {

// The message of the Error (InvalidArgument, InputError) that `call` throws; a test failure
// (and "") when it throws none.
template <class Error, class Call>
std::string MessageOf(Call&& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "the call threw no " << typeid(Error).name();
  return "";
}

}  // namespace pzt::test_support
