// bumpkit command line: parses, dispatches to one handler per subcommand and
// turns every failure into one line on stderr and a documented exit code:
//   0 ok, 1 check failed, 2 usage, 3 input, 4 output, 5 internal.
#include <iostream>

#include "common.hpp"
#include "guard.hpp"

int main(int argc, char** argv) {
    using namespace bumpkit;
    cli::ProcessGuard guard;
    CLI::App app{"bumpkit: normal maps for texture and asset pipelines", "bumpkit"};
    app.set_version_flag("--version", std::string("bumpkit ") + BUMPKIT_VERSION_STRING);
    app.require_subcommand(1);
    cli::Action action;
    cli::Registry registry{app, action};
    cli::add_from_height(registry);
    cli::add_polar(registry);
    cli::add_lut(registry);
    cli::add_shade(registry);
    cli::add_bench(registry);
    cli::add_synth(registry);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "bumpkit: error: usage: " << e.what() << " (see bumpkit --help)\n";
        return static_cast<int>(ErrorCode::usage);
    }
    cli::ProcessGuard::running(true);
    int code = 0;
    try {
        code = action ? action() : 0;
    } catch (const std::bad_alloc&) {
        code = cli::report(Status::error(ErrorCode::internal, "bumpkit", "", "out of memory"));
    } catch (const std::exception& e) {
        code = cli::report(Status::error(ErrorCode::internal, "bumpkit", "", e.what()));
    }
    cli::ProcessGuard::running(false);
    return code;
}
