// Private: block-level pieces of the BCn encoders (bcn_bc4.cpp: the
// one-channel blocks, bc4 and BC3's green; bcn_bc1.cpp: RGB colour blocks;
// bcn_normal.cpp: the normal-aware two-channel search; bcn.cpp: images).
#pragma once

#include <cstdint>
#include <vector>

#include "bumpkit/bcn.hpp"

namespace bumpkit::detail::bcn {

/// The 6-bit green field of a 565 colour expanded to 8 bits.
inline int expand6(int c) noexcept {
    return (c << 2) | (c >> 4);
}
inline int expand5(int c) noexcept {
    return (c << 3) | (c >> 2);
}

/// One channel's endpoints and per-texel palette positions, before packing.
/// Position t in 0..steps is the weight t / steps of endpoint b (a at t = 0);
/// in bc4's six-value mode t = 6 is the value 0 and t = 7 the value 255.
struct Channel {
    int a = 0, b = 0;  ///< endpoint codes (8-bit for bc4, 6-bit green for bc3n)
    bool six = false;  ///< bc4 only: the 6-value mode (0 and 255 added)
    std::uint8_t t[16] = {};
    std::uint32_t err = 0xffffffffu;  ///< scaled squared error (see below)
};

// --- bc4 (bcn_bc4.cpp) ---
/// bc4 errors are in units of (1/35)^2 of an 8-bit step squared.
inline constexpr double kBc4Scale = 35.0;
/// Encodes 16 values; the chosen endpoints and positions are returned too.
Channel bc4_search(const std::uint8_t v[16], BcQuality quality);
/// The exhaustive optimum over both modes.
Channel bc4_optimum(const std::uint8_t v[16]);
/// Scaled error of endpoints (a, b) in a mode with the best positions.
std::uint32_t bc4_eval(const std::uint8_t v[16], int a, int b, bool six);
/// Positions nearest to each value for endpoints (a, b) in a mode.
void bc4_positions(const std::uint8_t v[16], Channel& c);
void bc4_pack(const Channel& c, std::uint8_t out[8]);
/// The exact decoded values of a bc4 block (float64) and the 8-bit decode
/// as OpenImageIO's DDS reader does it: ((7 - i) r0 + i r1 + 1) / 7 (and
/// / 5), truncated.
void bc4_palette(const std::uint8_t block[8], double palette[8]);
void bc4_decode_block(const std::uint8_t block[8], std::uint8_t out[16], int stride);
/// Candidate endpoint pairs near the best (for the normal-aware search).
void bc4_candidates(const std::uint8_t v[16], BcQuality quality, std::vector<Channel>& out,
                    int count);

// --- the fast and default searches, and rows of blocks (bcn_search.cpp) ---
/// bc4_search and green_search for BcQuality::fast and normal.
Channel bc4_search_quick(const std::uint8_t v[16], BcQuality quality);
Channel green_search_quick(const std::uint8_t v[16], BcQuality quality);
/// One image's bc4, bc5 or bc3n encoding (per-channel, fast or normal).
struct RowJob {
    ByteImageView image;
    BcFormat format = BcFormat::bc5;
    BcQuality quality = BcQuality::normal;
    std::uint8_t* out = nullptr;  ///< bc_encoded_size bytes
};
/// Encodes the rows of blocks [by0, by1) of `job`: AVX2 or baseline build
/// (identical bytes) by `simd`.
void encode_rows(const RowJob& job, int by0, int by1, SimdMode simd);

// --- BC3's green colour block (bcn_bc4.cpp, same search on 6-bit codes) ---
/// Green errors are in units of (1/3)^2.
inline constexpr double kGreenScale = 3.0;
Channel green_search(const std::uint8_t v[16], BcQuality quality);
Channel green_optimum(const std::uint8_t v[16]);
void green_positions(const std::uint8_t v[16], Channel& c);
void green_pack(const Channel& c, std::uint8_t out[8]);
void green_candidates(const std::uint8_t v[16], BcQuality quality, std::vector<Channel>& out,
                      int count);

// --- colour blocks (bcn_bc1.cpp) ---
/// Encodes 16 RGB texels (48 bytes) as a BC1 block.
void bc1_encode_block(const std::uint8_t rgb[48], BcQuality quality, std::uint8_t out[8]);
/// The exact palette (float64, 4 colours x RGB) of a colour block;
/// `four_always` for BC3's colour block.
void color_palette(const std::uint8_t block[8], bool four_always, double palette[4][3]);
/// 8-bit decode of a colour block into RGB texels (3 channels at `stride`),
/// as OpenImageIO's DDS reader: 565 fields to the nearest 8-bit value of
/// c / 31 and c / 63, thirds rounded, halves truncated.
void color_decode_block(const std::uint8_t block[8], bool four_always, std::uint8_t* out,
                        int stride);
/// Squared error of a colour block against 16 RGB texels (float64).
double bc1_block_error(const std::uint8_t rgb[48], const std::uint8_t block[8]);

// --- normal-aware (bcn_normal.cpp) ---
/// 16 texels of X, Y (interleaved pairs) into a bc5 block (16 bytes) or a
/// bc3n block, minimising the rebuilt normal's angular error.
void normal_encode_block(const std::uint8_t xy[32], BcFormat format, BcQuality quality,
                         std::uint8_t out[16]);

}  // namespace bumpkit::detail::bcn
