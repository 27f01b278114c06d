// Parsers for option values (see parse.hpp).
#include "bumpkit/parse.hpp"

#include <charconv>
#include <cmath>
#include <vector>

namespace bumpkit {
namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
        s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
        s.remove_suffix(1);
    return s;
}

std::optional<double> number(std::string_view s) {
    s = trim(s);
    if (s.empty() || s.size() > 64) return std::nullopt;
    if (s.front() == '+') s.remove_prefix(1);
    double v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
        return std::nullopt;
    return v;
}

std::optional<std::vector<double>> numbers(std::string_view s, std::size_t count) {
    std::vector<double> out;
    while (out.size() < count) {
        const auto comma = s.find(',');
        const auto v = number(s.substr(0, comma));
        if (!v) return std::nullopt;
        out.push_back(*v);
        if (comma == std::string_view::npos) break;
        s.remove_prefix(comma + 1);
        if (out.size() == count) return std::nullopt;  // too many values
    }
    if (out.size() != count) return std::nullopt;
    return out;
}

}  // namespace

std::optional<Vec3> parse_vec3(std::string_view text) {
    const auto v = numbers(text, 3);
    if (!v) return std::nullopt;
    return Vec3{(*v)[0], (*v)[1], (*v)[2]};
}

std::optional<Vec3> parse_rgb(std::string_view text) {
    if (text.find(',') == std::string_view::npos) {
        const auto v = number(text);
        if (!v) return std::nullopt;
        return Vec3{*v, *v, *v};
    }
    return parse_vec3(text);
}

std::optional<std::pair<double, double>> parse_pair(std::string_view text) {
    const auto v = numbers(text, 2);
    if (!v) return std::nullopt;
    return std::pair{(*v)[0], (*v)[1]};
}

std::optional<std::pair<int, int>> parse_size(std::string_view text) {
    text = trim(text);
    auto integer = [](std::string_view s) -> std::optional<int> {
        int v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v < 1 || v > 65536)
            return std::nullopt;
        return v;
    };
    const auto x = text.find('x');
    if (x == std::string_view::npos) {
        const auto n = integer(text);
        if (!n) return std::nullopt;
        return std::pair{*n, *n};
    }
    const auto w = integer(text.substr(0, x)), h = integer(text.substr(x + 1));
    if (!w || !h) return std::nullopt;
    return std::pair{*w, *h};
}

}  // namespace bumpkit
