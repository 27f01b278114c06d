// Tier 1: synthetic height maps are deterministic, in range and tileable.
#include <gtest/gtest.h>

#include <cmath>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

namespace {
Image make(HeightPattern p, int w, int h, std::uint32_t seed = 1) {
    SynthOptions o;
    o.pattern = p;
    o.width = w;
    o.height = h;
    o.seed = seed;
    return synth_height(o);
}
}  // namespace

TEST(Synth, DeterministicAndInRange) {
    for (const auto& [pattern, name] : EnumNames<HeightPattern>::table) {
        const Image a = make(pattern, 64, 48), b = make(pattern, 64, 48);
        ASSERT_EQ(a.width(), 64);
        ASSERT_EQ(a.height(), 48);
        ASSERT_EQ(a.channels(), 1);
        for (std::size_t i = 0; i < a.sample_count(); ++i) {
            ASSERT_EQ(a.data()[i], b.data()[i]) << name;
            ASSERT_GE(a.data()[i], 0.0f) << name;
            ASSERT_LE(a.data()[i], 1.0f) << name;
        }
    }
}

TEST(Synth, SeedChangesRandomPatterns) {
    const Image a = make(HeightPattern::noise, 32, 32, 1),
                b = make(HeightPattern::noise, 32, 32, 2);
    int differ = 0;
    for (std::size_t i = 0; i < a.sample_count(); ++i)
        differ += a.data()[i] != b.data()[i];
    EXPECT_GT(differ, 500);
}

TEST(Synth, SmoothPatternsTile) {
    // The jump across the wrap seam is no larger than the largest jump inside.
    for (HeightPattern p : {HeightPattern::bumps, HeightPattern::noise}) {
        const Image img = make(p, 128, 96);
        float inner = 0.0f, seam = 0.0f;
        for (int y = 0; y < img.height(); ++y) {
            for (int x = 1; x < img.width(); ++x)
                inner = std::max(inner, std::abs(img.at(x, y, 0) - img.at(x - 1, y, 0)));
            seam = std::max(seam, std::abs(img.at(0, y, 0) - img.at(img.width() - 1, y, 0)));
        }
        EXPECT_LE(seam, inner * 1.01f) << to_string(p);
    }
}

TEST(Synth, EmptyForNonPositiveSize) {
    EXPECT_EQ(make(HeightPattern::flat, 0, 10).sample_count(), 0u);
    EXPECT_EQ(make(HeightPattern::flat, 10, -1).sample_count(), 0u);
}
