// The option-value parsers: whatever they accept is finite and in range.
#include <cmath>

#include "bumpkit/bumpkit.hpp"
#include "fuzz_common.hpp"

namespace {

template <class E>
void enum_round_trip(std::string_view s) {
    if (const auto e = bumpkit::parse_enum<E>(s))
        BUMPKIT_FUZZ_CHECK(bumpkit::parse_enum<E>(bumpkit::to_string(*e)) == e);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string s = bumpkit::fuzz::text(data, size);
    if (const auto v = bumpkit::parse_vec3(s))
        BUMPKIT_FUZZ_CHECK(std::isfinite(v->x) && std::isfinite(v->y) && std::isfinite(v->z));
    if (const auto v = bumpkit::parse_rgb(s))
        BUMPKIT_FUZZ_CHECK(std::isfinite(v->x) && std::isfinite(v->y) && std::isfinite(v->z));
    if (const auto p = bumpkit::parse_pair(s))
        BUMPKIT_FUZZ_CHECK(std::isfinite(p->first) && std::isfinite(p->second));
    if (const auto z = bumpkit::parse_size(s))
        BUMPKIT_FUZZ_CHECK(z->first >= 1 && z->first <= 65536 && z->second >= 1 &&
                           z->second <= 65536);
    enum_round_trip<bumpkit::ShadeMethod>(s);
    enum_round_trip<bumpkit::LutInterp>(s);
    enum_round_trip<bumpkit::LutFormat>(s);
    enum_round_trip<bumpkit::PolarBits>(s);
    enum_round_trip<bumpkit::BRange>(s);
    enum_round_trip<bumpkit::YConvention>(s);
    enum_round_trip<bumpkit::HeightRange>(s);
    return 0;
}
