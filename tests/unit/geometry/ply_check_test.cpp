// The PLY walk that runs before assimp (engine/src/geometry/ply_check.cpp): assimp 5.2 asserts
// and aborts the process on a PLY whose faces name vertices the file does not declare, with an
// unknown property type (fuzz_surface_ply, tests/fuzz/corpus/ply/abort_malformed_faces.ply);
// such files are refused with the line (ASCII) or byte (binary) where they go wrong.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "evtol/core/error.hpp"
#include "evtol/geometry/surface_mesh.hpp"
#include "geometry/ply_check.hpp"

namespace {
namespace fs = std::filesystem;
using evtol::geometry::ply_problem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kHeader =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
const std::string kVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

TEST(PlyCheck, TheShippedSeedsAreWellFormed) {
  const fs::path dir = fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply";
  for (const char* f : {"cube_ascii.ply", "cube_bin.ply"}) {
    EXPECT_EQ(ply_problem(read_file(dir / f), f), "") << f;
  }
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 1 2\n3 0 2 3\n", "t.ply"), "");
}

TEST(PlyCheck, TheFileThatAbortedAssimpIsRefusedWithItsLine) {
  const fs::path f = fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply/abort_malformed_faces.ply";
  const std::string why = ply_problem(read_file(f), "abort.ply");
  EXPECT_EQ(why.rfind("abort.ply:5: unknown property type 'fly'", 0), 0u) << why;
  // Through the loader: a ConfigError (before, the process died in assimp's triangulation).
  evtol::config::MeshRef ref;
  ref.file = f;
  try {
    (void)evtol::geometry::load_surface(ref);
    FAIL() << "loaded";
  } catch (const evtol::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown property type 'fly'"), std::string::npos)
        << e.what();
  }
}

TEST(PlyCheck, AFaceNamingAnUndeclaredVertexIsRefused) {
  const std::string why = ply_problem(kHeader + kVertices + "3 0 1 2\n3 0 2 7\n", "t.ply");
  EXPECT_EQ(why, "t.ply:15: face #1 names vertex 7; the file declares 4 vertices (indices 0 to 3)");
  EXPECT_NE(
      ply_problem(kHeader + kVertices + "3 0 1 2\n3 0 -1 2\n", "t.ply").find("names vertex -1"),
      std::string::npos);
}

TEST(PlyCheck, DataShorterThanTheDeclaredCountsAreRefused) {
  const std::string why = ply_problem(kHeader + kVertices + "3 0 1 2\n", "t.ply");
  EXPECT_NE(why.find("the data end inside vertex_indices #1 of element 'face' (declared 2 on "
                     "line 7)"),
            std::string::npos)
      << why;
  // More vertices declared than the file holds: the first face line is read as a vertex, and has
  // a value too many for one.
  std::string h = kHeader;
  h.replace(h.find("vertex 4"), 8, "vertex 9");
  EXPECT_EQ(ply_problem(h + kVertices + "3 0 1 2\n3 0 2 3\n", "t.ply"),
            "t.ply:14: more values on the line than vertex #4 of element 'vertex' holds (an ASCII "
            "PLY item is one line)");
}

// fuzz_surface_ply: assimp 5.2 reads an ASCII PLY one item a line; a face spread over two lines
// ("3 4" then "3 0 5 4") or sharing one reached assimp's post-processing with indices it never
// read, and the process died of SIGBUS (tests/fuzz/corpus/ply/sigbus_items_across_lines.ply).
TEST(PlyCheck, AnAsciiItemIsOneLine) {
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 1\n2\n3 0 2 3\n", "t.ply"),
            "t.ply:15: the item begun on line 14 goes on to this line (an ASCII PLY item, a vertex "
            "or a face, is one line)");
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 1 2 3\n0 2 3\n", "t.ply"),
            "t.ply:14: more values on the line than face #0 of element 'face' holds (an ASCII PLY "
            "item is one line)");
  EXPECT_EQ(ply_problem(kHeader + "0 0 0 1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n", "t.ply"),
            "t.ply:10: more values on the line than vertex #0 of element 'vertex' holds (an ASCII "
            "PLY item is one line)");
  // assimp ends a line at a lone carriage return too: "0\r0 0" is a vertex over two lines
  // (tests/fuzz/corpus/ply/abort_lone_carriage_return.ply); "\r\n" ends one line.
  EXPECT_EQ(ply_problem(kHeader + "0\r0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n", "t.ply"),
            "t.ply:11: the item begun on line 10 goes on to this line (an ASCII PLY item, a vertex "
            "or a face, is one line)");
  EXPECT_EQ(ply_problem(kHeader + "0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1\r\n3 0 1 2\r\n3 0 2 3\r\n",
                        "t.ply"),
            "");
  const std::string lone_cr = read_file(fs::path(EVTOL_SOURCE_DIR) /
                                        "tests/fuzz/corpus/ply/abort_lone_carriage_return.ply");
  EXPECT_NE(ply_problem(lone_cr, "s.ply").find("an ASCII PLY item"), std::string::npos);
  // Blank lines and trailing blanks between items are fine.
  EXPECT_EQ(ply_problem(kHeader + kVertices + "\n3 0 1 2  \r\n\n3 0 2 3", "t.ply"), "");
  const std::string seed =
      read_file(fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply/sigbus_items_across_lines.ply");
  EXPECT_NE(ply_problem(seed, "s.ply").find("an ASCII PLY item"), std::string::npos);
}

TEST(PlyCheck, HeaderMistakesNameTheirLine) {
  auto with = [&](const std::string& from, const std::string& to) {
    std::string h = kHeader;
    h.replace(h.find(from), from.size(), to);
    return ply_problem(h + kVertices + "3 0 1 2\n3 0 2 3\n", "t.ply");
  };
  EXPECT_EQ(with("format ascii 1.0", "format text 1.0"),
            "t.ply:2: expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
  EXPECT_EQ(with("element face 2", "element face -2"),
            "t.ply:7: element 'face': count '-2' is not a non-negative integer");
  EXPECT_EQ(with("property float y", "property float w"),
            "t.ply:3: element 'vertex' has no scalar property 'y' (expected x, y and z)");
  EXPECT_EQ(with("property list uchar int", "property list float int"),
            "t.ply:8: list count type 'float' is not an integer type (expected one of char, "
            "uchar, short, ushort, int, uint, int8 ... uint32)");
  EXPECT_EQ(with("end_header", "end_heYder").rfind("t.ply: the PLY header has no 'end_header'", 0),
            0u);
  EXPECT_EQ(ply_problem("plx\n", "t.ply"), "t.ply:1: not a PLY file: the first line must be 'ply'");
  // A list without its two types (fuzz_surface_ply: the walk read its items with no type, UBSan
  // reference binding to null).
  EXPECT_EQ(with("property list uchar int vertex_indices", "property list ucharo_indices"),
            "t.ply:8: expected 'property list COUNT_TYPE TYPE NAME'");
  EXPECT_EQ(with("property list uchar int vertex_indices", "property list uchar int"),
            "t.ply:8: expected 'property list COUNT_TYPE TYPE NAME'");
  // An element with items but nothing to read in them (assimp would allocate the count).
  EXPECT_EQ(with("element face 2\n", "element junk 99999999999\nelement face 2\n"),
            "t.ply:7: element 'junk' declares 99999999999 items but no properties");
}

TEST(PlyCheck, FacesNeedThreeIndicesAndNumbersMustParse) {
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 1 2\n2 0 1\n", "t.ply"),
            "t.ply:15: face #1 has 2 vertex indices; a face needs at least 3");
  EXPECT_EQ(ply_problem(kHeader + "0 0 0\n1 0 0\n0 1 0\n0 0 1e\n3 0 1 2\n3 0 2 3\n", "t.ply"),
            "t.ply:13: '1e' is not a number (expected a float value)");
}

// fuzz_surface_ply: a face index 3e43 reached a cast to int64 that is undefined out of range
// (UBSan); an integer token is checked against its type's range first
// (tests/fuzz/corpus/ply/ubsan_index_beyond_int64.ply).
TEST(PlyCheck, IntegerTokensMustFitTheirType) {
  const std::string huge = "29999999999999999999999999999999999999999999";
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 " + huge + " 1\n3 0 2 3\n", "t.ply"),
            "t.ply:14: '" + huge +
                "' does not fit the type int (expected a whole number from -2147483648 to "
                "2147483647)");
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 1 2\n3 0 2 -3\n", "t.ply"),
            "t.ply:15: face #1 names vertex -3; the file declares 4 vertices (indices 0 to 3)");
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 1 2\n256 0 2 3\n", "t.ply"),
            "t.ply:15: '256' does not fit the type uchar (expected a whole number from 0 to 255)");
  EXPECT_EQ(ply_problem(kHeader + kVertices + "3 0 1 2\n3 0 2.5 3\n", "t.ply"),
            "t.ply:15: '2.5' does not fit the type int (expected a whole number from -2147483648 "
            "to 2147483647)");
  const std::string seed =
      read_file(fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply/ubsan_index_beyond_int64.ply");
  EXPECT_NE(ply_problem(seed, "u.ply").find("does not fit the type int"), std::string::npos);
}

// fuzz_surface_ply: a face "+3 1 6 5" passed the walk (from_chars takes the sign) but assimp
// reads an unsigned value with strtoul10, which stops at the '+': a face count 0, the line's
// values misread, and its post-processing aborted the process
// (tests/fuzz/corpus/ply/abort_signed_uchar_count.ply). Integer tokens are written as assimp reads
// them: digits, after an optional sign for signed types only.
TEST(PlyCheck, IntegerTokensAreWrittenAsAssimpReadsThem) {
  const std::string as_uchar =
      "' is not written as a value of type uchar (expected digits only, "
      "with no sign)";
  const std::string as_int =
      "' is not written as a value of type int (expected digits after an "
      "optional sign)";
  auto faces = [&](const std::string& f) { return ply_problem(kHeader + kVertices + f, "t.ply"); };
  EXPECT_EQ(faces("3 0 1 2\n+3 0 2 3\n"), "t.ply:15: '+3" + as_uchar);
  EXPECT_EQ(faces("3 0 1 2\n-0 0 2 3\n"), "t.ply:15: '-0" + as_uchar);
  EXPECT_EQ(faces("3 0 1 2\n3 0 2 3.0\n"), "t.ply:15: '3.0" + as_int);
  EXPECT_EQ(faces("3 0 1 2\n3 0 2e0 3\n"), "t.ply:15: '2e0" + as_int);
  // A signed index with a sign is what assimp's strtol10 reads.
  EXPECT_EQ(faces("3 +0 1 2\n3 0 -0 3\n"), "");
  const std::string seed =
      read_file(fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply/abort_signed_uchar_count.ply");
  EXPECT_EQ(ply_problem(seed, "a.ply"), "a.ply:25: '+3" + as_uchar);
}

// assimp 5.2 reads the count of an element other than vertex, face, tristrips, edge, material or
// TextureFile from the element's name (its leading digits, else 0). fuzz_surface_ply: a binary
// file with an element named "8888...verte0x..." (declared 0 items) made assimp allocate 22 GB
// (tests/fuzz/corpus/ply/oom_element_name_digits.ply); and a well-formed file with an element
// "color" of 2 items before the vertices made it read the vertices from the colours' lines and
// abort in its post-processing (tests/fuzz/corpus/ply/abort_unknown_element_first.ply).
TEST(PlyCheck, ElementsAssimpDoesNotKnowComeLast) {
  const fs::path dir = fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply";
  EXPECT_EQ(
      ply_problem(read_file(dir / "oom_element_name_digits.ply"), "o.ply")
          .rfind("o.ply:3: element '8888888888888888888888888888888888888888888888888888verte0x",
                 0),
      0u);
  EXPECT_NE(ply_problem(read_file(dir / "oom_element_name_digits.ply"), "o.ply")
                .find("': a name that begins with a digit (assimp reads the count of an element "
                      "other than vertex, face, tristrips, edge, material or TextureFile from "
                      "its name)"),
            std::string::npos);
  const std::string first = read_file(dir / "abort_unknown_element_first.ply");
  EXPECT_EQ(ply_problem(first, "a.ply"),
            "a.ply:3: element 'color' (2 items) comes before element 'vertex': assimp reads the "
            "count of an element other than vertex, face, tristrips, edge, material or "
            "TextureFile as 0, and so the data after it out of place (expected such an element "
            "after the others, or none)");
  // The same element after the faces, or with no items anywhere, is read as declared.
  std::string last = kHeader;
  last.replace(last.find("end_header"), 10, "element color 2\nproperty float r\nend_header");
  EXPECT_EQ(ply_problem(last + kVertices + "3 0 1 2\n3 0 2 3\n9\n8\n", "t.ply"), "");
  std::string empty = kHeader;
  empty.replace(empty.find("element vertex"), 14,
                "element color 0\nproperty float r\nelement vertex");
  EXPECT_EQ(ply_problem(empty + kVertices + "3 0 1 2\n3 0 2 3\n", "t.ply"), "");
}

// fuzz_surface_ply: binary data whose first byte is a line feed; assimp 5.2 skips it with the
// header's line end and reads every value a byte out of place (abort in its post-processing).
TEST(PlyCheck, BinaryDataMayNotBeginWithALineFeed) {
  const std::string seed = read_file(fs::path(EVTOL_SOURCE_DIR) /
                                     "tests/fuzz/corpus/ply/abort_binary_data_begin_with_lf.ply");
  const std::size_t data = seed.find("end_header\n") + 11;
  EXPECT_EQ(ply_problem(seed, "b.ply"),
            fmt::format("b.ply: byte {}: the binary data begin with a line feed (0x0A), which "
                        "assimp 5.2 skips as the header's line end, so it would read every value "
                        "one byte out of place (expected the first item's bytes right after "
                        "'end_header' and its line end)",
                        data));
  std::string other = seed;
  other[data] = '\x0b';  // any other first byte: assimp reads it in place
  EXPECT_EQ(ply_problem(other, "b.ply"), "");
}

// fuzz_surface_ply: "format binary_little_endian 1ply" then "format ascii 1.0"; the walk took
// the second, assimp 5.2 the first, and it crashed (SEGV) reading the ASCII data as binary.
TEST(PlyCheck, OneFormatLineOfVersionOnePointZero) {
  const std::string seed =
      read_file(fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply/segv_two_format_lines.ply");
  EXPECT_EQ(ply_problem(seed, "s.ply"),
            "s.ply:2: expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
  std::string twice = kHeader;
  twice.replace(twice.find("element vertex"), 0, "format ascii 1.0\n");
  EXPECT_EQ(ply_problem(twice + kVertices + "3 0 1 2\n3 0 2 3\n", "t.ply"),
            "t.ply:3: a second 'format' line");
}

TEST(PlyCheck, BinaryDataAreWalkedAgainstTheFileSize) {
  std::string h = kHeader;
  h.replace(h.find("ascii"), 5, "binary_little_endian");
  std::string data;
  auto put_f = [&](float v) { data.append(reinterpret_cast<const char*>(&v), 4); };
  auto put_i = [&](std::int32_t v) { data.append(reinterpret_cast<const char*>(&v), 4); };
  for (int i = 0; i < 12; ++i) put_f(i % 4 == 0 ? 1.0f : 0.0f);
  for (const auto& f : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
    data.push_back(3);
    for (int i : f) put_i(i);
  }
  EXPECT_EQ(ply_problem(h + data, "b.ply"), "");
  // Truncated inside the last face.
  const std::string cut = ply_problem(h + data.substr(0, data.size() - 2), "b.ply");
  EXPECT_NE(cut.find("b.ply: byte "), std::string::npos) << cut;
  EXPECT_NE(cut.find("the data end inside the list 'vertex_indices' of face #1"), std::string::npos)
      << cut;
  // An index beyond the vertices.
  std::string bad = data;
  const std::int32_t nine = 9;
  std::memcpy(bad.data() + bad.size() - 4, &nine, 4);
  EXPECT_NE(ply_problem(h + bad, "b.ply").find("face #1 names vertex 9"), std::string::npos);
}

}  // namespace
