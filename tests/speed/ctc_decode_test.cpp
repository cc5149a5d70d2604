// CTC greedy decoding golden vectors, with and without the ASCII alphabet.
#include <gtest/gtest.h>

#include "workzone/speed/text_geometry.hpp"

namespace workzone {
namespace {

// Classes: blank, "4", "5", "中", space.
const std::vector<std::string> kKeys = {"4", "5", "\xe4\xb8\xad"};
// clang-format off
const float kProbs[] = {
    0.05F, 0.90F, 0.02F, 0.02F, 0.01F,  // 4
    0.10F, 0.80F, 0.05F, 0.04F, 0.01F,  // 4 again: merged into the first
    0.90F, 0.02F, 0.03F, 0.04F, 0.01F,  // blank
    0.10F, 0.05F, 0.70F, 0.10F, 0.05F,  // 5
    0.05F, 0.30F, 0.02F, 0.60F, 0.03F,  // 中 over 4
    0.10F, 0.02F, 0.03F, 0.05F, 0.80F,  // space
};
// clang-format on

TEST(CtcDecode, GreedyOverTheWholeVocabulary) {
  const DecodedText d = ctc_greedy_decode(kProbs, 6, 5, kKeys);
  EXPECT_EQ(d.text, "45\xe4\xb8\xad ");
  ASSERT_EQ(d.char_confidences.size(), 4U);
  EXPECT_FLOAT_EQ(d.char_confidences[0], 0.90F);  // the max over the merged run
  EXPECT_FLOAT_EQ(d.char_confidences[2], 0.60F);
  EXPECT_NEAR(d.confidence, (0.90 + 0.70 + 0.60 + 0.80) / 4, 1e-6);
}

TEST(CtcDecode, AsciiAlphabetTakesTheBestAsciiClassAtEachStep) {
  const std::vector<char> mask = ascii_class_mask(kKeys);
  EXPECT_EQ(mask, (std::vector<char>{1, 1, 1, 0, 1}));
  const DecodedText d = ctc_greedy_decode(kProbs, 6, 5, kKeys, &mask);
  EXPECT_EQ(d.text, "454 ");
  ASSERT_EQ(d.char_confidences.size(), 4U);
  EXPECT_FLOAT_EQ(d.char_confidences[2], 0.30F);  // the probability of what was read, not of the CJK glyph
  // A mask of the wrong size is ignored rather than read out of bounds.
  const std::vector<char> short_mask = {1, 1};
  EXPECT_EQ(ctc_greedy_decode(kProbs, 6, 5, kKeys, &short_mask).text, "45\xe4\xb8\xad ");
}

}  // namespace
}  // namespace workzone
