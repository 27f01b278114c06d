// PolarLayout::from_metadata on arbitrary attributes: "key=value" per line.
// A layout it accepts must describe itself with the same metadata again.
#include "bumpkit/polar.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<std::pair<std::string, std::string>> attributes;
    for (const auto& line : bumpkit::fuzz::lines(bumpkit::fuzz::text(data, size))) {
        const auto eq = line.find('=');
        if (eq == std::string::npos) continue;
        std::string key = line.substr(0, eq);
        // Keys without a namespace name ours, so most inputs reach the checks.
        if (key.find(':') == std::string::npos) key = "bumpkit:polar:" + key;
        attributes.emplace_back(key, line.substr(eq + 1));
    }
    auto layout = bumpkit::PolarLayout::from_metadata(attributes);
    if (!layout.ok()) {
        BUMPKIT_FUZZ_CHECK(!layout.status().message().empty());
        return 0;
    }
    const auto again = bumpkit::PolarLayout::from_metadata(layout.value().metadata());
    BUMPKIT_FUZZ_CHECK(again.ok());
    BUMPKIT_FUZZ_CHECK(again.value().metadata() == layout.value().metadata());
    return 0;
}
