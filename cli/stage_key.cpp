// Keys and provenance from the parsed command line (see stage_key.hpp).
#include "stage_key.hpp"

#include <link.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "bumpkit/content_hash.hpp"
#include "bumpkit/io.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

struct Neutral {
    const char* name;
    const char* reason;
};

// The one place that declares options which cannot change an output's bytes.
// tests/cli/test_cli_keys.cpp runs every chainable subcommand with each of
// them and asserts byte-identical outputs; test_stage_key.cpp asserts that
// every other option changes the key.
constexpr Neutral kNeutralOptions[] = {
    {"--help", "prints help and exits"},
    {"--output", "the target itself: the key is stored in it and compared with it"},
    {"--threads", "rows are split across threads with fixed work splits: the same bytes"},
    {"--simd", "AVX2 and baseline kernels run the same float operations: the same bytes"},
    {"--quiet", "messages only"},
    {"--timings", "prints where the time went"},
    {"--progress", "prints the elapsed time on stderr"},
    {"--max-pixels", "a limit: a run within it writes what it would without it"},
    {"--max-memory", "a limit: a run within it writes what it would without it"},
    {"--json", "a report file beside the output"},
    {"--explain", "prints the shading plan"},
    {"--if-changed", "decides whether to run, not what is written"},
    {"--stream", "from-height's streamed and whole-image paths write the same bytes"},
};

struct FileOption {
    const char* stage;  ///< "" for every stage
    const char* name;
};

// Options whose value names a file the stage reads (keyed by content).
constexpr FileOption kFileOptions[] = {
    {"shade", "--albedo"},      {"shade", "--gloss"}, {"shade", "--auto-table"},
    {"shade", "--ocio-config"}, {"blend", "detail"},  {"compare", "b"},
};

// The positional that names a stage's main input.
constexpr const char* kPrimary[] = {"input", "base", "a"};

std::string quoted(const std::string& v) {
    if (!v.empty() && v.find_first_of(" \t\n\"'\\") == std::string::npos) return v;
    std::string q = "'";
    for (char c : v)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

bool reads_colour(const Stage& s) {
    return std::strcmp(s.name(), "shade") == 0;
}

}  // namespace

OptionRole option_role(const std::string& stage, const std::string& name) {
    for (const Neutral& n : kNeutralOptions)
        if (name == n.name) return OptionRole::neutral;
    for (const FileOption& f : kFileOptions)
        if (name == f.name && (*f.stage == '\0' || stage == f.stage)) return OptionRole::file;
    for (const char* p : kPrimary)
        if (name == p) return OptionRole::primary;
    return OptionRole::value;
}

std::string option_name(const CLI::Option& o) {
    if (!o.get_lnames().empty()) return "--" + o.get_lnames().front();
    if (!o.get_snames().empty()) return "-" + o.get_snames().front();
    return o.get_name(true);
}

const char* neutral_reason(const std::string& name) {
    for (const Neutral& n : kNeutralOptions)
        if (name == n.name) return n.reason;
    return "";
}

std::vector<GivenOption> capture_given(const CLI::App& sub) {
    std::vector<GivenOption> given;
    for (const CLI::Option* o : sub.get_options()) {
        if (o->count() == 0) continue;
        given.push_back({option_name(*o), o->results()});
    }
    std::stable_sort(given.begin(), given.end(),
                     [](const GivenOption& a, const GivenOption& b) { return a.name < b.name; });
    return given;
}

std::string describe_given(const Stage& stage) {
    std::string text;
    for (const GivenOption& g : stage.given) {
        if (option_role(stage.name(), g.name) == OptionRole::neutral ||
            option_role(stage.name(), g.name) == OptionRole::primary)
            continue;
        const bool positional = g.name.front() != '-';
        for (const std::string& v : g.values) {
            if (!text.empty()) text += ' ';
            if (!positional) text += g.name + ' ';
            text += quoted(v);
        }
    }
    return text;
}

std::vector<std::string> stage_file_inputs(const Stage& stage) {
    std::vector<std::string> files;
    bool has_config = false;
    for (const GivenOption& g : stage.given)
        if (option_role(stage.name(), g.name) == OptionRole::file) {
            files.insert(files.end(), g.values.begin(), g.values.end());
            has_config = has_config || g.name == "--ocio-config";
        }
    if (reads_colour(stage) && !has_config)
        if (const char* env = std::getenv("OCIO"); env != nullptr && *env != '\0')
            files.emplace_back(env);
    return files;
}

std::string chain_key_text(const std::vector<std::unique_ptr<Stage>>& stages) {
    std::string text = std::string("bumpkit ") + BUMPKIT_VERSION_STRING + " build " + build_id();
    if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH"); epoch != nullptr)
        text += std::string("\nSOURCE_DATE_EPOCH=") + epoch;
    for (const auto& s : stages) {
        text += "\nstage ";
        text += s->name();
        for (const GivenOption& g : s->given) {
            const OptionRole role = option_role(s->name(), g.name);
            if (role == OptionRole::neutral || role == OptionRole::primary) continue;
            text += "\n  " + g.name;
            for (const std::string& v : g.values)
                text += " [" + v + "]";
        }
        for (const std::string& f : stage_file_inputs(*s)) {
            auto h = hash_file(f);
            text += "\n  file [" + f + "] " + (h ? hash_hex(h.value()) : std::string("unreadable"));
        }
    }
    return text;
}

std::string output_key(const std::string& key_text, std::uint64_t input_hash) {
    const std::string text = key_text + "\ninput " + hash_hex(input_hash);
    return hash_hex(content_hash(text.data(), text.size()));
}

namespace {

// How many objects were loaded at start-up, counted before main(): the
// OpenImageIO module and the ~260 libraries it brings are loaded later, and
// only by runs that need them, so build_id() leaves everything after these
// out and names the module by its files instead (codec_module_identity()):
// the key is the same whether or not this process loaded the module yet.
const int startup_objects = [] {
    int n = 0;
    dl_iterate_phdr(
        [](dl_phdr_info*, std::size_t, void* count) -> int {
            ++*static_cast<int*>(count);
            return 0;
        },
        &n);
    return n;
}();

}  // namespace

std::string compute_build_id() {
    {
        // The GNU build ID of every object loaded at start-up (the program,
        // libbumpkit when shared, OpenEXR, OpenColorIO, ...): a rebuilt or
        // upgraded library that can change the bytes is a new key. The
        // kernel's vDSO is left out (a kernel update changes no output).
        struct Walk {
            std::string ids;
            int index = 0;
        } walk;
        dl_iterate_phdr(
            [](dl_phdr_info* info, std::size_t, void* out) -> int {
                auto& w = *static_cast<Walk*>(out);
                if (w.index++ >= startup_objects) return 0;
                if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, "vdso") != nullptr)
                    return 0;
                for (int i = 0; i < info->dlpi_phnum; ++i) {
                    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
                    if (ph.p_type != PT_NOTE) continue;
                    const auto* p =
                        reinterpret_cast<const unsigned char*>(info->dlpi_addr + ph.p_vaddr);
                    const unsigned char* end = p + ph.p_memsz;
                    while (p + sizeof(ElfW(Nhdr)) <= end) {
                        ElfW(Nhdr) n;
                        std::memcpy(&n, p, sizeof n);
                        const unsigned char* name = p + sizeof n;
                        const unsigned char* desc = name + ((n.n_namesz + 3) & ~3u);
                        if (n.n_type == NT_GNU_BUILD_ID && n.n_namesz == 4 &&
                            std::memcmp(name, "GNU", 4) == 0 && desc + n.n_descsz <= end) {
                            static const char* digits = "0123456789abcdef";
                            for (unsigned k = 0; k < n.n_descsz; ++k) {
                                w.ids += digits[desc[k] >> 4];
                                w.ids += digits[desc[k] & 15];
                            }
                            w.ids += ' ';
                            return 0;
                        }
                        p = desc + ((n.n_descsz + 3) & ~3u);
                    }
                }
                return 0;
            },
            &walk);
        std::string& ids = walk.ids;
        if (ids.empty()) {
            auto h = hash_file("/proc/self/exe");
            ids = h ? "exe-" + hash_hex(h.value()) + " " : std::string("unknown ");
        }
        // The OpenImageIO module and its libraries, from their files on disk
        // (not loaded for this): always part of the key, whether or not this
        // output goes through the module.
        const std::string module = codec_module_identity();
        // The program's own ID first (readable in the key text), then a hash
        // of all of them.
        const std::string all = ids + module;
        return ids.substr(0, ids.find(' ')) + "+" + hash_hex(content_hash(all.data(), all.size()));
    }
}

const std::string& build_id() {
    static const std::string id = compute_build_id();
    return id;
}

}  // namespace bumpkit::cli
