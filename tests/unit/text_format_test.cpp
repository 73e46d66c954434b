// formatText: printf-style text with figures, kept whole however long.
#include "pipeline/text_format.hpp"

#include <gtest/gtest.h>

#include <string>

using skinlaser::formatText;

TEST(TextFormat, FormatsFiguresLikePrintf) {
  EXPECT_EQ(formatText("joint %d at %.4f rad", 3, 1.5), "joint 3 at 1.5000 rad");
  EXPECT_EQ(formatText("no figures"), "no figures");
  EXPECT_EQ(formatText("%s", ""), "");
}

TEST(TextFormat, KeepsTextLongerThanItsBuffer) {
  const std::string longText(1000, 'x');
  const std::string out = formatText("%s: %d", longText.c_str(), 42);
  ASSERT_EQ(out.size(), 1004u);
  EXPECT_EQ(out.substr(0, 1000), longText);
  EXPECT_EQ(out.substr(1000), ": 42");
  // Exactly at the buffer's size (255 characters and the terminator) and one past it.
  EXPECT_EQ(formatText("%s", std::string(255, 'y').c_str()).size(), 255u);
  EXPECT_EQ(formatText("%s", std::string(256, 'y').c_str()), std::string(256, 'y'));
}
