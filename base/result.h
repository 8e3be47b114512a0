#pragma once
// Result<T>: a value or an error message. Factories and every fallible stage return one, so a
// caller can report "what was wrong" and skip a frame without exceptions crossing layers.
#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace stepmap {

struct Error {
  std::string message;
};

inline Error make_error(std::string message) {
  return Error{std::move(message)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : state_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    assert(ok());
    return std::get<0>(state_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(state_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(state_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<1>(state_);
  }
  const std::string& message() const { return error().message; }

 private:
  std::variant<T, Error> state_;
};

// Status: success or an error, for operations with no value.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), failed_(true) {}  // NOLINT

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return error_; }
  const std::string& message() const { return error_.message; }

 private:
  Error error_{};
  bool failed_ = false;
};

inline Status ok_status() {
  return Status{};
}

}  // namespace stepmap

// Propagates an error from an expression returning Status or Result<T>.
#define STEPMAP_TRY(expr)                 \
  do {                                    \
    auto&& stepmap_try_result_ = (expr);  \
    if (!stepmap_try_result_.ok()) {      \
      return stepmap_try_result_.error(); \
    }                                     \
  } while (false)
