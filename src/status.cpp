#include "bumpkit/status.hpp"

namespace bumpkit {

Status Status::error(ErrorCode code, std::string what, std::string file, std::string cause) {
    Status s;
    s.code_ = code == ErrorCode::ok ? ErrorCode::internal : code;
    s.what_ = std::move(what);
    s.file_ = std::move(file);
    s.cause_ = std::move(cause);
    return s;
}

std::string Status::message() const {
    std::string out;
    for (const std::string* part : {&what_, &file_, &cause_}) {
        if (part->empty()) continue;
        if (!out.empty()) out += ": ";
        out += *part;
    }
    return out;
}

Status Status::with_what(std::string what) const {
    Status s = *this;
    s.what_ = std::move(what);
    return s;
}

}  // namespace bumpkit
