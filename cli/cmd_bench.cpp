// bumpkit bench [IN] [--corpus]: the speed/accuracy trade of every shading
// method, table size, lookup and angle bit depth, on this machine.
#include <fstream>
#include <sstream>
#include <thread>

#include "scene_options.hpp"

namespace bumpkit::cli {
namespace {

struct BenchArgs {
    std::string input;
    bool corpus = false, extremes = false, all_rows = false;
    std::vector<std::string> corpus_maps;
    std::string corpus_dir;
    std::vector<std::string> scenes, methods, interps, bits;
    std::vector<int> lut_sizes;
    std::vector<double> shininess;
    int size = 512;
    int repetitions = 5;
    std::string json, csv, plot, save;
    SceneArgs scene;
    NormalDecodeOptions decode;
    CommonOptions common;
};

std::string machine_description(const Execution& exec) {
    std::string model = "unknown CPU";
    std::ifstream cpu("/proc/cpuinfo");
    for (std::string line; std::getline(cpu, line);)
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    return std::to_string(std::thread::hardware_concurrency()) + " hardware threads (" + model +
           "), " + std::to_string(resolve_threads(exec.threads)) + " used, " + BUMPKIT_BUILD_TYPE +
           " build, " + simd_path_name(exec.simd) + " code path";
}

template <class E>
Status parse_list(const std::vector<std::string>& names, const char* option, std::vector<E>& out) {
    if (names.empty()) return {};
    out.clear();
    for (const std::string& n : names) {
        const auto v = parse_enum<E>(n);
        if (!v)
            return Status::error(ErrorCode::usage, option, "",
                                 "'" + n + "' is not one of " + enum_choices<E>());
        out.push_back(*v);
    }
    return {};
}

Status build_options(BenchArgs& a, BenchOptions& o, std::vector<BenchScene>& scenes) {
    if (Status s = parse_list(a.methods, "--methods", o.methods); !s) return s;
    for (ShadeMethod m : o.methods)
        if (m == ShadeMethod::automatic || m == ShadeMethod::reference)
            return Status::error(
                ErrorCode::usage, "--methods", "",
                "sweeps tbn, polar and polar-lut (the reference is always the yardstick)");
    if (Status s = parse_list(a.interps, "--interps", o.interps); !s) return s;
    if (Status s = parse_list(a.bits, "--bits", o.bits); !s) return s;
    if (!a.lut_sizes.empty()) o.lut_sizes = a.lut_sizes;
    for (int k : o.lut_sizes)
        if (k < 256 || k > 65536 || (k & (k - 1)) != 0)
            return Status::error(ErrorCode::usage, "--lut-sizes", "",
                                 std::to_string(k) + " is not a power of two in [256, 65536]");
    o.shininess = a.shininess;
    o.repetitions = a.repetitions;
    o.exec = a.common.exec;
    if (bench_configs(o).empty())
        return Status::error(ErrorCode::usage, "bench", "", "the sweep is empty");
    if (a.corpus) {
        const auto all = bench_scenes();
        if (a.scenes.empty()) {
            scenes = all;
        } else {
            for (const std::string& name : a.scenes) {
                auto it = std::find_if(all.begin(), all.end(),
                                       [&](const BenchScene& b) { return b.name == name; });
                if (it == all.end())
                    return Status::error(
                        ErrorCode::usage, "--scenes", "",
                        "'" + name +
                            "' is not one of plane-dir|plane-point|sphere-dir|sphere-point");
                scenes.push_back(*it);
            }
        }
    } else {
        if (Status s = build_scene(a.scene); !s) return s;
        scenes = {BenchScene{"custom", a.scene.scene}};
    }
    return {};
}

// The maps: IN, or the corpus (synthetic plus --corpus-dir / --corpus-map files).
Result<std::vector<BenchMap>> load_maps(const BenchArgs& a) {
    if (!a.corpus) {
        auto normals = read_image(a.input, a.common.read);
        if (!normals) return normals.status();
        BenchMap m;
        m.name = a.input;
        if (!normals.value().info.attribute(kPolarVersionKey).empty()) {
            auto p = polar_from_stored(normals.value().pixels, normals.value().info.type,
                                       normals.value().info.attributes,
                                       normals.value().info.channel_names);
            if (!p) return Status::error(p.status().code(), "bench", a.input, p.status().cause());
            if (Status s = polar_to_normals(p.value(), a.common.exec, m.normals); !s) return s;
        } else if (Status s = decode_normals(normals.value().pixels.view(),
                                             normals.value().info.type, a.decode, m.normals);
                   !s) {
            return Status::error(s.code(), "bench", a.input, s.cause());
        }
        return std::vector<BenchMap>{std::move(m)};
    }
    std::vector<std::string> files = a.corpus_maps;
    if (!a.corpus_dir.empty()) {
        std::error_code ec;
        if (!std::filesystem::is_directory(a.corpus_dir, ec))
            return Status::error(ErrorCode::input, "--corpus-dir", a.corpus_dir, "no such folder");
        std::vector<std::string> found;
        for (const auto& e : std::filesystem::directory_iterator(a.corpus_dir, ec)) {
            const std::string name = e.path().filename().string();
            if (e.is_regular_file() && name.find("_nm.") != std::string::npos)
                found.push_back(e.path().string());
        }
        std::sort(found.begin(),
                  found.end());  // a fixed order: results do not depend on the file system
        files.insert(files.end(), found.begin(), found.end());
    }
    // The CLI reads the files; the library gets decoded maps.
    std::vector<BenchMap> real;
    for (const std::string& path : files) {
        auto img = read_image(path, a.common.read);
        if (!img) return img.status();
        BenchMap m;
        m.name = std::filesystem::path(path).stem().string();
        if (Status st =
                decode_normals(img.value().pixels.view(), img.value().info.type, {}, m.normals);
            !st)
            return Status::error(st.code(), "bench", path, st.cause());
        real.push_back(std::move(m));
    }
    Status status;
    auto maps = bench_corpus(a.size, std::move(real), &status);
    if (!status) return status;
    return maps;
}

int run_bench_cmd(BenchArgs& a) {
    if (a.extremes) {
        const auto results = run_extremes(a.common.exec);
        std::cout << "Stability at the extremes (adversarial corpus: poles, horizon, Nz < 0, "
                     "lengths 0 / 0.5 / 2, "
                     "NaN, Inf, seam and table-cell neighbours, 8-bit normals; grazing, "
                     "below-horizon and L = -V "
                     "lights; n = 1, 64, 1000, 10000; plane and sphere)\n\n"
                  << extremes_table(results);
        for (const auto& r : results)
            if (r.nonfinite)
                return report(Status::error(ErrorCode::internal, "bench --extremes", "",
                                            r.method + " produced NaN/Inf"));
        return 0;
    }
    if (!a.corpus && a.input.empty())
        return report(Status::error(ErrorCode::usage, "bench", "", "give a map (IN) or --corpus"));
    for (const std::string* f : {&a.json, &a.csv, &a.plot, &a.save})
        if (Status s = check_report_path(*f, "", {a.input}); !s) return report(s);
    if (!a.plot.empty() && a.plot.size() >= 4 && a.plot.substr(a.plot.size() - 4) != ".svg")
        return report(
            Status::error(ErrorCode::usage, "--plot", a.plot, "plots are written as .svg"));
    BenchOptions o;
    std::vector<BenchScene> scenes;
    if (Status s = build_options(a, o, scenes); !s) return report(s);
    auto maps = load_maps(a);
    if (!maps) return report(maps.status());
    auto results = run_bench(maps.value(), scenes, o);
    if (!results) return report(results.status());
    const std::string machine = machine_description(a.common.exec);
    // A report on standard output ('-') leaves it to the report alone.
    const bool report_on_stdout = a.json == "-" || a.csv == "-" || a.plot == "-" || a.save == "-";
    (report_on_stdout ? std::cerr : std::cout)
        << "bumpkit bench: " << maps.value().size() << " maps x " << scenes.size() << " scenes x "
        << bench_configs(o).size() << " configurations, " << o.repetitions
        << " repetitions (interleaved), " << machine << "\n"
        << "errors against the float64 reference in levels of linear output; speed against "
           "tbn in the "
           "same run; * = Pareto front (no configuration both faster and more accurate)\n\n"
        << bench_table(results.value(), !a.all_rows);
    const std::pair<const std::string*, std::string> outputs[] = {
        {&a.json, a.json.empty() ? "" : bench_json(results.value(), machine)},
        {&a.csv, a.csv.empty() ? "" : bench_csv(results.value())},
        {&a.plot, a.plot.empty() ? "" : bench_svg(results.value())},
        {&a.save, a.save.empty() ? "" : bench_auto_table(results.value())}};
    for (const auto& [path, text] : outputs)
        if (!path->empty())
            if (Status s = write_report(*path, text, "", {a.input}); !s) return report(s);
    return 0;
}

}  // namespace

void add_bench(Registry& r) {
    auto a = std::make_shared<BenchArgs>();
    CLI::App* sub = r.app.add_subcommand(
        "bench", "Measure speed vs accuracy of every shading method on this machine");
    sub->footer("bench runs alone: it is no stage of a chain or a batch.");
    sub->add_option("input", a->input, "Normal map or polar map to measure (or use --corpus)");
    sub->add_flag("--corpus", a->corpus,
                  "Built-in corpus: flat, bumps, noise, steep (synthetic) plus --corpus-dir maps");
    sub->add_option("--corpus-dir", a->corpus_dir,
                    "Folder whose *_nm.* normal maps join the corpus");
    sub->add_option("--corpus-map", a->corpus_maps,
                    "A normal map to add to the corpus (repeatable)");
    sub->add_option("--corpus-size", a->size, "Size of the synthetic corpus maps")
        ->check(Range(16, 4096))
        ->capture_default_str();
    sub->add_option("--scenes", a->scenes,
                    "With --corpus: plane-dir, plane-point, sphere-dir, sphere-point (default all)")
        ->delimiter(',');
    sub->add_option("--methods", a->methods,
                    "Methods to sweep: tbn, polar, polar-lut (default all)")
        ->delimiter(',');
    sub->add_option("--lut-sizes", a->lut_sizes,
                    "Table sizes for polar-lut (default 256,1024,4096,16384,65536)")
        ->delimiter(',');
    sub->add_option("--interps", a->interps, "Table lookups: nearest, linear (default both)")
        ->delimiter(',');
    sub->add_option("--bits", a->bits,
                    "Polar map angle bits: 8, 10, 12, 16, float (default 8,12,16,float)")
        ->delimiter(',');
    sub->add_option("--sweep-shininess", a->shininess,
                    "Measure every scene at each of these specular exponents (default: the "
                    "scene's own, 64 for the corpus; the auto table uses 1,64,1000,10000)")
        ->check(Range(1.0, 100000.0))
        ->delimiter(',');
    sub->add_option("--repetitions", a->repetitions, "Timed repetitions per configuration")
        ->check(Range(1, 1000))
        ->capture_default_str();
    sub->add_flag("--all-rows", a->all_rows, "Also print the per-map rows");
    sub->add_option("--json", a->json, "Write every row as JSON");
    sub->add_option("--csv", a->csv, "Write every row as CSV");
    sub->add_option("--plot", a->plot,
                    "Write error (log) against time per pixel, front drawn (.svg)");
    sub->add_option("--save", a->save,
                    "Write the auto table shade --auto-table reads (version 2: one row per "
                    "scene, shininess and configuration)");
    sub->add_flag("--extremes", a->extremes,
                  "Run the adversarial corpus and print the worst case per method");
    add_scene_options(sub, a->scene);
    add_enum(sub, "--y", a->decode.y, "Green convention of a normal-map input");
    add_enum(sub, "--encoding", a->decode.encoding,
             "Float input: components signed or stored 0..1 (auto: from the values)");
    sub->add_flag("--reconstruct-z", a->decode.reconstruct_z,
                  "Rebuild Z from X and Y even for a 3-channel map");
    add_common_options(sub, a->common);
    sub->callback([a, &r] { r.action = [a] { return run_bench_cmd(*a); }; });
}

}  // namespace bumpkit::cli
