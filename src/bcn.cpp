// BCn images: blocks gathered from 8-bit images, encoded in parallel rows of
// blocks, decoded, and the error measures (see include/bumpkit/bcn.hpp).
#include "bumpkit/bcn.hpp"

#include <algorithm>
#include <string>

#include "bcn_internal.hpp"
#include "parallel.hpp"

namespace bumpkit {
namespace {

using namespace detail::bcn;

// The 16 texels of block (bx, by), `n` channels from `first`, edge texels
// repeated past the image.
void gather(const ByteImageView& im, int bx, int by, int first, int n, std::uint8_t* out) {
    for (int j = 0; j < 4; ++j) {
        const int y = std::min(4 * by + j, im.height - 1);
        const std::uint8_t* row = im.data + static_cast<std::ptrdiff_t>(y) * im.row_stride;
        for (int i = 0; i < 4; ++i) {
            const int x = std::min(4 * bx + i, im.width - 1);
            const std::uint8_t* px = row + static_cast<std::ptrdiff_t>(x) * im.channels + first;
            for (int c = 0; c < n; ++c)
                out[(4 * j + i) * n + c] = px[c];
        }
    }
}

void encode_block(const ByteImageView& im, int bx, int by, const BcOptions& o, std::uint8_t* out) {
    switch (o.format) {
    case BcFormat::bc4: {
        std::uint8_t v[16];
        gather(im, bx, by, 0, 1, v);
        bc4_pack(bc4_search(v, o.quality), out);
        break;
    }
    case BcFormat::bc5:
    case BcFormat::bc3n: {
        std::uint8_t xy[32];
        gather(im, bx, by, 0, 2, xy);
        if (o.normal_aware) {
            normal_encode_block(xy, o.format, o.quality, out);
            break;
        }
        std::uint8_t vx[16], vy[16];
        for (int k = 0; k < 16; ++k) {
            vx[k] = xy[2 * k];
            vy[k] = xy[2 * k + 1];
        }
        bc4_pack(bc4_search(vx, o.quality), out);
        if (o.format == BcFormat::bc5)
            bc4_pack(bc4_search(vy, o.quality), out + 8);
        else
            green_pack(green_search(vy, o.quality), out + 8);
        break;
    }
    case BcFormat::bc1: {
        std::uint8_t rgb[48];
        gather(im, bx, by, 0, 3, rgb);
        bc1_encode_block(rgb, o.quality, out);
        break;
    }
    }
}

int blocks(int size) noexcept {
    return (size + 3) / 4;
}
std::size_t z(int v) noexcept {
    return static_cast<std::size_t>(v);
}

double bc4_error(const std::uint8_t v[16], const std::uint8_t block[8]) {
    double p[8];
    bc4_palette(block, p);
    std::uint64_t bits = 0;
    for (int i = 0; i < 6; ++i)
        bits |= static_cast<std::uint64_t>(block[2 + i]) << (8 * i);
    double e = 0;
    for (int k = 0; k < 16; ++k) {
        const double d = v[k] - p[(bits >> (3 * k)) & 7];
        e += d * d;
    }
    return e;
}

double green_error(const std::uint8_t v[16], const std::uint8_t block[8]) {
    double p[4][3];
    color_palette(block, true, p);
    const std::uint32_t bits =
        static_cast<std::uint32_t>(block[4]) | (static_cast<std::uint32_t>(block[5]) << 8) |
        (static_cast<std::uint32_t>(block[6]) << 16) | (static_cast<std::uint32_t>(block[7]) << 24);
    double e = 0;
    for (int k = 0; k < 16; ++k) {
        const double d = v[k] - p[(bits >> (2 * k)) & 3][1];
        e += d * d;
    }
    return e;
}

}  // namespace

int bc_block_bytes(BcFormat format) noexcept {
    return format == BcFormat::bc1 || format == BcFormat::bc4 ? 8 : 16;
}

int bc_channels(BcFormat format) noexcept {
    switch (format) {
    case BcFormat::bc4: return 1;
    case BcFormat::bc1: return 3;
    default: return 2;
    }
}

std::size_t bc_encoded_size(BcFormat format, int width, int height) noexcept {
    if (width <= 0 || height <= 0) return 0;
    return static_cast<std::size_t>(blocks(width)) * static_cast<std::size_t>(blocks(height)) *
           static_cast<std::size_t>(bc_block_bytes(format));
}

Status bc_encode(ByteImageView image, const BcOptions& options, std::vector<std::uint8_t>& out) {
    if (image.data == nullptr || image.width <= 0 || image.height <= 0)
        return Status::error(ErrorCode::usage, "encode", "", "empty image");
    const int need = bc_channels(options.format);
    if (image.channels < need)
        return Status::error(ErrorCode::usage, "encode", "",
                             std::string(to_string(options.format)) + " needs " +
                                 std::to_string(need) + " channels, the image has " +
                                 std::to_string(image.channels));
    const int bw = blocks(image.width), bh = blocks(image.height);
    const int bytes = bc_block_bytes(options.format);
    out.resize(bc_encoded_size(options.format, image.width, image.height));
    std::uint8_t* dst = out.data();
    if (options.format != BcFormat::bc1 && !options.normal_aware &&
        options.quality != BcQuality::best) {
        const RowJob job{image, options.format, options.quality, dst};
        detail::parallel_rows(bh, bw * 16, resolve_threads(options.exec.threads),
                              [&](int y0, int y1) { encode_rows(job, y0, y1, options.exec.simd); });
        return {};
    }
    detail::parallel_rows(bh, bw * 16, resolve_threads(options.exec.threads), [&](int y0, int y1) {
        for (int by = y0; by < y1; ++by)
            for (int bx = 0; bx < bw; ++bx)
                encode_block(image, bx, by, options, dst + (z(by) * z(bw) + z(bx)) * z(bytes));
    });
    return {};
}

Status bc_decode(BcFormat format, const std::uint8_t* data, std::size_t size, int width, int height,
                 std::vector<std::uint8_t>& out) {
    if (width <= 0 || height <= 0 || size != bc_encoded_size(format, width, height))
        return Status::error(ErrorCode::input, "decode", "",
                             "block data of " + std::to_string(size) + " bytes for a " +
                                 std::to_string(width) + "x" + std::to_string(height) + " " +
                                 std::string(to_string(format)) + " image");
    const int n = bc_channels(format), bw = blocks(width), bh = blocks(height);
    const int bytes = bc_block_bytes(format);
    out.assign(z(width) * z(height) * z(n), 0);
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx) {
            const std::uint8_t* b = data + (z(by) * z(bw) + z(bx)) * z(bytes);
            std::uint8_t t[16 * 3];
            switch (format) {
            case BcFormat::bc4: bc4_decode_block(b, t, 1); break;
            case BcFormat::bc5:
                bc4_decode_block(b, t, 2);
                bc4_decode_block(b + 8, t + 1, 2);
                break;
            case BcFormat::bc3n: {
                std::uint8_t rgb[48];
                bc4_decode_block(b, t, 2);
                color_decode_block(b + 8, true, rgb, 3);
                for (int k = 0; k < 16; ++k)
                    t[2 * k + 1] = rgb[3 * k + 1];
                break;
            }
            case BcFormat::bc1: color_decode_block(b, false, t, 3); break;
            }
            for (int j = 0; j < 4; ++j) {
                const int y = 4 * by + j;
                if (y >= height) break;
                for (int i = 0; i < 4; ++i) {
                    const int x = 4 * bx + i;
                    if (x >= width) break;
                    for (int c = 0; c < n; ++c)
                        out[(z(y) * z(width) + z(x)) * z(n) + z(c)] = t[(4 * j + i) * n + c];
                }
            }
        }
    return {};
}

double bc_block_error(BcFormat format, const std::uint8_t* texels, const std::uint8_t* block) {
    switch (format) {
    case BcFormat::bc4: return bc4_error(texels, block);
    case BcFormat::bc1: return bc1_block_error(texels, block);
    default: {
        std::uint8_t vx[16], vy[16];
        for (int k = 0; k < 16; ++k) {
            vx[k] = texels[2 * k];
            vy[k] = texels[2 * k + 1];
        }
        return bc4_error(vx, block) +
               (format == BcFormat::bc5 ? bc4_error(vy, block + 8) : green_error(vy, block + 8));
    }
    }
}

double bc4_optimal_error(const std::uint8_t texels[16], std::uint8_t block[8]) {
    bc4_pack(bc4_optimum(texels), block);
    return bc4_error(texels, block);
}

double bc4_channel_error(ByteImageView image, int channel, BcQuality quality, bool optimal,
                         const Execution& exec) {
    if (image.data == nullptr || channel < 0 || channel >= image.channels) return 0;
    const int bw = blocks(image.width), bh = blocks(image.height);
    std::vector<double> rows(static_cast<std::size_t>(bh), 0.0);
    detail::parallel_rows(bh, bw * 16, resolve_threads(exec.threads), [&](int y0, int y1) {
        for (int by = y0; by < y1; ++by) {
            double sum = 0;
            for (int bx = 0; bx < bw; ++bx) {
                std::uint8_t v[16], block[8];
                gather(image, bx, by, channel, 1, v);
                if (optimal)
                    sum += bc4_optimal_error(v, block);
                else {
                    bc4_pack(bc4_search(v, quality), block);
                    sum += bc4_error(v, block);
                }
            }
            rows[static_cast<std::size_t>(by)] = sum;
        }
    });
    double total = 0;
    for (const double r : rows)
        total += r;
    return total;
}

}  // namespace bumpkit
