// bumpkit: one spelling per enum value, shared by parsing, printing, CLI help
// and error messages.
//
// Each public enum specializes EnumNames<E> with a table of (value, name)
// pairs; parse_enum, to_string and enum_choices read only that table, so the
// CLI, its help text and its errors can never disagree on a name.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace bumpkit {

template <class E>
struct EnumNames;  // specialized next to each enum: static constexpr table

/// Parses an exact (case-sensitive) name from EnumNames<E>::table.
template <class E>
constexpr std::optional<E> parse_enum(std::string_view name) {
    for (const auto& [value, spelling] : EnumNames<E>::table)
        if (spelling == name) return value;
    return std::nullopt;
}

/// The canonical name of a value ("?" for a value outside the table).
template <class E>
constexpr std::string_view to_string(E value) {
    for (const auto& [v, spelling] : EnumNames<E>::table)
        if (v == value) return spelling;
    return "?";
}

/// All names joined by '|', e.g. "wrap|clamp|mirror", for help and errors.
template <class E>
std::string enum_choices() {
    std::string out;
    for (const auto& entry : EnumNames<E>::table) {
        if (!out.empty()) out += '|';
        out += entry.second;
    }
    return out;
}

}  // namespace bumpkit
