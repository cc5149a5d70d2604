#pragma once
// Errors are values at stage boundaries: every fallible stage returns Result<T>.
// Exceptions are reserved for programming errors (violated preconditions).
#include <string>
#include <utility>

#include <tl/expected.hpp>

namespace workzone {

struct Error {
  std::string message;  // one sentence, naming the file/key and the problem
};

template <typename T>
using Result = tl::expected<T, Error>;

using Status = tl::expected<void, Error>;

inline tl::unexpected<Error> fail(std::string message) {
  return tl::unexpected<Error>(Error{std::move(message)});
}

}  // namespace workzone
