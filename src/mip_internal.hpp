// Private: pieces the float32 MIP path (mip.cpp) and its float64 reference
// (mip_reference.cpp) share.
#pragma once

#include <vector>

#include "bumpkit/mip.hpp"

namespace bumpkit::detail {

/// Filter taps of every destination index, flattened: taps of index i are
/// taps[start[i] .. start[i + 1]).
struct MipTaps {
    std::vector<int> start;
    std::vector<MipTap> taps;
};
/// The taps of every output index along one axis (`edge`: that axis's mode).
MipTaps all_mip_taps(const MipOptions& o, EdgeMode edge, int src, int dst);

/// Sizes of the levels to make (validated options).
int levels_to_make(const MipOptions& o, int width, int height);

/// Makes the unit length of one input texel in place: +Z (and true) where
/// the length is zero or not finite.
bool make_unit(double& x, double& y, double& z) noexcept;

/// Makes `img` w x h x c, reallocating only when its shape differs (a chain
/// reused for the same size keeps its pages). True when it reallocated.
bool reshape(Image& img, int w, int h, int c);

/// Level 0 of a chain (float32): the unit input, lengths 1, rows on up to
/// `threads` threads. Returns the texels made +Z.
long first_level(ConstImageView in, int threads, MipLevel& level);

/// mean_length and min_length of a level from its length image (summed in
/// row order, so independent of threads).
void level_stats(MipLevel& level);

}  // namespace bumpkit::detail
