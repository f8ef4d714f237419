// Errors as values: Result<T> holds either a T or an Error message that names
// the input and the place (`keymap.ini:12: unknown gesture 'Q7' in [fn]`).
// No exceptions cross a component boundary.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace afeis {

// A failure, described for a person: what went wrong and where.
struct Error {
  std::string message;
};

// Either a value or an Error. Check ok() before value().
template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}     // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  // The error; only valid when !ok().
  const Error& error() const { return std::get<Error>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Success or an Error, for operations with no value.
class Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error.message)), ok_(false) {}  // NOLINT
  static Status Ok() { return Status(); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  // The message; empty when ok().
  const std::string& message() const { return error_; }
  // The failure as an Error (only meaningful when !ok()), so that a function
  // returning Result<T> can pass a failed Status on: `return st.error();`.
  Error error() const { return Error{error_}; }

 private:
  std::string error_;
  bool ok_ = true;
};

}  // namespace afeis

// In a function returning a Result or a Status:
//   AFEIS_TRY(v, config.text("id", "x"));   declares `v` (a Result) and
//                                           returns its error when it failed;
//   AFEIS_CHECK(journal.append(line));      returns the error of a failed Status.
#define AFEIS_TRY(var, expr) \
  auto var = (expr);         \
  if (!var.ok()) return var.error()

#define AFEIS_CHECK(expr)                          \
  do {                                             \
    const ::afeis::Status afeis_check_ = (expr);   \
    if (!afeis_check_.ok()) return afeis_check_.error(); \
  } while (false)
