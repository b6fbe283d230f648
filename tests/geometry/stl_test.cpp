// Reading STL files: ASCII and binary, the format detection, and where a broken file is broken.
#include "silodem/geometry/stl.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "support/stl_files.hpp"

namespace silodem::geometry {
namespace {

using silodem::testing::kFacet;

using silodem::testing::binaryStl;
using silodem::testing::stlDataFile;
using silodem::testing::writeTempFile;

// What the parser says about `bytes`, or "" when it parses.
std::string errorOf(const std::string& bytes, const std::string& name = "part.stl") {
  try {
    (void)parseStl(bytes, name);
  } catch (const StlError& e) {
    return e.what();
  }
  return "";
}

TEST(StlRead, AsciiFile) {
  const auto t = readStl(stlDataFile("square_fan.stl"));
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].vertices[1], Vec3(-0.5, -0.5, 0));
  EXPECT_EQ(t[0].normal, Vec3(0, 0, 1));
  EXPECT_EQ(t[0].line, 2u);
  EXPECT_EQ(t[1].vertices[1], Vec3(0.5, 0.5, 0));  // as listed; orientation is the caller's business
  EXPECT_EQ(t[2].normal, Vec3::Zero());
  // Upper-case keywords, '+' signs and exponents.
  EXPECT_EQ(t[3].normal, Vec3(0, 0, 2.5));
  EXPECT_EQ(t[3].vertices[1], Vec3(-0.5, 0.5, 0));
  EXPECT_EQ(t[3].line, 23u);
}

TEST(StlRead, BinaryAndAsciiGiveTheSameTriangles) {
  const auto ascii = readStl(stlDataFile("square_fan.stl"));
  // A header starting with "solid", as some exporters write it: the exact size still says binary.
  const auto binary = readStl(writeTempFile("fan_binary.stl", binaryStl(ascii, -1, "solid fan, binary")));
  ASSERT_EQ(binary.size(), ascii.size());
  for (std::size_t i = 0; i < ascii.size(); ++i) {
    EXPECT_EQ(binary[i].normal, ascii[i].normal);
    for (int v = 0; v < 3; ++v) EXPECT_EQ(binary[i].vertices[v], ascii[i].vertices[v]);
    EXPECT_EQ(binary[i].line, 0u);
    EXPECT_EQ(binary[i].offset, 84 + 50 * i);
  }
  EXPECT_EQ(stlFacetLabel(2, binary[2]), "facet 3 (byte offset 184)");
  EXPECT_EQ(stlFacetLabel(2, ascii[2]), "facet 3 (line 16)");
}

TEST(StlRead, SeveralSolidsAndNoTrailingNewline) {
  const auto t = parseStl("solid a\n" + kFacet + "endsolid a\nsolid b\n" + kFacet + kFacet + "endsolid b", "x.stl");
  EXPECT_EQ(t.size(), 3u);
  EXPECT_EQ(t[2].line, 18u);
  EXPECT_TRUE(parseStl("solid empty\nendsolid empty\n", "x.stl").empty());
}

TEST(StlRead, TruncatedBinarySaysHowManyFit) {
  const auto fan = readStl(stlDataFile("square_fan.stl"));
  std::string bytes = binaryStl(fan, 1200);
  bytes.resize(bytes.size() - 20);  // cut into the last record
  EXPECT_EQ(errorOf(bytes, "funnel.stl"),
            "funnel.stl: binary STL declares 1200 triangles, but the file has room for 3 (264 bytes: an 84-byte "
            "header and count, then 50 bytes per triangle)");
  // Starting with "solid" does not make it ASCII: it holds NUL bytes.
  EXPECT_NE(
      errorOf(binaryStl(fan, 5, "solid x"), "funnel.stl").find("declares 5 triangles, but the file has room for 4"),
      std::string::npos);
  EXPECT_NE(errorOf("garbage", "funnel.stl").find("funnel.stl: not an STL file: it does not start with 'solid'"),
            std::string::npos);
}

TEST(StlRead, NonFiniteBinaryVertexNamesTheFacet) {
  auto fan = readStl(stlDataFile("square_fan.stl"));
  fan[1].vertices[2].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(errorOf(binaryStl(fan)), "part.stl: facet 2 (byte offset 134): vertex 3 has a non-finite y coordinate");
}

TEST(StlRead, AsciiErrorsNameTheLineAndWhatWasExpected) {
  auto broken = [](const std::string& from, const std::string& to) {
    std::string text = "solid s\n" + kFacet + kFacet + "endsolid s\n";
    text.replace(text.rfind(from), from.size(), to);  // in the second facet, lines 9-15
    return text;
  };
  EXPECT_EQ(errorOf(broken("vertex 1 0 0", "vertx 1 0 0"), "funnel.stl"),
            "funnel.stl:12: expected 'vertex x y z' (a facet has 3 vertices), got 'vertx'");
  EXPECT_EQ(errorOf(broken("vertex 1 0 0", "vertex 1 zero 0")),
            "part.stl:12: expected a finite number (vertex 2's y), got 'zero'");
  EXPECT_EQ(errorOf(broken("vertex 1 0 0", "vertex 1 nan 0")),
            "part.stl:12: expected a finite number (vertex 2's y), got 'nan'");
  EXPECT_EQ(errorOf(broken("    endloop\n", "      vertex 0 0 1\n    endloop\n")),
            "part.stl:14: expected 'endloop' (a facet has 3 vertices), got 'vertex'");
  EXPECT_EQ(errorOf(broken("outer loop", "outer")), "part.stl:11: expected 'outer loop', got 'vertex'");
  EXPECT_EQ(errorOf(broken("facet normal 0 0 1", "facet 0 0 1")),
            "part.stl:9: expected 'normal nx ny nz' after 'facet', got '0'");
  EXPECT_EQ(errorOf(broken("endsolid s\n", "")),
            "part.stl:16: expected 'facet normal nx ny nz' or 'endsolid', "
            "got the end of the file");
  EXPECT_EQ(errorOf("solid s\n" + kFacet.substr(0, 69)),
            "part.stl:5: expected a finite number (vertex 2's y), got "
            "the end of the file");
}

TEST(StlRead, MissingFile) {
  try {
    (void)readStl("no/such/funnel.stl");
    FAIL() << "no error";
  } catch (const StlError& e) {
    EXPECT_STREQ(e.what(), "no/such/funnel.stl: cannot open the STL file: No such file or directory");
  }
}

}  // namespace
}  // namespace silodem::geometry
