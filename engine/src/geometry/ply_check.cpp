#include "geometry/ply_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

namespace evtol::geometry {
namespace {

// PLY's scalar types (Bourke, "PLY - Polygon File Format", 1994) and their sizes in bytes.
struct ScalarType {
  std::string_view name;
  int bytes;
  bool integer;
  bool is_signed;
};
constexpr std::array<ScalarType, 16> kTypes{{{"char", 1, true, true},
                                             {"uchar", 1, true, false},
                                             {"short", 2, true, true},
                                             {"ushort", 2, true, false},
                                             {"int", 4, true, true},
                                             {"uint", 4, true, false},
                                             {"float", 4, false, true},
                                             {"double", 8, false, true},
                                             {"int8", 1, true, true},
                                             {"uint8", 1, true, false},
                                             {"int16", 2, true, true},
                                             {"uint16", 2, true, false},
                                             {"int32", 4, true, true},
                                             {"uint32", 4, true, false},
                                             {"float32", 4, false, true},
                                             {"float64", 8, false, true}}};
constexpr const char* kTypeList =
    "char, uchar, short, ushort, int, uint, float, double, int8, uint8, int16, uint16, int32, "
    "uint32, float32, float64";

const ScalarType* find_type(std::string_view name) {
  for (const auto& t : kTypes)
    if (t.name == name) return &t;
  return nullptr;
}

struct Property {
  std::string name;
  const ScalarType* type = nullptr;        // scalar, or the list's item type
  const ScalarType* count_type = nullptr;  // non-null: a list
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  int line = 0;
  std::vector<Property> props;
};

enum class Format { kAscii, kLittle, kBig };

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// The elements whose count assimp 5.2 reads (PlyParser.cpp, PLY::Element::ParseSemantic). Of any
// other element it keeps the name but reads the count from the name itself (strtoul10 on it: the
// name's leading digits, else 0), and so reads the data after it out of place.
bool assimp_knows(std::string_view element) {
  for (const char* k : {"vertex", "face", "tristrips", "edge", "material", "TextureFile"})
    if (element == k) return true;
  return false;
}

bool is_vertex_index_list(const Element& e, const Property& p) {
  return e.name == "face" && p.count_type &&
         (p.name == "vertex_indices" || p.name == "vertex_index");
}

/// Walks the data of every element; `err` gets the first problem.
class DataWalker {
 public:
  DataWalker(std::string_view data, std::size_t data_offset, int first_line, Format f,
             const std::string& file)
      : data_(data), offset_(data_offset), line_(first_line), format_(f), file_(file) {}

  std::string walk(const std::vector<Element>& elements, std::uint64_t vertex_count) {
    for (const auto& e : elements) {
      for (std::uint64_t k = 0; k < e.count; ++k) {
        item_line_ = 0;
        for (const auto& p : e.props) {
          if (p.count_type) {
            std::optional<double> n = next(*p.count_type);
            if (!bad_.empty()) return bad_;
            if (!n)
              return where(
                  fmt::format("the data end inside {} #{} of element '{}' "
                              "(declared {} on line {})",
                              p.name, k, e.name, e.count, e.line));
            if (!(*n >= 0.0) || *n != static_cast<double>(static_cast<std::uint64_t>(*n)))
              return where(fmt::format("list length {} of '{}' in {} #{} is not a count", *n,
                                       p.name, e.name, k));
            const auto len = static_cast<std::uint64_t>(*n);
            const bool indices = is_vertex_index_list(e, p);
            if (indices && len < 3)
              return where(
                  fmt::format("face #{} has {} vertex indices; a face needs at least 3", k, len));
            for (std::uint64_t j = 0; j < len; ++j) {
              const std::optional<double> v = next(*p.type);
              if (!bad_.empty()) return bad_;
              if (!v)
                return where(
                    fmt::format("the data end inside the list '{}' of {} #{}", p.name, e.name, k));
              if (indices && !(*v >= 0.0 && *v < static_cast<double>(vertex_count) &&
                               *v == static_cast<double>(static_cast<std::uint64_t>(*v))))
                return where(
                    fmt::format("face #{} names vertex {}; the file declares {} "
                                "vertices (indices 0 to {})",
                                k, *v, vertex_count, vertex_count > 0 ? vertex_count - 1 : 0));
            }
          } else if (!next(*p.type) && bad_.empty()) {
            return where(
                fmt::format("the data end inside {} #{} of element '{}' (declared {} "
                            "on line {})",
                            e.name, k, e.name, e.count, e.line));
          }
          if (!bad_.empty()) return bad_;
        }
        if (format_ == Format::kAscii && token_follows_on_line())
          return where(
              fmt::format("more values on the line than {} #{} of element '{}' holds "
                          "(an ASCII PLY item is one line)",
                          e.name, k, e.name));
      }
    }
    return {};
  }

 private:
  std::string where(const std::string& what) const {
    if (format_ == Format::kAscii) return fmt::format("{}:{}: {}", file_, line_, what);
    return fmt::format("{}: byte {}: {}", file_, offset_ + pos_, what);
  }

  /// The next value of type t; nullopt at the end of the data (bad_ set for a malformed token).
  std::optional<double> next(const ScalarType& t) {
    if (format_ == Format::kAscii) return next_token(t);
    const auto n = static_cast<std::size_t>(t.bytes);
    if (data_.size() - pos_ < n) return std::nullopt;
    std::array<unsigned char, 8> b{};
    std::memcpy(b.data(), data_.data() + pos_, n);
    pos_ += n;
    if (format_ == Format::kBig) std::reverse(b.begin(), b.begin() + static_cast<long>(n));
    if (!t.integer) {
      if (n == 4) {
        float f;
        std::memcpy(&f, b.data(), 4);
        return f;
      }
      double d;
      std::memcpy(&d, b.data(), 8);
      return d;
    }
    std::uint64_t u = 0;
    for (std::size_t i = n; i-- > 0;) u = (u << 8) | b[i];
    if (t.is_signed && (u >> (8 * n - 1)) != 0) {  // sign-extend
      const auto s = static_cast<std::int64_t>(u | (~std::uint64_t{0} << (8 * n - 1)));
      return static_cast<double>(s);
    }
    return static_cast<double>(u);
  }

  /// ASCII: whether a line ends at byte i. assimp 5.2 ends a line at a carriage return too
  /// (IsLineEnd, assimp/ParsingUtils.h), so a lone '\r' inside a vertex ("0\r0 0") split the item
  /// over two of its lines and its post-processing aborted (fuzz_surface_ply); "\r\n" is one end.
  bool line_end_at(std::size_t i) const {
    return data_[i] == '\n' ||
           (data_[i] == '\r' && (i + 1 >= data_.size() || data_[i + 1] != '\n'));
  }

  /// ASCII: whether another value follows on the current line.
  bool token_follows_on_line() const {
    for (std::size_t i = pos_; i < data_.size() && !line_end_at(i); ++i)
      if (data_[i] != ' ' && data_[i] != '\t' && data_[i] != '\r') return true;
    return false;
  }

  /// Whether an ASCII integer token is written as assimp 5.2 reads it: digits (unsigned types,
  /// strtoul10) or digits after one '+' or '-' (signed, strtol10; assimp/fast_atof.h). Its reader
  /// stops at the first other character and reads the next value from there, so a face "+3 1 6 5"
  /// (a uchar count with a sign, which from_chars takes) became a count 0 and misread items, and
  /// its post-processing aborted the process (fuzz_surface_ply). A decimal point or exponent
  /// ("3.0", "3e0") does the same.
  static bool integer_syntax(std::string_view tok, bool is_signed) {
    if (is_signed && !tok.empty() && (tok[0] == '+' || tok[0] == '-')) tok.remove_prefix(1);
    return !tok.empty() &&
           std::all_of(tok.begin(), tok.end(), [](char c) { return c >= '0' && c <= '9'; });
  }

  /// ASCII values are read as tokens, but assimp 5.2's reader takes one item (a vertex, a face)
  /// a line, and an item spread over lines or sharing one reached its post-processing with
  /// indices it never read (fuzz_surface_ply: SIGBUS in assimp on a face "3 4" followed by a
  /// line "3 0 5 4"). So every value of an item must be on the line of its first.
  std::optional<double> next_token(const ScalarType& t) {
    while (pos_ < data_.size()) {
      const char c = data_[pos_];
      if (line_end_at(pos_)) {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        break;
      }
      ++pos_;
    }
    if (pos_ >= data_.size()) return std::nullopt;
    if (item_line_ == 0) {
      item_line_ = line_;
    } else if (line_ != item_line_) {
      bad_ =
          where(fmt::format("the item begun on line {} goes on to this line (an ASCII PLY "
                            "item, a vertex or a face, is one line)",
                            item_line_));
      return 0.0;
    }
    const std::size_t start = pos_;
    while (pos_ < data_.size() && data_[pos_] != ' ' && data_[pos_] != '\t' &&
           data_[pos_] != '\n' && data_[pos_] != '\r')
      ++pos_;
    const std::string_view tok = data_.substr(start, pos_ - start);
    double v = 0.0;
    const char* b = tok.data();
    if (!tok.empty() && tok[0] == '+') ++b;
    const auto [end, ec] = std::from_chars(b, tok.data() + tok.size(), v);
    if (ec != std::errc() || end != tok.data() + tok.size()) {
      bad_ = where(fmt::format("'{}' is not a number (expected a {} value)", tok, t.name));
      return 0.0;
    }
    if (t.integer) {
      // An n-byte integer type holds -2^(8n-1) .. 2^(8n-1) - 1 (signed) or 0 .. 2^(8n) - 1
      // (Bourke 1994); checked before any cast, which is undefined for a value out of range
      // (fuzz_surface_ply: a face index 3e43).
      const double span = std::ldexp(1.0, 8 * t.bytes);
      const double lo = t.is_signed ? -span / 2.0 : 0.0;
      const double hi = (t.is_signed ? span / 2.0 : span) - 1.0;
      if (!(v >= lo && v <= hi) || v != std::trunc(v)) {
        bad_ = where(
            fmt::format("'{}' does not fit the type {} (expected a whole number from {} to {})",
                        tok, t.name, lo, hi));
      } else if (!integer_syntax(tok, t.is_signed)) {
        bad_ = where(fmt::format(
            "'{}' is not written as a value of type {} (expected {})", tok, t.name,
            t.is_signed ? "digits after an optional sign" : "digits only, with no sign"));
      }
    }
    return v;
  }

  std::string_view data_;
  std::size_t offset_;
  std::size_t pos_ = 0;
  int line_;
  int item_line_ = 0;  // ASCII: the line of the current item's first value (0: none read yet)
  Format format_;
  const std::string& file_;
  std::string bad_;
};

}  // namespace

std::string ply_problem(std::string_view bytes, const std::string& file) {
  // The header: lines up to end_header.
  std::vector<Element> elements;
  std::optional<Format> format;
  std::size_t pos = 0;
  int line = 0;
  bool ended = false;
  std::string unknown;  // the first unknown header keyword
  auto at = [&](int l, const std::string& what) { return fmt::format("{}:{}: {}", file, l, what); };
  constexpr std::size_t kMaxHeader = 1 << 16;
  while (pos < bytes.size() && pos < kMaxHeader) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    std::string_view text = bytes.substr(pos, eol - pos);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    pos = eol + 1;
    ++line;
    const auto w = words(text);
    if (line == 1) {
      if (w.size() != 1 || w[0] != "ply")
        return at(line, "not a PLY file: the first line must be 'ply'");
      continue;
    }
    if (w.empty()) continue;
    const std::string_view key = w[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      // One format line, version 1.0 (Bourke 1994): of "format binary_little_endian 1ply" then
      // "format ascii 1.0" the walk took the last and assimp 5.2 the first, and it read ASCII
      // data as binary and crashed (fuzz_surface_ply: SEGV in its post-processing;
      // tests/fuzz/corpus/ply/segv_two_format_lines.ply).
      if (format) return at(line, "a second 'format' line");
      if (w.size() != 3 || w[2] != "1.0" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        return at(line, "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      format = w[1] == "ascii"                  ? Format::kAscii
               : w[1] == "binary_little_endian" ? Format::kLittle
                                                : Format::kBig;
    } else if (key == "element") {
      Element e;
      e.line = line;
      if (w.size() != 3) return at(line, "expected 'element NAME COUNT'");
      e.name = std::string(w[1]);
      const auto [end, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (ec != std::errc() || end != w[2].data() + w[2].size())
        return at(line, fmt::format("element '{}': count '{}' is not a non-negative integer",
                                    e.name, w[2]));
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) return at(line, "a property before any 'element' line");
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        p.count_type = find_type(w[2]);
        p.type = find_type(w[3]);
        p.name = std::string(w[4]);
        if (!p.count_type || !p.count_type->integer)
          return at(line, fmt::format("list count type '{}' is not an integer type (expected one "
                                      "of char, uchar, short, ushort, int, uint, int8 ... uint32)",
                                      w[2]));
        if (!p.type)
          return at(line, fmt::format("unknown property type '{}' (expected one of {})", w[3],
                                      kTypeList));
      } else if (w.size() >= 2 && w[1] == "list") {
        // "property list NAME" and the like: a list without its two types (fuzz_surface_ply).
        return at(line, "expected 'property list COUNT_TYPE TYPE NAME'");
      } else if (w.size() >= 2 && !find_type(w[1])) {
        return at(line,
                  fmt::format("unknown property type '{}' (expected one of {})", w[1], kTypeList));
      } else if (w.size() == 3) {
        p.type = find_type(w[1]);
        p.name = std::string(w[2]);
      } else {
        return at(line, "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      elements.back().props.push_back(std::move(p));
    } else {
      // Reported once the header is known to end (a header without end_header says so first).
      if (unknown.empty())
        unknown = at(line, fmt::format("unknown header keyword '{}' (expected format, element, "
                                       "property, comment, obj_info or end_header)",
                                       key));
    }
  }
  if (!ended)
    return fmt::format(
        "{}: the PLY header has no 'end_header' line in its first {} KiB; expected "
        "a PLY file (header, end_header, then the data)",
        file, kMaxHeader / 1024);
  if (!unknown.empty()) return unknown;
  if (!format) return at(line, "the header has no 'format' line");
  std::uint64_t vertex_count = 0;
  bool have_vertex = false;
  // An element assimp does not know: a name led by digits gave the count 954,437,176 and a 22 GB
  // allocation (fuzz_surface_ply, tests/fuzz/corpus/ply/oom_element_name_digits.ply); one with
  // items before the vertices made assimp read them from its lines, and abort in its
  // post-processing (PlyCheck.ElementsAssimpDoesNotKnowComeLast).
  const Element* unknown_with_items = nullptr;
  for (const auto& e : elements) {
    if (!assimp_knows(e.name)) {
      if (e.name[0] >= '0' && e.name[0] <= '9')
        return at(e.line,
                  fmt::format("element '{}': a name that begins with a digit (assimp reads the "
                              "count of an element other than vertex, face, tristrips, edge, "
                              "material or TextureFile from its name)",
                              e.name));
      if (e.count > 0 && !unknown_with_items) unknown_with_items = &e;
    } else if (unknown_with_items) {
      return at(unknown_with_items->line,
                fmt::format("element '{}' ({} items) comes before element '{}': assimp reads "
                            "the count of an element other than vertex, face, tristrips, edge, "
                            "material or TextureFile as 0, and so the data after it out of "
                            "place (expected such an element after the others, or none)",
                            unknown_with_items->name, unknown_with_items->count, e.name));
    }
    if (e.count > 0 && e.props.empty())
      return at(e.line,
                fmt::format("element '{}' declares {} items but no properties", e.name, e.count));
    if (e.name == "vertex") {
      if (have_vertex) return at(e.line, "a second 'element vertex'");
      have_vertex = true;
      vertex_count = e.count;
      for (const char* c : {"x", "y", "z"}) {
        bool found = false;
        for (const auto& p : e.props) found = found || (p.name == c && !p.count_type);
        if (!found)
          return at(e.line, fmt::format("element 'vertex' has no scalar property '{}' (expected "
                                        "x, y and z)",
                                        c));
      }
    }
    if (e.name == "face") {
      bool found = false;
      for (const auto& p : e.props) found = found || is_vertex_index_list(e, p);
      if (!found)
        return at(e.line,
                  "element 'face' has no list property 'vertex_indices' (or "
                  "'vertex_index')");
      if (!have_vertex)
        return at(e.line, "element 'face' comes before (or without) 'element vertex'");
    }
  }
  if (!have_vertex) return fmt::format("{}: the header declares no 'element vertex'", file);
  // assimp 5.2 skips a line feed that begins binary data as part of the header's last line, and
  // reads every value one byte out of place (fuzz_surface_ply: abort in its post-processing;
  // tests/fuzz/corpus/ply/abort_binary_data_begin_with_lf.ply); tried with ' ', '\t', '\r', '\0',
  // '\f' as that byte, assimp reads the file as declared.
  if (*format != Format::kAscii && pos < bytes.size() && bytes[pos] == '\n')
    return fmt::format(
        "{}: byte {}: the binary data begin with a line feed (0x0A), which assimp 5.2 skips as "
        "the header's line end, so it would read every value one byte out of place (expected the "
        "first item's bytes right after 'end_header' and its line end)",
        file, pos);
  DataWalker walker(bytes.substr(std::min(pos, bytes.size())), pos, line + 1, *format, file);
  return walker.walk(elements, vertex_count);
}

}  // namespace evtol::geometry
