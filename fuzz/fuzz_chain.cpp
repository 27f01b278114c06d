// Chain parsing (cli/parse_chain.hpp): arbitrary arguments, one per line, are
// parsed into stages or refused with a usage error; nothing is run.
#include "fuzz_common.hpp"
#include "parse_chain.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto args = bumpkit::fuzz::lines(bumpkit::fuzz::text(data, size));
    if (args.size() > 64) args.resize(64);
    // Never let a parse reach a file: no -o, --json or other path would be
    // opened by parsing, but keep help and version output off the fuzzer's log.
    for (const auto& a : args)
        if (a == "--help" || a == "-h" || a == "--version") return 0;
    auto p = bumpkit::cli::parse_command(bumpkit::cli::split_chain(args), true);
    if (p.exit_code >= 0) BUMPKIT_FUZZ_CHECK(p.exit_code == 2 ? !p.error.empty() : true);
    return 0;
}
