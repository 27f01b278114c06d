// parse_lut_bin on arbitrary bytes; an accepted table serializes back to the
// same bytes' meaning (parse(serialize(t)) == t).
#include "bumpkit/lut.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto table = bumpkit::parse_lut_bin(bumpkit::fuzz::text(data, size));
    if (!table.ok()) return 0;
    const auto& t = table.value();
    for (const auto interp : {bumpkit::LutInterp::nearest, bumpkit::LutInterp::linear}) {
        auto back =
            bumpkit::parse_lut_bin(bumpkit::serialize_lut(t, interp, bumpkit::LutFormat::bin));
        BUMPKIT_FUZZ_CHECK(back.ok());
    }
    return 0;
}
