// Batch manifests (cli/manifest.hpp): any text is parsed or refused with an
// error naming the manifest line; accepted entries have both paths.
#include <sstream>

#include "fuzz_common.hpp"
#include "manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::istringstream in(bumpkit::fuzz::text(data, size));
    std::vector<bumpkit::cli::ManifestEntry> entries;
    const auto s =
        bumpkit::cli::parse_manifest(in, "/fuzz/list.txt", {"from-height", "shade"}, entries);
    if (!s.ok()) {
        BUMPKIT_FUZZ_CHECK(s.message().find("/fuzz/list.txt:") != std::string::npos);
        return 0;
    }
    for (const auto& e : entries) {
        BUMPKIT_FUZZ_CHECK(!e.input.empty() && !e.output.empty());
        BUMPKIT_FUZZ_CHECK(e.extra.size() == 2);
    }
    return 0;
}
