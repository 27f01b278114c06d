#include "common.hpp"

#include <utility>

#include "stage.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

namespace bumpkit::cli {

namespace {
// Library errors name option fields; the CLI names the flag that sets each
// (issue 17, item 13). Longer names first where one is a prefix of another.
constexpr std::pair<std::string_view, std::string_view> kFieldFlags[] = {
    {"ShadeScene::lights", "--light"},
    {"ShadeScene::view", "--view"},
    {"ShadeScene::kd", "--kd"},
    {"ShadeScene::ks", "--ks"},
    {"ShadeScene::shininess", "--shininess"},
    {"ShadeScene::ambient", "--ambient"},
    {"ShadeScene::tile_u/v", "--tile"},
    {"ShadeScene::camera_distance", "--distance"},
    {"ShadeOptions::method", "--method"},
    {"ShadeOptions::table_bits", "--table-bits"},
    {"ShadeOptions::table_axis", "--table-size"},
    {"ShadeOptions::auto_table_csv", "--auto-table"},
    {"BenchOptions::repetitions", "--repetitions"},
    {"BlendOptions::detail_tile_u/v", "--detail-tile U,V"},
    {"HeightToNormalOptions::channel", "--channel"},
    {"HeightToNormalOptions::keep_alpha", "--keep-alpha"},
    {"HeightToNormalOptions::nan_as", "--nan-as"},
    {"MipOptions::levels", "--levels"},
    {"ReadOptions::max_memory", "--max-memory"},
    {"ReadOptions::max_pixels", "--max-pixels"},
    {"WriteOptions::type", "--depth"},
};
}  // namespace

std::string flags_for_fields(std::string text) {
    for (const auto& [field, flag] : kFieldFlags)
        for (std::size_t at = text.find(field); at != std::string::npos;
             at = text.find(field, at + flag.size()))
            text.replace(at, field.size(), flag);
    return text;
}

std::string cli_message(const Status& status) {
    return flags_for_fields(status.message());
}

int report(const Status& status) {
    std::cerr << "bumpkit: error: " << cli_message(status) << '\n';
    return static_cast<int>(status.code());
}

namespace {
bool g_messages_to_stderr = false;
bool g_report_to_stdout = false;  // a --json - report claimed standard output
}  // namespace

void set_messages_to_stderr(bool on) {
    g_messages_to_stderr = on;
}

void inform(bool quiet, const std::string& line) {
    if (quiet) return;
    (g_messages_to_stderr ? std::cerr : std::cout) << line << '\n';
}

namespace {
std::atomic<const char*> g_stage{""};
std::atomic<const char*> g_phase{""};
}  // namespace

void set_phase(const char* stage, const char* phase) {
    g_stage = stage;
    g_phase = phase;
}

ProgressLine::ProgressLine(bool on, bool forced) : forced_(forced) {
    if (on) thread_ = std::jthread([this](std::stop_token stop) { loop(stop); });
}

ProgressLine::~ProgressLine() {
    if (!thread_.joinable()) return;
    thread_.request_stop();
    thread_.join();
    if (shown_ && !forced_) std::fprintf(stderr, "\r%*s\r", width_, "");
}

void ProgressLine::loop(const std::stop_token& stop) {
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    const auto step = forced_ ? std::chrono::milliseconds(1000) : std::chrono::milliseconds(250);
    auto next = start + std::chrono::milliseconds(1000);
    while (!stop.stop_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        const auto now = clock::now();
        if (now < next) continue;
        next = now + step;
        const double s = std::chrono::duration<double>(now - start).count();
        char line[160];
        const int n = std::snprintf(line, sizeof line, "bumpkit: %s: %s %.1f s", g_stage.load(),
                                    g_phase.load(), s);
        if (forced_) {
            std::fprintf(stderr, "%s\n", line);
        } else {
            std::fprintf(stderr, "\r%-*s", width_, line);
            width_ = std::max(width_, n);
        }
        std::fflush(stderr);
        shown_ = true;
    }
}

namespace {
thread_local std::vector<std::string> t_notes;
}

void note(const std::string& line) {
    t_notes.push_back(line);
}

std::vector<std::string> take_notes() {
    return std::exchange(t_notes, {});
}

void note_decoded(const char* stage, const std::string& file, const DecodedAs& decoded,
                  PixelType type) {
    const std::string head = "bumpkit: " + std::string(stage) + ": " + file + ": ";
    if (decoded.layout == ChannelLayout::xy)
        note(head + "read as X and Y (two channels, or --reconstruct-z): Z rebuilt");
    else if (decoded.layout == ChannelLayout::dxt5nm)
        note(head + "read as DXT5nm (X in alpha, Y in green; red and blue constant): Z rebuilt");
    if (is_float(type) && decoded.encoding == SampleRange::unit_interval)
        note(head +
             "float samples in 0..1: read as n * 0.5 + 0.5 (--encoding signed reads "
             "them as they are)");
}

CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            double v = 0;
            if (!CLI::detail::lexical_cast(s, v)) return "'" + s + "' is not a number";
            return std::isfinite(v) ? std::string() : "'" + s + "' is not a finite number";
        },
        "FINITE");
}

std::string source_date_epoch_error() {
    const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
    if (epoch == nullptr || *epoch == '\0') return {};
    constexpr long long kMax = 253402300799LL;  // 9999-12-31T23:59:59Z
    char* end = nullptr;
    errno = 0;
    const long long seconds = std::strtoll(epoch, &end, 10);
    const bool digits = epoch[0] >= '0' && epoch[0] <= '9';
    if (!digits || end == epoch || *end != '\0' || errno == ERANGE || seconds < 0 || seconds > kMax)
        return "'" + std::string(epoch) +
               "' is not a number of seconds from 0 to 253402300799 (9999-12-31T23:59:59Z)";
    return {};
}

void add_common_options(CLI::App* app, CommonOptions& o) {
    // Outputs are stamped from SOURCE_DATE_EPOCH: an invalid value is an
    // error (the reproducible-builds convention), refused before any work.
    app->parse_complete_callback([] {
        if (const std::string e = source_date_epoch_error(); !e.empty())
            throw CLI::ValidationError("SOURCE_DATE_EPOCH", e);
    });
    app->add_option("--threads", o.exec.threads,
                    "Worker threads (0 = all cores; output is identical for any count)")
        ->check(Range(0, 1024))
        ->capture_default_str();
    add_enum(app, "--simd", o.exec.simd, "Instruction set: auto uses AVX2 where the CPU has it");
    app->add_option("--max-pixels", o.read.max_pixels,
                    "Refuse inputs larger than this many pixels (checked from the header)")
        ->check(Range(std::uint64_t{1}, std::uint64_t{1} << 40))
        ->capture_default_str();
    app->add_option_function<double>(
           "--max-memory",
           [&o](double mib) { o.read.max_memory = static_cast<std::uint64_t>(mib * 1048576.0); },
           "Refuse inputs needing more MiB than this, estimated from the header (0 = no limit; "
           "default: half the RAM)")
        ->check(memory_mib());
    if (o.read.max_memory == 0) {
        const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
        if (pages > 0 && page > 0)
            o.read.max_memory =
                static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2;
    }
    app->add_flag("-q,--quiet", o.quiet, "Print nothing on success");
    app->add_flag("--timings", o.timings,
                  "Print on stderr the seconds spent reading files, writing files and on the rest");
    app->add_flag("--progress", o.progress,
                  "Show the progress line (stage, phase, seconds) even when stderr is not a "
                  "terminal (on a terminal it shows after 1 s unless --quiet)");
}

CLI::Validator memory_mib() {
    const Range range(0.0, 1e9);
    return CLI::Validator(
        [range](std::string& v) -> std::string {
            if (std::string e = range(v); !e.empty()) return e;
            const double x = std::atof(v.c_str());
            return x > 0 && x < 1 ? "--max-memory is 0 (no limit) or at least 1 MiB"
                                  : std::string();
        },
        "MiB");
}

std::uint64_t stage_memory_estimate(int width, int height, int channels, double factor) {
    return static_cast<std::uint64_t>(
        static_cast<double>(estimated_memory(width, height, channels)) * std::max(factor, 1.0));
}

Status load_with_estimate(Stage& stage, StageData& d, double factor) {
    // Judged by the reader from the header of the bytes it read (one read of
    // the file), standard input included.
    stage.common.read.working_set = factor;
    return stage.Stage::load(d);
}

Status check_made_size(const std::string& option, int width, int height, std::uint64_t bytes,
                       const ReadOptions& read) {
    const auto pixels = static_cast<std::uint64_t>(std::max(width, 0)) *
                        static_cast<std::uint64_t>(std::max(height, 0));
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    if (pixels > read.max_pixels)
        return Status::error(ErrorCode::usage, option + " " + size, "",
                             "exceeds --max-pixels " + std::to_string(read.max_pixels));
    if (read.max_memory > 0 && bytes > read.max_memory)
        return Status::error(ErrorCode::usage, option + " " + size, "",
                             "needs about " + std::to_string(bytes >> 20) +
                                 " MiB, over --max-memory " +
                                 std::to_string(read.max_memory >> 20) + " MiB");
    return {};
}

std::string clamp_note(const StoreClamp& c, PixelType type) {
    std::string s;
    if (c.clamped > 0)
        s += ", " + std::to_string(c.clamped) + " texels clamped to the largest " +
             (type == PixelType::f16 ? "half" : "float") + " value";
    if (c.nan > 0) s += ", " + std::to_string(c.nan) + " NaN texels stored as 0";
    return s;
}

std::string stored_note(const StoreClamp& c, PixelType type) {
    const std::string s = clamp_note(c, type);
    return s.empty() ? s : "\nstored:" + s.substr(1);
}

Result<PixelType> resolve_output_type(std::optional<PixelType> requested, PixelType input,
                                      const std::string& path) {
    const auto types = storable_types(path);
    if (types.empty())
        return Status::error(ErrorCode::usage, "write", path,
                             "unsupported output format (use .png, .exr, .tif, .tga, .jpg, .bmp)");
    if (!requested) return *default_output_type(input, path);
    if (std::find(types.begin(), types.end(), *requested) == types.end()) {
        std::string can;
        for (PixelType t : types)
            can += (can.empty() ? "" : ", ") + std::string(to_string(t));
        return Status::error(ErrorCode::usage, "--depth " + std::string(to_string(*requested)),
                             path, "this format stores only " + can);
    }
    return *requested;
}

bool format_stores_alpha(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& ch : ext)
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return ext != ".jpg" && ext != ".jpeg" && ext != ".jpe" && ext != ".jfif";
}

std::vector<std::pair<std::string, std::string>> provenance(const std::string& subcommand,
                                                            const std::string& parameters) {
    const std::string software = std::string("bumpkit ") + BUMPKIT_VERSION_STRING;
    return {{"Software", software},
            {"ImageDescription", "bumpkit " + subcommand + " " + parameters},
            {"bumpkit:version", BUMPKIT_VERSION_STRING},
            {"bumpkit:command", subcommand},
            {"bumpkit:parameters", parameters}};
}

Result<Image> read_normals(const std::string& path, const ReadOptions& read,
                           const NormalDecodeOptions& decode, ImageInfo* info) {
    auto loaded = read_image(path, read);
    if (!loaded) return loaded.status();
    if (info) *info = loaded.value().info;
    Image normals;
    DecodedAs decoded;
    if (Status s = decode_normals(loaded.value().pixels.view(), loaded.value().info.type, decode,
                                  normals, {}, &decoded);
        !s)
        return Status::error(s.code(), s.what(), path, s.cause());
    note_decoded("read", path, decoded, loaded.value().info.type);
    return normals;
}

Status check_report_path(const std::string& report, const std::string& output,
                         const std::vector<std::string>& inputs) {
    if (report.empty()) return {};
    if (report == "-") {
        if (output == "-")
            return Status::error(ErrorCode::usage, "--json -", "",
                                 "the image output is standard output too (-o -)");
        if (g_report_to_stdout || g_messages_to_stderr)
            return Status::error(ErrorCode::usage, "--json -", "",
                                 "another output already goes to standard output");
        g_report_to_stdout = true;
        set_messages_to_stderr(true);  // nothing but the report on stdout
        return {};
    }
    if (same_file(report, output))
        return Status::error(ErrorCode::usage, "--json", report, "is also the output image");
    for (const std::string& in : inputs)
        if (!in.empty() && same_file(report, in))
            return Status::error(ErrorCode::output, "write", report,
                                 "refusing to overwrite an input file");
    std::error_code ec;
    auto dir = std::filesystem::path(report).parent_path();
    if (dir.empty()) dir = ".";
    if (!std::filesystem::is_directory(dir, ec))
        return Status::error(ErrorCode::output, "write", report, "folder does not exist");
    if (std::filesystem::is_directory(report, ec))
        return Status::error(ErrorCode::output, "write", report, "is a directory");
    return {};
}

Status write_report(const std::string& report, const std::string& text, const std::string& output,
                    const std::vector<std::string>& inputs) {
    if (report.empty()) return {};
    if (report == "-") {
        std::cout << text << std::flush;
        if (std::cout) return {};
        std::error_code ec;
        std::filesystem::remove(output, ec);
        return Status::error(ErrorCode::output, "write", "-", "cannot write standard output");
    }
    Status s = write_file(report, text, inputs);
    if (!s) {
        std::error_code ec;
        std::filesystem::remove(output, ec);
    }
    return s;
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string depth_label(PixelType t) {
    switch (t) {
    case PixelType::u8: return "8-bit";
    case PixelType::u16: return "16-bit";
    case PixelType::f16: return "half";
    default: return "float";
    }
}

CLI::Option* add_enum(CLI::App* app, const std::string& name, EdgeModes& value,
                      const std::string& help) {
    const std::string choices = enum_choices<EdgeMode>();
    auto* opt = app->add_option_function<std::string>(
        name, [&value](const std::string& s) { value = *parse_edge_modes(s); },
        help + " (" + choices + " for both axes, or X,Y such as wrap,clamp; default " +
            to_string(value) + ")");
    opt->type_name("NAME[,NAME]");
    opt->check(CLI::Validator(
        [choices](std::string& s) -> std::string {
            return parse_edge_modes(s)
                       ? std::string()
                       : "'" + s + "' is not one of " + choices + ", nor two of them as X,Y";
        },
        ""));
    return opt;
}

}  // namespace bumpkit::cli
