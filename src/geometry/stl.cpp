#include "silodem/geometry/stl.hpp"

#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace silodem::geometry {
namespace {

constexpr std::size_t kHeaderBytes = 84;  // 80-byte header, then the uint32 triangle count
constexpr std::size_t kRecordBytes = 50;  // normal, 3 vertices (12 float32), uint16 attribute count
const char* const kAxis[] = {"x", "y", "z"};

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

bool isSpace(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

std::uint32_t littleEndian32(const char* p) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(p[k]);
  return v;
}

std::vector<StlTriangle> parseBinary(std::string_view bytes, std::size_t count, const std::string& name) {
  std::vector<StlTriangle> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    StlTriangle& t = out[i];
    t.offset = kHeaderBytes + kRecordBytes * i;
    const char* record = bytes.data() + t.offset;
    auto value = [&](int k) { return static_cast<double>(std::bit_cast<float>(littleEndian32(record + 4 * k))); };
    for (int a = 0; a < 3; ++a) t.normal[a] = value(a);
    if (!t.normal.allFinite()) t.normal.setZero();  // an unusable normal: the vertex order decides
    for (int v = 0; v < 3; ++v)
      for (int a = 0; a < 3; ++a) {
        t.vertices[v][a] = value(3 + 3 * v + a);
        if (!std::isfinite(t.vertices[v][a]))
          throw StlError(name + ": " + stlFacetLabel(i, t) + ": vertex " + std::to_string(v + 1) +
                         " has a non-finite " + kAxis[a] + " coordinate");
      }
  }
  return out;
}

// ASCII STL: solid NAME, then per facet 'facet normal n n n / outer loop / vertex x y z (3×) / endloop /
// endfacet', then endsolid NAME. Keywords may be in any case; more than one solid may follow.
class AsciiReader {
 public:
  AsciiReader(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  std::vector<StlTriangle> read() {
    std::vector<StlTriangle> out;
    next();  // "solid", as the caller checked; its name is the rest of the line
    skipLine();
    for (;;) {
      const Token t = next();
      if (equalsIgnoringCase(t.text, "endsolid")) {
        skipLine();
        const Token more = next();
        if (more.text.empty()) return out;
        if (!equalsIgnoringCase(more.text, "solid")) fail(more, "'solid' or the end of the file after 'endsolid'");
        skipLine();
        continue;
      }
      if (!equalsIgnoringCase(t.text, "facet")) fail(t, "'facet normal nx ny nz' or 'endsolid'");
      StlTriangle tri;
      tri.line = t.line;
      expect("normal", "'normal nx ny nz' after 'facet'");
      for (int a = 0; a < 3; ++a) tri.normal[a] = number("a number (the normal's " + std::string(kAxis[a]) + ")");
      if (!tri.normal.allFinite()) tri.normal.setZero();
      expect("outer", "'outer loop'");
      expect("loop", "'outer loop'");
      for (int v = 0; v < 3; ++v) {
        expect("vertex", v == 0 ? "'vertex x y z'" : "'vertex x y z' (a facet has 3 vertices)");
        for (int a = 0; a < 3; ++a) {
          const std::string what = "a finite number (vertex " + std::to_string(v + 1) + "'s " + kAxis[a] + ")";
          tri.vertices[v][a] = number(what);
          if (!std::isfinite(tri.vertices[v][a])) fail(last_, what);
        }
      }
      expect("endloop", "'endloop' (a facet has 3 vertices)");
      expect("endfacet", "'endfacet'");
      out.push_back(tri);
    }
  }

 private:
  struct Token {
    std::string_view text;  // empty at the end of the file
    std::size_t line = 0;
  };

  Token next() {
    while (pos_ < text_.size() && isSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
    last_ = {text_.substr(begin, pos_ - begin), line_};
    return last_;
  }

  void skipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }

  [[noreturn]] void fail(const Token& got, std::string_view expected) const {
    std::string message = name_ + ":" + std::to_string(got.line) + ": expected " + std::string(expected) + ", got ";
    // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + string&&.
    if (got.text.empty())
      message += "the end of the file";
    else
      message.append("'").append(got.text).append("'");
    throw StlError(message);
  }

  void expect(std::string_view keyword, std::string_view expected) {
    const Token t = next();
    if (!equalsIgnoringCase(t.text, keyword)) fail(t, expected);
  }

  double number(const std::string& what) {
    const Token t = next();
    std::string_view s = t.text;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);  // from_chars takes no '+'
    double x = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size()) fail(t, what);
    return x;
  }

  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0, line_ = 1;
  Token last_;
};

bool startsWithSolid(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && isSpace(bytes[i])) ++i;
  return equalsIgnoringCase(bytes.substr(i, 5), "solid");
}

}  // namespace

std::string stlFacetLabel(std::size_t index, const StlTriangle& triangle) {
  std::string label = "facet " + std::to_string(index + 1);
  if (triangle.line > 0) return label + " (line " + std::to_string(triangle.line) + ")";
  return label + " (byte offset " + std::to_string(triangle.offset) + ")";
}

std::vector<StlTriangle> parseStl(std::string_view bytes, const std::string& name) {
  std::size_t declared = 0;
  if (bytes.size() >= kHeaderBytes) {
    declared = littleEndian32(bytes.data() + 80);
    if (kHeaderBytes + kRecordBytes * declared == bytes.size()) return parseBinary(bytes, declared, name);
  }
  if (startsWithSolid(bytes) && bytes.find('\0') == std::string_view::npos) return AsciiReader(bytes, name).read();
  const std::string size = std::to_string(bytes.size()) + " bytes";
  if (bytes.size() < kHeaderBytes)
    throw StlError(name + ": not an STL file: it does not start with 'solid' (ASCII STL), and its " + size +
                   " are fewer than the 84 of a binary STL's header and triangle count");
  throw StlError(name + ": binary STL declares " + std::to_string(declared) + " triangles, but the file has room for " +
                 std::to_string((bytes.size() - kHeaderBytes) / kRecordBytes) + " (" + size +
                 ": an 84-byte header and count, then 50 bytes per triangle)");
}

std::vector<StlTriangle> readStl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StlError(path + ": cannot open the STL file: " + std::strerror(errno));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw StlError(path + ": cannot read the STL file");
  return parseStl(bytes.str(), path);
}

}  // namespace silodem::geometry
