// Tier 1: bumpkit::compare_images against analytic answers.
#include <gtest/gtest.h>

#include <cmath>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A signed float normal map (3 channels) of w x h texels, every texel `n`.
Image constant_normals(int w, int h, double x, double y, double z) {
    Image img(w, h, 3);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            float* p = img.view().row(j) + 3 * i;
            p[0] = static_cast<float>(x);
            p[1] = static_cast<float>(y);
            p[2] = static_cast<float>(z);
        }
    return img;
}

CompareInput as_float(const Image& img) {
    return {img.view(), PixelType::f32, {}};
}

}  // namespace

TEST(Compare, AngleBetweenTiltedNormalsIsExact) {
    for (const double deg : {0.001, 0.5, 10.0, 89.0, 135.0, 179.9}) {
        const double t = deg * kPi / 180.0;
        const Image a = constant_normals(4, 3, 0, 0, 1);
        // Not unit length on purpose: the angle does not depend on length.
        const Image b = constant_normals(4, 3, 2 * std::sin(t), 0, 2 * std::cos(t));
        auto r = compare_images(as_float(a), as_float(b), CompareAs::normals);
        ASSERT_TRUE(r.ok()) << r.status().message();
        const double tol = 1e-4 + deg * 1e-6;  // float inputs
        EXPECT_NEAR(r.value().angular.max_deg, deg, tol);
        EXPECT_NEAR(r.value().angular.mean_deg, deg, tol);
        EXPECT_NEAR(r.value().angular.rms_deg, deg, tol);
        EXPECT_NEAR(r.value().angular.p99_deg, deg, tol);
        EXPECT_EQ(r.value().angular.texels, 12);
        EXPECT_NEAR(r.value().heatmap.view().row(2)[3], deg, tol);
    }
}

TEST(Compare, ZeroAndNonFiniteTexelsAreSkippedAndFlagged) {
    Image a = constant_normals(2, 1, 0, 0, 1), b = constant_normals(2, 1, 0, 0, 1);
    b.view().row(0)[0] = std::nanf("");
    auto r = compare_images(as_float(a), as_float(b), CompareAs::normals);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().angular.skipped, 1);
    EXPECT_EQ(r.value().angular.texels, 1);
    EXPECT_EQ(r.value().heatmap.view().row(0)[0], 180.0f);  // only one side is bad
    EXPECT_EQ(r.value().heatmap.view().row(0)[1], 0.0f);
}

TEST(Compare, ImageErrorIsInEightBitLevels) {
    Image a(3, 2, 2, 0.5f), b(3, 2, 2, 0.5f);
    b.view().row(1)[2 * 2 + 1] = 0.5f + 3.0f / 255.0f;  // channel 1 of texel (2, 1)
    auto r = compare_images(as_float(a), as_float(b), CompareAs::image);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r.value().channels.size(), 2u);
    EXPECT_NEAR(r.value().channels[1].max_levels, 3.0, 1e-4);
    EXPECT_NEAR(r.value().channels[1].mean_levels, 0.5, 1e-4);  // 3 over 6 texels
    EXPECT_EQ(r.value().channels[0].max_levels, 0.0);
    EXPECT_NEAR(r.value().max_levels, 3.0, 1e-4);
    EXPECT_NEAR(r.value().heatmap.view().row(1)[2], 3.0f, 1e-4f);
}

TEST(Compare, AutomaticTellsNormalMapsFromImages) {
    const Image n = constant_normals(8, 8, 0.6, 0, 0.8);
    const Image grey(8, 8, 3, 0.1f);  // a dark colour image: length 0.17
    EXPECT_TRUE(looks_like_normal_map(as_float(n)));
    EXPECT_FALSE(looks_like_normal_map(as_float(grey)));
    auto r = compare_images(as_float(n), as_float(n), CompareAs::automatic);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().as, CompareAs::normals);
    auto g = compare_images(as_float(grey), as_float(grey), CompareAs::automatic);
    ASSERT_TRUE(g.ok());
    EXPECT_EQ(g.value().as, CompareAs::image);
}

TEST(Compare, MismatchedSizesOrChannelsAreInputErrors) {
    const Image a(4, 4, 3), b(4, 5, 3), c(4, 4, 4);
    auto r = compare_images(as_float(a), as_float(b), CompareAs::image);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), ErrorCode::input);
    EXPECT_NE(r.status().cause().find("4x4 against 4x5"), std::string::npos);
    auto k = compare_images(as_float(a), as_float(c), CompareAs::image);
    ASSERT_FALSE(k.ok());
    EXPECT_NE(k.status().cause().find("3 channels against 4"), std::string::npos);
}
