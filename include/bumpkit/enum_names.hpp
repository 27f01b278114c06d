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

/// EnumNames<E> may also have `aliases`, a table of (value, other spelling)
/// pairs that parse_enum accepts (`--y dx` for down); to_string and
/// enum_choices print only the canonical names.
template <class E>
concept HasEnumAliases = requires {
    EnumNames<E>::aliases;
};

/// Parses an exact (case-sensitive) name from EnumNames<E>::table, or one of
/// its aliases.
template <class E>
constexpr std::optional<E> parse_enum(std::string_view name) {
    for (const auto& [value, spelling] : EnumNames<E>::table)
        if (spelling == name) return value;
    if constexpr (HasEnumAliases<E>)
        for (const auto& [value, spelling] : EnumNames<E>::aliases)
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

/// The aliases for help text, e.g. "gl, opengl = up; dx, directx = down"
/// ("" when E has none).
template <class E>
std::string enum_aliases_text() {
    std::string out;
    if constexpr (HasEnumAliases<E>) {
        for (const auto& [value, canonical] : EnumNames<E>::table) {
            std::string names;
            for (const auto& [v, spelling] : EnumNames<E>::aliases)
                if (v == value) names += (names.empty() ? "" : ", ") + std::string(spelling);
            if (names.empty()) continue;
            out += (out.empty() ? "" : "; ") + names + " = " + std::string(canonical);
        }
    }
    return out;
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
