// The one JSON writer of bumpkit's reports (internal: used by src/ and cli/,
// never by the public headers). Objects and arrays keep the order in which
// members are added and print on one line with ": " and ", " separators, e.g.
// {"width": 8, "height": 4}; an array can instead print one item per line.
// Doubles print with printf's %.<digits>g (6 significant digits unless a
// member asks for more) and a NaN or infinity prints as null, so a report is
// always valid JSON.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace bumpkit::json {

/// A JSON string literal (quotes and escapes included).
inline std::string quote(std::string_view s) {
    std::string out = "\"";
    for (const char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

/// A JSON number with `digits` significant digits (%.<digits>g); null when
/// `v` is not finite (JSON has no NaN or infinity).
inline std::string number(double v, int digits = 6) {
    if (!std::isfinite(v)) return "null";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

/// An integer or a boolean as JSON.
template <class T>
std::string integer(T v) {
    if constexpr (std::is_same_v<T, bool>)
        return v ? "true" : "false";
    else
        return std::to_string(v);
}

/// An array, built item by item.
class Array {
public:
    Array& raw(std::string json) {
        items_.push_back(std::move(json));
        return *this;
    }
    Array& string(std::string_view s) { return raw(quote(s)); }
    Array& number(double v, int digits = 6) { return raw(json::number(v, digits)); }
    template <class T>
    Array& integer(T v) {
        return raw(json::integer(v));
    }
    /// Items print one per line, indented by two spaces:
    /// "[\n  a,\n  b\n]" ("[\n]" when empty).
    Array& one_per_line() {
        one_per_line_ = true;
        return *this;
    }
    std::string str() const {
        std::string out = one_per_line_ ? "[\n" : "[";
        for (std::size_t i = 0; i < items_.size(); ++i) {
            if (one_per_line_)
                out += "  " + items_[i] + (i + 1 < items_.size() ? ",\n" : "\n");
            else
                out += (i ? ", " : "") + items_[i];
        }
        return out + "]";
    }

private:
    std::vector<std::string> items_;
    bool one_per_line_ = false;
};

/// An object, built member by member in the order the report lists them.
class Object {
public:
    Object& raw(std::string_view key, const std::string& json) {
        text_ += (count_++ ? ", " : "");
        text_ += quote(key);
        text_ += ": ";
        text_ += json;
        return *this;
    }
    Object& string(std::string_view key, std::string_view s) { return raw(key, quote(s)); }
    Object& number(std::string_view key, double v, int digits = 6) {
        return raw(key, json::number(v, digits));
    }
    template <class T>
    Object& integer(std::string_view key, T v) {
        return raw(key, json::integer(v));
    }
    Object& boolean(std::string_view key, bool v) { return raw(key, v ? "true" : "false"); }
    Object& null(std::string_view key) { return raw(key, "null"); }
    Object& array(std::string_view key, const Array& a) { return raw(key, a.str()); }
    Object& object(std::string_view key, const Object& o) { return raw(key, o.str()); }

    std::string str() const { return "{" + text_ + "}"; }
    /// The object and a newline: a report file's whole text.
    std::string line() const { return str() + "\n"; }

private:
    std::string text_;
    std::size_t count_ = 0;
};

}  // namespace bumpkit::json
