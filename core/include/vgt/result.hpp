#pragma once
// The outcome of an operation that does I/O or may be refused (connect, start, load, save,
// record): a value, or a message for the operator that names what failed and why (for files:
// the file, the field and the reason). The error contract of the whole library is in
// docs/architecture.md: exceptions only while constructing and parsing, StepStatus on the hot
// path, Result everywhere else.

#include <string>
#include <utility>
#include <variant>

namespace vgt {

struct Error {
  std::string message;
};

// `return fail("...")` from a function returning any Result.
inline Error fail(std::string message) {
  return Error{std::move(message)};
}

template <class T = void>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit on purpose
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  // Only when ok() (std::bad_variant_access otherwise).
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  // Empty when ok().
  const std::string& error() const {
    static const std::string none;
    return ok() ? none : std::get<1>(v_).message;
  }

 private:
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : failed_(true), message_(std::move(error.message)) {}  // NOLINT

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const std::string& error() const { return message_; }  // empty when ok()

 private:
  bool failed_ = false;
  std::string message_;
};

}  // namespace vgt
