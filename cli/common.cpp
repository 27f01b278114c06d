#include "common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace bumpkit::cli {

int report(const Status& status) {
    std::cerr << "bumpkit: error: " << status.message() << '\n';
    return static_cast<int>(status.code());
}

namespace {
bool g_messages_to_stderr = false;
}

void set_messages_to_stderr(bool on) {
    g_messages_to_stderr = on;
}

void inform(bool quiet, const std::string& line) {
    if (quiet) return;
    (g_messages_to_stderr ? std::cerr : std::cout) << line << '\n';
}

void add_common_options(CLI::App* app, CommonOptions& o) {
    app->add_option("--threads", o.exec.threads,
                    "Worker threads (0 = all cores; output is identical for any count)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    add_enum(app, "--simd", o.exec.simd, "Instruction set: auto uses AVX2 where the CPU has it");
    app->add_option("--max-pixels", o.read.max_pixels,
                    "Refuse inputs larger than this many pixels (checked from the header)")
        ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40))
        ->capture_default_str();
    app->add_option_function<double>(
           "--max-memory",
           [&o](double mib) { o.read.max_memory = static_cast<std::uint64_t>(mib * 1048576.0); },
           "Refuse inputs needing more MiB than this, estimated from the header (default: half the "
           "RAM)")
        ->check(CLI::Range(1.0, 1e9));
    if (o.read.max_memory == 0) {
        const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
        if (pages > 0 && page > 0)
            o.read.max_memory =
                static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2;
    }
    app->add_flag("-q,--quiet", o.quiet, "Print nothing on success");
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
    if (Status s =
            decode_normals(loaded.value().pixels.view(), loaded.value().info.type, decode, normals);
        !s)
        return Status::error(s.code(), s.what(), path, s.cause());
    return normals;
}

Status check_report_path(const std::string& report, const std::string& output,
                         const std::vector<std::string>& inputs) {
    if (report.empty()) return {};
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
    Status s = write_file(report, text, inputs);
    if (!s) {
        std::error_code ec;
        std::filesystem::remove(output, ec);
    }
    return s;
}

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (const char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += ch;
        }
    }
    return out + "\"";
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

}  // namespace bumpkit::cli
