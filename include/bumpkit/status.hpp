// bumpkit: error reporting shared by every library entry point.
//
// Library code never throws across its public API and never exits the
// process: every fallible call returns a Status or a Result<T>. Exceptions from
// third-party libraries are caught in the adapters (I/O, colour) and turned
// into a Status there.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace bumpkit {

/// Error categories. The CLI maps each one to its documented exit code, so the
/// numeric values are the exit codes (0 ok, 1 is reserved for "checked and
/// failed", e.g. a comparison outside its tolerance).
enum class ErrorCode : int {
    ok = 0,
    usage = 2,     ///< bad options or option combinations
    input = 3,     ///< an input file is missing, unreadable or has bad content; also out
                   ///< of memory, wherever it happens (the image is too large for the
                   ///< memory the process may have, as when --max-memory refuses it)
    output = 4,    ///< an output cannot be written
    internal = 5,  ///< a bug or an unexpected library failure
};

/// Success, or an error with a category and a three-part message
/// `<what>: <file>: <cause>` (empty parts are left out when printed).
class [[nodiscard]] Status {
public:
    Status() = default;  ///< success

    static Status error(ErrorCode code, std::string what, std::string file, std::string cause);

    bool ok() const noexcept { return code_ == ErrorCode::ok; }
    explicit operator bool() const noexcept { return ok(); }
    ErrorCode code() const noexcept { return code_; }
    const std::string& what() const noexcept { return what_; }
    const std::string& file() const noexcept { return file_; }
    const std::string& cause() const noexcept { return cause_; }

    /// One line: "<what>: <file>: <cause>", without the empty parts; control
    /// characters (a newline in a file name) are written as \xNN.
    std::string message() const;

    /// Same error with a different `what` (the stage that reports it).
    Status with_what(std::string what) const;

private:
    ErrorCode code_ = ErrorCode::ok;
    std::string what_, file_, cause_;
};

/// A value or the Status that explains why there is none.
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : v_(std::move(value)) {}         // NOLINT: implicit by design
    Result(Status status) : v_(std::move(status)) {}  // NOLINT: implicit by design

    bool ok() const noexcept { return std::holds_alternative<T>(v_); }
    explicit operator bool() const noexcept { return ok(); }

    /// Precondition: ok().
    T& value() & { return std::get<T>(v_); }
    const T& value() const& { return std::get<T>(v_); }
    T&& value() && { return std::get<T>(std::move(v_)); }

    /// The error, or a success Status when ok().
    Status status() const { return ok() ? Status{} : std::get<Status>(v_); }

private:
    std::variant<T, Status> v_;
};

}  // namespace bumpkit
