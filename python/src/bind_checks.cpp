// bumpkit Python bindings: validate and compare (cli/cmd_validate.cpp,
// cmd_compare.cpp), reports as dicts.
#include "common.hpp"

namespace bumpkit::py_bindings {

namespace {

/// y_confidence from which validate states its guess (as the CLI).

py::dict validate(py::handle samples, const std::optional<std::string>& expect_y, int threads,
                  const std::string& simd, bool copy) {
    const auto expect = optional_enum_arg<YConvention>("expect_y", expect_y);
    const Execution exec = exec_arg(threads, simd);
    const Samples in = samples_arg(samples, "samples", copy);
    Result<ValidateReport> v = Status{};
    {
        py::gil_scoped_release release;
        v = validate_normal_map(in.view, in.type, exec);
    }
    if (!v) raise_status(v.status());
    ValidateReport& r = v.value();
    // What fails --strict, as the CLI lists it.
    py::list failed;
    for (const std::string& f : strict_findings(r, expect))
        failed.append(f);
    const bool confident = r.y_confidence >= kYConfident;
    py::dict d;
    d["kind"] = name_of(r.kind);
    d["texels"] = r.texels;
    d["zero"] = r.zero;
    d["nonfinite"] = r.nonfinite;
    d["negative_z"] = r.negative_z;
    d["non_unit"] = r.non_unit;
    d["unit_tolerance"] = r.unit_tolerance;
    d["data_bits"] = r.data_bits;
    d["layout"] = name_of(r.layout);
    d["encoding"] = name_of(r.encoding);
    d["median_length"] = r.median_length;
    d["y_guess"] = confident ? py::object(py::str(name_of(r.y_guess))) : py::object(py::none());
    d["y_confidence"] = r.y_confidence;
    d["curl_up"] = r.curl_up;
    d["curl_down"] = r.curl_down;
    d["problems"] = r.problems();
    d["failed"] = failed;
    d["passed"] = py::len(failed) == 0;
    d["findings"] = image_array(std::move(r.findings));
    return d;
}

py::dict compare(py::handle a, py::handle b, const std::string& as, const std::string& y,
                 const std::optional<std::string>& b_y, bool reconstruct_z,
                 const std::string& encoding, std::optional<double> tolerance, int threads,
                 const std::string& simd, bool copy) {
    const CompareAs mode = enum_arg<CompareAs>("as_", as);
    const NormalDecodeOptions dec = decode_arg(y, encoding, reconstruct_z);
    NormalDecodeOptions dec_b = dec;
    dec_b.y = optional_enum_arg<YConvention>("b_y", b_y).value_or(dec.y);
    if (tolerance && !(*tolerance >= 0)) raise_usage("tolerance", "needs a number >= 0");
    const Execution exec = exec_arg(threads, simd);
    const Samples sa = samples_arg(a, "a", copy), sb = samples_arg(b, "b", copy);
    Result<CompareResult> r = Status{};
    {
        py::gil_scoped_release release;
        r = compare_images({sa.view, sa.type, dec}, {sb.view, sb.type, dec_b}, mode, exec);
    }
    if (!r) raise_status(r.status());
    CompareResult& res = r.value();
    py::dict d;
    d["as"] = name_of(res.as);
    if (res.as == CompareAs::normals) {
        d["texels"] = res.angular.texels;
        d["skipped"] = res.angular.skipped;
        d["max_deg"] = res.angular.max_deg;
        d["mean_deg"] = res.angular.mean_deg;
        d["rms_deg"] = res.angular.rms_deg;
        d["p99_deg"] = res.angular.p99_deg;
    } else {
        py::list channels;
        for (const ChannelError& c : res.channels) {
            py::dict ch;
            ch["max_levels"] = c.max_levels;
            ch["mean_levels"] = c.mean_levels;
            ch["rms_levels"] = c.rms_levels;
            channels.append(ch);
        }
        d["channels"] = channels;
        d["max_levels"] = res.max_levels;
    }
    const double worst = res.as == CompareAs::normals ? res.angular.max_deg : res.max_levels;
    d["passed"] = tolerance ? py::object(py::bool_(worst <= *tolerance)) : py::object(py::none());
    d["heatmap"] = image_array(std::move(res.heatmap));
    return d;
}

}  // namespace

void bind_checks(py::module_& m) {
    using namespace py::literals;
    m.def("validate", &validate, "samples"_a, py::kw_only(), "expect_y"_a = py::none(),
          "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(Checks a normal map (bumpkit validate): the report as a dict.

samples: the stored map (uint8/uint16 codes, float16/float32: the dtype is the
stored type). Keys: kind, texels, zero, nonfinite, negative_z, non_unit,
unit_tolerance, data_bits, layout, encoding, median_length, y_guess (None
when not confident), y_confidence, curl_up, curl_down, problems, failed (what
--strict fails on, with expect_y), passed, findings (H, W, 1 bit mask).)");
    m.def("compare", &compare, "a"_a, "b"_a, py::kw_only(), "as_"_a = "auto", "y"_a = "up",
          "b_y"_a = py::none(), "reconstruct_z"_a = false, "encoding"_a = "auto",
          "tolerance"_a = py::none(), "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(Compares two images (bumpkit compare): the report as a dict.

as_ (--as; `as` is a Python keyword): auto|normals|image.  Keys: as, then
texels, skipped, max_deg, mean_deg, rms_deg, p99_deg (normals) or channels
[{max_levels, mean_levels, rms_levels}], max_levels (image); passed (None
without tolerance); heatmap (H, W, 1 float32).)");
}

}  // namespace bumpkit::py_bindings
