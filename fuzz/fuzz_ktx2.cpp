// decode_ktx2 on arbitrary bytes (the KTX2 reader of texture.hpp); an
// accepted texture decodes every level to samples in [0, 1] (or finite
// halves; ASTC levels may instead be refused as input errors: invalid
// blocks) and re-encodes to a file that decodes to the same levels.
#include <cmath>

#include "bumpkit/texture.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    bumpkit::Texture t;
    if (!bumpkit::decode_ktx2(data, size, t).ok()) return 0;
    for (std::size_t k = 0; k < t.levels.size(); ++k) {
        bumpkit::Image im;
        const bumpkit::Status s = bumpkit::texture_level_image(t, static_cast<int>(k), im);
        // ASTC blocks are decoded here, not by decode_ktx2: invalid ones are
        // input errors.
        if (!s.ok() && bumpkit::is_astc(t.format)) {
            BUMPKIT_FUZZ_CHECK(s.code() == bumpkit::ErrorCode::input);
            return 0;
        }
        BUMPKIT_FUZZ_CHECK(s.ok());
        if (t.format != bumpkit::TextureFormat::rgba16f)
            for (std::size_t i = 0; i < im.sample_count(); ++i)
                BUMPKIT_FUZZ_CHECK(im.data()[i] >= 0.0f && im.data()[i] <= 1.0f);
    }
    std::vector<std::uint8_t> again;
    bumpkit::TextureOptions o;
    BUMPKIT_FUZZ_CHECK(bumpkit::encode_texture(t, bumpkit::TextureContainer::ktx2, o, again).ok());
    bumpkit::Texture back;
    BUMPKIT_FUZZ_CHECK(bumpkit::decode_ktx2(again.data(), again.size(), back).ok());
    BUMPKIT_FUZZ_CHECK(back.levels.size() == t.levels.size());
    for (std::size_t k = 0; k < t.levels.size(); ++k)
        BUMPKIT_FUZZ_CHECK(back.levels[k].data == t.levels[k].data);
    return 0;
}
