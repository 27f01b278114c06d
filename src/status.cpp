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

namespace {

// Control bytes (a newline in a file name or in a corrupt file's attribute
// name) are written as \xNN, so a message is always one line of text.
void append_printable(std::string& out, const std::string& part) {
    static const char* hex = "0123456789abcdef";
    for (const char ch : part) {
        const auto c = static_cast<unsigned char>(ch);
        if (c < 0x20 || c == 0x7f) {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        } else {
            out += ch;
        }
    }
}

}  // namespace

std::string Status::message() const {
    std::string out;
    for (const std::string* part : {&what_, &file_, &cause_}) {
        if (part->empty()) continue;
        if (!out.empty()) out += ": ";
        append_printable(out, *part);
    }
    return out;
}

Status Status::with_what(std::string what) const {
    Status s = *this;
    s.what_ = std::move(what);
    return s;
}

}  // namespace bumpkit
