#pragma once
/// @file
/// Errors for misuse and bad input. Expected outcomes (no valid state found, time budget reached)
/// are status values, never exceptions.

#include <stdexcept>
#include <string>

namespace vantage {

/// Bad input or misuse. The message says what was wrong and what to do: the file, the key or
/// argument, the value seen and what is allowed.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vantage
