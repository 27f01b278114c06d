// The linear MIP chain of any image (mip.hpp): the filters of the normal
// chain, without normalization, for height maps and other scalar data.
#include <algorithm>
#include <cmath>
#include <vector>

#include "bumpkit/mip.hpp"
#include "parallel.hpp"

namespace bumpkit {
namespace {

// The taps of every destination index along one axis (its own edge mode).
std::vector<std::vector<MipTap>> axis_taps(const MipOptions& o, EdgeMode edge, int src, int dst) {
    std::vector<std::vector<MipTap>> taps(static_cast<std::size_t>(dst));
    for (int i = 0; i < dst; ++i)
        taps[static_cast<std::size_t>(i)] =
            mip_taps(o.filter, edge, src, dst, i, o.kaiser_width, o.kaiser_alpha);
    return taps;
}

// One level from the previous: rows first (into float64), then columns.
Image downsample(ConstImageView src, int dw, int dh, const MipOptions& o) {
    const int c = src.channels;
    const auto tx = axis_taps(o, o.edge.x, src.width, dw);
    const auto ty = axis_taps(o, o.edge.y, src.height, dh);
    // Horizontal pass of every source row: height x dw x c, in double.
    std::vector<double> rows(static_cast<std::size_t>(src.height) * static_cast<std::size_t>(dw) *
                             static_cast<std::size_t>(c));
    const auto row_at = [&](int y) {
        return rows.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(dw * c);
    };
    const int threads = resolve_threads(o.exec.threads);
    detail::parallel_rows(src.height, dw, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* s = src.row(y);
            double* d = row_at(y);
            for (int x = 0; x < dw; ++x)
                for (int k = 0; k < c; ++k) {
                    double sum = 0;
                    for (const MipTap& t : tx[static_cast<std::size_t>(x)])
                        sum += t.weight * static_cast<double>(s[t.index * c + k]);
                    d[x * c + k] = sum;
                }
        }
    });
    Image out = Image::uninitialized(dw, dh, c);
    detail::parallel_rows(dh, dw, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* d = out.view().row(y);
            for (int i = 0; i < dw * c; ++i) {
                double sum = 0;
                for (const MipTap& t : ty[static_cast<std::size_t>(y)])
                    sum += t.weight * row_at(t.index)[i];
                d[i] = static_cast<float>(sum);
            }
        }
    });
    return out;
}

}  // namespace

Status mip_chain_linear(ConstImageView image, const MipOptions& options, std::vector<Image>& out) {
    out.clear();
    if (image.width <= 0 || image.height <= 0 || image.channels <= 0)
        return Status::error(ErrorCode::input, "mip", "", "the image is empty");
    if (Status s = validate_mip_options(options, image.width, image.height); !s) return s;
    for (int y = 0; y < image.height; ++y)
        for (int i = 0; i < image.width * image.channels; ++i)
            if (!std::isfinite(image.row(y)[i]))
                return Status::error(ErrorCode::input, "mip", "",
                                     "the image has a non-finite sample");
    const int count =
        options.levels > 0 ? options.levels : mip_level_count(image.width, image.height);
    Image top = Image::uninitialized(image.width, image.height, image.channels);
    for (int y = 0; y < image.height; ++y)
        std::copy_n(image.row(y), image.width * image.channels, top.view().row(y));
    out.push_back(std::move(top));
    for (int k = 1; k < count; ++k) {
        const ConstImageView prev = out.back().view();
        out.push_back(downsample(prev, mip_level_size(image.width, k),
                                 mip_level_size(image.height, k), options));
    }
    return {};
}

}  // namespace bumpkit
