// ASTC normal-map encoding and decoding through libastcenc (see
// include/bumpkit/astc.hpp). astcenc is C++ without exceptions across its
// API; every failure comes back as an astcenc_error and becomes a Status.
#include "bumpkit/astc.hpp"

#include <Imath/half.h>
#include <astcenc.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <string>
#include <thread>

namespace bumpkit {
namespace {

std::size_t z(int v) noexcept {
    return static_cast<std::size_t>(std::max(v, 0));
}

struct ContextFree {
    void operator()(astcenc_context* c) const noexcept { astcenc_context_free(c); }
};
using Context = std::unique_ptr<astcenc_context, ContextFree>;

float preset(BcQuality q) noexcept {
    switch (q) {
    case BcQuality::fast: return ASTCENC_PRE_FAST;
    case BcQuality::best: return ASTCENC_PRE_THOROUGH;
    default: return ASTCENC_PRE_MEDIUM;
    }
}

Status astc_error(ErrorCode code, const char* step, astcenc_error e) {
    return Status::error(code, "astc", "",
                         std::string("astcenc ") + step + ": " + astcenc_get_error_string(e));
}

Status make_context(AstcBlock block, float quality, unsigned flags, unsigned threads,
                    Context& out) {
    const auto d = static_cast<unsigned>(astc_block_dim(block));
    astcenc_config config{};
    if (const astcenc_error e =
            astcenc_config_init(ASTCENC_PRF_LDR, d, d, 1, quality, flags, &config);
        e != ASTCENC_SUCCESS)
        return astc_error(ErrorCode::internal, "configuration", e);
    astcenc_context* c = nullptr;
    if (const astcenc_error e = astcenc_context_alloc(&config, threads, &c); e != ASTCENC_SUCCESS)
        return astc_error(ErrorCode::internal, "context", e);
    out.reset(c);
    return {};
}

// Runs fn(thread_index) on `threads` threads (the caller's is index 0) and
// returns the first error. A thread that cannot start leaves its share to
// the others: astcenc hands out blocks to whichever threads call in.
template <class Fn>
astcenc_error run_threads(unsigned threads, Fn fn) {
    std::vector<astcenc_error> result(threads, ASTCENC_SUCCESS);
    {
        std::vector<std::jthread> pool;
        try {
            pool.reserve(threads - 1);
            for (unsigned i = 1; i < threads; ++i)
                pool.emplace_back([&result, &fn, i] { result[i] = fn(i); });
        } catch (const std::exception&) {
            // (no thread: the ones that started and this one do the work)
        }
        result[0] = fn(0);
    }
    for (const astcenc_error e : result)
        if (e != ASTCENC_SUCCESS) return e;
    return ASTCENC_SUCCESS;
}

unsigned thread_count(const Execution& exec, std::size_t blocks) noexcept {
    const auto t = static_cast<std::size_t>(resolve_threads(exec.threads));
    // A thread per 128 blocks at most: below that (small MIP levels) a
    // thread costs more than it saves; the result is the same either way.
    return static_cast<unsigned>(std::clamp<std::size_t>(blocks / 128, 1, t));
}

}  // namespace

int astc_block_dim(AstcBlock block) noexcept {
    switch (block) {
    case AstcBlock::b5x5: return 5;
    case AstcBlock::b6x6: return 6;
    default: return 4;
    }
}

std::size_t astc_encoded_size(AstcBlock block, int width, int height) noexcept {
    const int d = astc_block_dim(block);
    return z((width + d - 1) / d) * z((height + d - 1) / d) * 16;
}

Status astc_encode_normals(ConstImageView v, const AstcOptions& o, std::vector<std::uint8_t>& out) {
    if (v.empty()) return Status::error(ErrorCode::usage, "astc", "", "no image to compress");
    if (v.channels < 2)
        return Status::error(ErrorCode::usage, "astc", "",
                             "a normal map needs X and Y (at least two channels)");
    // RGBA half texels: R = X, G = Y (the swizzle below moves them).
    std::vector<Imath::half> texels(z(v.width) * z(v.height) * 4);
    for (int y = 0; y < v.height; ++y) {
        const float* row = v.row(y);
        for (int x = 0; x < v.width; ++x) {
            Imath::half* t = texels.data() + (z(y) * z(v.width) + z(x)) * 4;
            for (int c = 0; c < 2; ++c) {
                const float s = row[static_cast<std::ptrdiff_t>(x) * v.channels + c];
                t[c] = Imath::half(std::isfinite(s) ? std::clamp(s, 0.0f, 1.0f) : 0.5f);
            }
            t[2] = Imath::half(0.0f);
            t[3] = Imath::half(1.0f);
        }
    }
    const std::size_t size = astc_encoded_size(o.block, v.width, v.height);
    const unsigned threads = thread_count(o.exec, size / 16);
    Context ctx;
    if (Status s = make_context(o.block, preset(o.quality), ASTCENC_FLG_MAP_NORMAL, threads, ctx);
        !s)
        return s;
    void* slice = texels.data();
    astcenc_image image{static_cast<unsigned>(v.width), static_cast<unsigned>(v.height), 1,
                        ASTCENC_TYPE_F16, &slice};
    // X into luminance, Y into alpha: astcenc's documented normal layout.
    const astcenc_swizzle swizzle{ASTCENC_SWZ_R, ASTCENC_SWZ_R, ASTCENC_SWZ_R, ASTCENC_SWZ_G};
    out.assign(size, 0);
    const astcenc_error e = run_threads(threads, [&](unsigned i) {
        return astcenc_compress_image(ctx.get(), &image, &swizzle, out.data(), out.size(), i);
    });
    if (e != ASTCENC_SUCCESS) {
        out.clear();
        return astc_error(ErrorCode::internal, "compression", e);
    }
    return {};
}

Status astc_decode_normals(AstcBlock block, const std::uint8_t* data, std::size_t size, int width,
                           int height, Image& out, bool rebuild_z, const Execution& exec) {
    if (width <= 0 || height <= 0)
        return Status::error(ErrorCode::input, "read", "", "ASTC image of no texels");
    const std::size_t expected = astc_encoded_size(block, width, height);
    if (data == nullptr || size != expected)
        return Status::error(
            ErrorCode::input, "read", "",
            "ASTC data of " + std::to_string(size) + " bytes, not " + std::to_string(expected));
    const unsigned threads = thread_count(exec, size / 16);
    Context ctx;
    if (Status s = make_context(block, ASTCENC_PRE_FAST, ASTCENC_FLG_DECOMPRESS_ONLY, threads, ctx);
        !s)
        return s;
    std::vector<float> texels(z(width) * z(height) * 4);
    void* slice = texels.data();
    astcenc_image image{static_cast<unsigned>(width), static_cast<unsigned>(height), 1,
                        ASTCENC_TYPE_F32, &slice};
    // Back from luminance (R) and alpha (A).
    const astcenc_swizzle swizzle{ASTCENC_SWZ_R, ASTCENC_SWZ_A, ASTCENC_SWZ_0, ASTCENC_SWZ_1};
    const astcenc_error e = run_threads(threads, [&](unsigned i) {
        return astcenc_decompress_image(ctx.get(), data, size, &image, &swizzle, i);
    });
    if (e != ASTCENC_SUCCESS) return astc_error(ErrorCode::input, "decompression", e);
    const std::size_t n = rebuild_z ? 3 : 2;
    out = Image(width, height, static_cast<int>(n));
    float* o = out.data();
    for (std::size_t i = 0; i < z(width) * z(height); ++i) {
        const float sx = texels[4 * i], sy = texels[4 * i + 1];
        // Invalid blocks decode to NaN (astcenc's error colour in float).
        if (!std::isfinite(sx) || !std::isfinite(sy))
            return Status::error(ErrorCode::input, "read", "",
                                 "invalid ASTC block at texel (" + std::to_string(i % z(width)) +
                                     ", " + std::to_string(i / z(width)) + ")");
        o[n * i] = std::clamp(sx, 0.0f, 1.0f);
        o[n * i + 1] = std::clamp(sy, 0.0f, 1.0f);
        if (rebuild_z) {
            const double x = 2.0 * double{o[n * i]} - 1.0, y = 2.0 * double{o[n * i + 1]} - 1.0;
            const double nz = std::sqrt(std::max(0.0, 1.0 - x * x - y * y));
            o[n * i + 2] = static_cast<float>((nz + 1.0) / 2.0);
        }
    }
    return {};
}

}  // namespace bumpkit
