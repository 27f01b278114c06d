// Running a chain of stages (see stage.hpp).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <set>

#include "stage.hpp"

namespace bumpkit::cli {

const char* kind_name(StageData::Kind k) {
    switch (k) {
    case StageData::Kind::image: return "an image";
    case StageData::Kind::normals: return "a normal map";
    case StageData::Kind::polar: return "a polar map";
    default: return "a shaded image";
    }
}

Status Stage::load(StageData& d) {
    auto loaded = read_image(input, common.read);
    if (!loaded) return loaded.status();
    d.info = loaded.value().info;
    d.image = std::move(loaded.value().pixels);
    d.kind = StageData::Kind::image;
    d.origin = input;
    return {};
}

Image alpha_of(const StageData& d) {
    if (d.kind != StageData::Kind::image || d.image.channels() != 4 ||
        !d.info.attribute("bumpkit:polar:version").empty())
        return {};
    Image alpha = Image::uninitialized(d.image.width(), d.image.height(), 1);
    for (int y = 0; y < d.image.height(); ++y)
        for (int x = 0; x < d.image.width(); ++x)
            alpha.view().row(y)[x] = d.image.view().row(y)[4 * x + 3];
    return alpha;
}

Status to_normals(StageData& d, const NormalDecodeOptions& decode, const Execution& exec,
                  const char* stage) {
    if (d.kind == StageData::Kind::image && !d.info.attribute("bumpkit:polar:version").empty()) {
        auto p = polar_from_stored(d.image, d.info.type, d.info.attributes, d.info.channel_names);
        if (!p) return Status::error(p.status().code(), stage, d.origin, p.status().cause());
        d.polar = std::move(p).value();
        d.kind = StageData::Kind::polar;
    }
    if (d.kind == StageData::Kind::polar) {
        Image normals;
        if (Status s = polar_to_normals(d.polar, exec, normals); !s)
            return Status::error(s.code(), stage, d.origin, s.cause());
        d.y = d.polar.layout.source_y;
        d.image = std::move(normals);
        d.kind = StageData::Kind::normals;
    } else if (d.kind == StageData::Kind::image) {
        Image normals;
        if (Status s = decode_normals(d.image.view(), d.info.type, decode, normals); !s)
            return Status::error(s.code(), stage, d.origin, s.cause());
        d.image = std::move(normals);
        d.kind = StageData::Kind::normals;
        d.y = decode.y;
    }
    if (d.kind != StageData::Kind::normals)
        return Status::error(ErrorCode::usage, stage, "",
                             std::string("needs a normal map, not ") + kind_name(d.kind));
    return {};
}

std::string output_format_path(const std::string& output, const std::string& format) {
    return output == "-" ? "stdout." + (format.empty() ? std::string("png") : format) : output;
}

WriteOptions stage_write_options(const Stage& stage, const StageData& d, PixelType type) {
    WriteOptions w;
    w.type = type;
    const std::string here = std::string(stage.name()) + " " + stage.parameters();
    const std::string chain = d.history.empty() ? here : d.history;
    w.metadata = provenance(stage.name(), stage.parameters());
    if (chain != here) w.metadata.emplace_back("bumpkit:chain", chain);
    if (!d.hash.empty()) {
        // In the ImageDescription too: TIFF keeps only its own tags.
        for (auto& [k, v] : w.metadata)
            if (k == "ImageDescription") v += " [hash " + d.hash + "]";
        w.metadata.emplace_back("bumpkit:hash", d.hash);
    }
    w.protected_paths = {d.origin};
    for (const std::string& p : stage.extra_inputs())
        w.protected_paths.push_back(p);
    return w;
}

void add_stage_io(CLI::App* sub, Stage& stage, const std::string& output_help) {
    sub->add_option("-o,--output", stage.output, output_help + " ('-' for standard output)");
    sub->add_option("--format", stage.common.format,
                    "Format of '-' output: png, exr, tif (default png)")
        ->check(CLI::IsMember({"png", "exr", "tif"}));
    add_common_options(sub, stage.common);
}

Status check_chain(const std::vector<std::unique_ptr<Stage>>& stages) {
    const Stage& last = *stages.back();
    if (last.output.empty() && last.writes_output())
        return Status::error(ErrorCode::usage, last.name(), "",
                             "--output (-o) is required on the last stage");
    for (std::size_t k = 0; k + 1 < stages.size(); ++k)
        if (!stages[k]->writes_output())
            return Status::error(ErrorCode::usage, stages[k]->name(), "",
                                 "a check ends a chain: nothing can follow it");
    std::vector<std::string> inputs{stages.front()->input};
    for (const auto& s : stages)
        for (const std::string& p : s->extra_inputs())
            inputs.push_back(p);
    std::vector<std::string> outputs;
    for (const auto& s : stages) {
        if (s->output.empty()) continue;
        for (const std::string& in : inputs)
            if (s->output != "-" && in != "-" && !in.empty() && same_file(in, s->output))
                return Status::error(ErrorCode::output, s->name(), s->output,
                                     "refusing to overwrite an input file");
        for (const std::string& o : outputs)
            if (o == s->output && o != "-")
                return Status::error(ErrorCode::usage, s->name(), o,
                                     "two stages write the same output");
            else if (o == "-" && s->output == "-")
                return Status::error(ErrorCode::usage, s->name(), "-",
                                     "only one stage can write standard output");
        outputs.push_back(s->output);
    }
    return {};
}

Status execute_chain(std::vector<std::unique_ptr<Stage>>& stages, const std::string& hash,
                     std::vector<std::string>& summaries) {
    StageData d;
    d.hash = hash;
    if (Status s = stages.front()->load(d); !s) return s;
    for (auto& stage : stages) {
        const std::string step = std::string(stage->name()) + " " + stage->parameters();
        d.history = d.history.empty() ? step : d.history + " | " + step;
        if (Status s = stage->run(d); !s) return s;
        if (stage->output.empty()) continue;
        auto summary = stage->write(d);
        if (!summary) return summary.status();
        summaries.push_back(summary.value());
    }
    return {};
}

int run_chain(std::vector<std::unique_ptr<Stage>>& stages) {
    if (Status s = check_chain(stages); !s) return report(s);
    const bool to_stdout =
        std::any_of(stages.begin(), stages.end(), [](auto& s) { return s->output == "-"; });
    set_messages_to_stderr(to_stdout);  // nothing but image data on stdout then
    std::vector<std::string> summaries;
    // Every output carries the chain's hash, so a batch later sees it as up
    // to date, and a Ninja edge makes the same bytes as the batch.
    const Status s = execute_chain(stages, chain_hash(stages), summaries);
    const bool quiet = stages.back()->common.quiet;
    for (const std::string& line : summaries)
        inform(quiet, line);
    if (!s) return report(s);
    int verdict = 0;
    for (const auto& stage : stages)
        verdict = std::max(verdict, stage->verdict);
    return verdict;
}

std::string chain_hash(const std::vector<std::unique_ptr<Stage>>& stages) {
    std::string text = std::string("bumpkit ") + BUMPKIT_VERSION_STRING;
    for (const auto& s : stages) {
        text += '\n';
        text += s->name();
        text += ' ';
        text += s->parameters();
        for (const std::string& p : s->extra_inputs())
            text += " <" + p + ">";
    }
    std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        h ^= c;
        h *= 1099511628211ULL;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

std::string stored_hash(const ImageInfo& info) {
    if (const std::string h = info.attribute("bumpkit:hash"); !h.empty()) return h;
    const std::string desc = info.attribute("ImageDescription");
    const auto at = desc.rfind("[hash ");
    if (at == std::string::npos || desc.size() < at + 23) return {};
    return desc.substr(at + 6, 16);
}

}  // namespace bumpkit::cli
