// Result<T>: what the file loaders return. Either the value, or a LoadError
// that names the file, the line (when there is one) and what was wrong.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace marca::maps {

struct LoadError {
  std::string file;  // path as the caller gave it
  int line{0};       // 1-based; 0 = no line (whole file, binary data)
  std::string what;  // what was wrong / what was expected

  [[nodiscard]] std::string message() const {
    if (line > 0) return file + ":" + std::to_string(line) + ": " + what;
    return file + ": " + what;
  }
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}          // NOLINT(google-explicit-constructor)
  Result(LoadError error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  [[nodiscard]] T& value() { return std::get<0>(v_); }
  [[nodiscard]] const T& value() const { return std::get<0>(v_); }
  [[nodiscard]] const LoadError& error() const { return std::get<1>(v_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }

 private:
  std::variant<T, LoadError> v_;
};

}  // namespace marca::maps
