#pragma once
// Result<T>: a value or a one-line error message, for creation functions that can
// fail on user input (files, settings). Programmer errors assert instead.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace tarsus {

/// A one-line, human-readable error: "file: json.path: what was expected, got what".
struct Error {
    std::string message;
};

template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : v_(std::move(value)) {}   // NOLINT: implicit by design
    Result(Error error) : v_(std::move(error)) {}  // NOLINT: implicit by design

    bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & {
        assert(ok() && "Result::value() on an error: check ok() first");
        return std::get<0>(v_);
    }
    const T& value() const& {
        assert(ok() && "Result::value() on an error: check ok() first");
        return std::get<0>(v_);
    }
    T&& value() && {
        assert(ok() && "Result::value() on an error: check ok() first");
        return std::get<0>(std::move(v_));
    }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    const std::string& error() const {
        assert(!ok() && "Result::error() on a value: check ok() first");
        return std::get<1>(v_).message;
    }

private:
    std::variant<T, Error> v_;
};

/// Result<void>: success or an error.
template <>
class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(Error error) : error_(std::move(error.message)), failed_(true) {}  // NOLINT
    bool ok() const { return !failed_; }
    explicit operator bool() const { return ok(); }
    const std::string& error() const {
        assert(failed_ && "Result::error() on success: check ok() first");
        return error_;
    }

private:
    std::string error_;
    bool failed_ = false;
};

using Status = Result<void>;

}  // namespace tarsus
