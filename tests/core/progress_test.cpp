#include "nde5d/core/progress.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace nde5d {
namespace {

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(TerminalProgress, OneLinePerStepRedrawnInPlace) {
  std::ostringstream out;
  {
    TerminalProgress progress(out, std::chrono::milliseconds(0));
    for (size_t i = 0; i <= 4; ++i) progress.update("register", i, 4);
    progress.update("surface", 0, 2);
  }  // an unfinished step still ends its line
  const std::string text = out.str();
  EXPECT_EQ(count(text, "\n"), 2u) << text;
  EXPECT_EQ(count(text, "\rnde5d: register"), 5u) << text;
  EXPECT_NE(text.find("4/4 [####################]"), std::string::npos) << text;
  EXPECT_NE(text.find("2/4 [##########          ]"), std::string::npos) << text;
  EXPECT_NE(text.find("surface        0/2 ["), std::string::npos) << text;
}

TEST(TerminalProgress, ThrottlesButAlwaysDrawsTheEnd) {
  std::ostringstream out;
  TerminalProgress progress(out, std::chrono::hours(1));
  for (size_t i = 0; i <= 1000; ++i) progress.update("raycast", i, 1000);
  const std::string text = out.str();
  EXPECT_EQ(count(text, "\r"), 2u) << text;  // the first and the last
  EXPECT_NE(text.find("1000/1000"), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
}

TEST(JsonLinesProgress, OneObjectPerEventWithItsStepEscaped) {
  std::ostringstream out;
  JsonLinesProgress progress(out);
  progress.update("raycast", 0, 2);
  progress.update("raycast", 2, 2);
  progress.update("a \"quoted\" step\\", 1, 1);
  const std::string text = out.str();
  EXPECT_EQ(count(text, "\n"), 3u) << text;
  EXPECT_EQ(text.rfind("{\"step\": \"raycast\", \"done\": 0, \"total\": 2, \"elapsed_s\": ", 0), 0u)
      << text;
  EXPECT_NE(text.find("\"step\": \"a \\\"quoted\\\" step\\\\\", \"done\": 1"), std::string::npos)
      << text;
}

}  // namespace
}  // namespace nde5d
