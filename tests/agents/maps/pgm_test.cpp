// PGM parser: P5/P2, 8/16-bit, comments, and every malformed-header error.
#include "marca/maps/pgm.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace marca::maps {
namespace {

Result<PgmImage> parse(const std::string& s) {
  const std::vector<std::uint8_t> b(s.begin(), s.end());
  return parse_pgm(b, "t.pgm");
}

TEST(Pgm, ParsesBinaryWithComments) {
  const auto r = parse(std::string("P5\n# a comment\n3 # width\n2\n255\n") + std::string("\x00\x10\x20\x30\x40\xff", 6));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->width, 3);
  EXPECT_EQ(r->height, 2);
  EXPECT_EQ(r->maxval, 255);
  EXPECT_EQ(r->at(0, 0), 0x00);
  EXPECT_EQ(r->at(2, 0), 0x20);
  EXPECT_EQ(r->at(0, 1), 0x30);
  EXPECT_EQ(r->at(2, 1), 0xff);
}

TEST(Pgm, ParsesAscii) {
  const auto r = parse("P2\n2 2\n# c\n15\n0 15\n7  3\n");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->maxval, 15);
  EXPECT_EQ(r->at(1, 0), 15);
  EXPECT_EQ(r->at(0, 1), 7);
  EXPECT_EQ(r->at(1, 1), 3);
}

TEST(Pgm, Parses16BitBigEndian) {
  const auto r = parse(std::string("P5 2 1 65535\n") + std::string("\x01\x02\xff\xff", 4));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->at(0, 0), 0x0102);
  EXPECT_EQ(r->at(1, 0), 0xffff);
}

TEST(Pgm, Ascii16Bit) {
  const auto r = parse("P2 2 1 1000 999 1000");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->at(0, 0), 999);
}

struct BadCase {
  std::string data;
  std::string expect;
};

TEST(Pgm, RejectsMalformedWithNamedReason) {
  const std::vector<BadCase> cases = {
      {"", "bad magic"},
      {"P6\n1 1\n255\n\x01", "bad magic 'P6'"},
      {"P5x 1 1 255\n", "must be followed by whitespace"},
      {"P5\n", "truncated header: missing width"},
      {"P5 4", "truncated header: missing height"},
      {"P5 4 4", "truncated header: missing maxval"},
      {"P5 a 4 255\n", "width is not a decimal number"},
      {"P5 0 4 255\n", "at least 1"},
      {"P5 4 4 0\n", "bad maxval"},
      {"P5 4 4 70000\n", "bad maxval"},
      {"P5 99999999 99999999 255\n", "too large"},
      {"P5 2 2 255\n\x01\x02", "truncated raster: expected 4 bytes"},
      {"P5 2 1 65535\n\x01\x02\x03", "truncated raster: expected 4 bytes for 2x1 16-bit"},
      {"P5 1 1 255\n\x01\x02\x03", "size mismatch"},
      {"P5 1 1 100\n\xc8", "bad sample 200 > maxval 100"},
      {"P2 2 2 255 1 2 3", "truncated raster: expected 4 samples, got 3"},
      {"P2 1 1 255 1 2", "size mismatch"},
      {"P2 1 1 255 x", "bad sample at pixel 0,0"},
      {"P2 1 1 10 11", "bad sample 11 > maxval 10"},
  };
  for (const auto& c : cases) {
    const auto r = parse(c.data);
    ASSERT_FALSE(r.ok()) << "accepted: " << c.data;
    EXPECT_NE(r.error().message().find("t.pgm: "), std::string::npos) << r.error().message();
    EXPECT_NE(r.error().message().find(c.expect), std::string::npos)
        << "for input '" << c.data << "' got: " << r.error().message();
  }
}

TEST(Pgm, MissingFileNamesIt) {
  const auto r = load_pgm("/nonexistent/dir/x.pgm");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message(), "/nonexistent/dir/x.pgm: cannot open image file");
}

}  // namespace
}  // namespace marca::maps
