// recede's PLY reader (not assimp's: assimp 5.2's PLY reader loops forever on some corrupt
// headers and aborts on some corrupt face lists). Header first, then each element's rows.
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <utility>

#include <recede/collision/ply.hpp>
#include <recede/error.hpp>

namespace recede::collision {

namespace {

enum class Scalar { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

struct Property {
  std::string name;
  Scalar type = Scalar::kF32;
  Scalar count_type = Scalar::kU8;  ///< list properties: the type of the length
  bool list = false;
};

struct Element {
  std::string name;
  unsigned long long count = 0;
  std::vector<Property> properties;
};

std::size_t size_of(Scalar t) {
  switch (t) {
    case Scalar::kI8:
    case Scalar::kU8:
      return 1;
    case Scalar::kI16:
    case Scalar::kU16:
      return 2;
    case Scalar::kI32:
    case Scalar::kU32:
    case Scalar::kF32:
      return 4;
    case Scalar::kF64:
      return 8;
  }
  return 8;
}

class PlyParser {
 public:
  PlyParser(const std::string& text, const std::filesystem::path& file)
      : text_(text), file_(file) {}

  TriangleMesh parse() {
    read_header();
    TriangleMesh mesh;
    bool have_vertices = false;
    for (const Element& e : elements_) {
      have_vertices = have_vertices || e.name == "vertex";
      read_element(e, mesh);
    }
    if (!have_vertices) bad("no vertex element");
    return mesh;
  }

 private:
  [[noreturn]] void bad(const std::string& what, int line = 0) const {
    throw ConfigError("PLY: " + what, {file_.string(), line, 0});
  }

  Scalar scalar(const std::string& t) const {
    static const std::pair<const char*, Scalar> kNames[] = {
        {"char", Scalar::kI8},    {"int8", Scalar::kI8},     {"uchar", Scalar::kU8},
        {"uint8", Scalar::kU8},   {"short", Scalar::kI16},   {"int16", Scalar::kI16},
        {"ushort", Scalar::kU16}, {"uint16", Scalar::kU16},  {"int", Scalar::kI32},
        {"int32", Scalar::kI32},  {"uint", Scalar::kU32},    {"uint32", Scalar::kU32},
        {"float", Scalar::kF32},  {"float32", Scalar::kF32}, {"double", Scalar::kF64},
        {"float64", Scalar::kF64}};
    for (const auto& [name, type] : kNames)
      if (t == name) return type;
    bad("unknown property type '" + t + "'", line_);
  }

  std::string next_line() {
    if (pos_ >= text_.size()) bad("no 'end_header' line (truncated or corrupt header)", line_);
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    std::string l = text_.substr(pos_, end - pos_);
    if (!l.empty() && l.back() == '\r') l.pop_back();
    pos_ = end + 1;
    ++line_;
    return l;
  }

  void read_header() {
    if (next_line() != "ply") bad("not a PLY file (the first line must be 'ply')", line_);
    while (true) {
      std::istringstream l(next_line());
      std::string key;
      if (!(l >> key)) continue;
      if (key == "end_header") break;
      if (key == "comment" || key == "obj_info") continue;
      if (key == "format") {
        std::string f;
        l >> f;
        format_ = f == "ascii"                  ? 0
                  : f == "binary_little_endian" ? 1
                  : f == "binary_big_endian"    ? 2
                                                : -2;
        if (format_ == -2) bad("unknown format '" + f + "'", line_);
      } else if (key == "element") {
        Element e;
        long long n = -1;
        if (!(l >> e.name >> n) || n < 0) bad("malformed 'element' line", line_);
        e.count = static_cast<unsigned long long>(n);
        elements_.push_back(std::move(e));
      } else if (key == "property") {
        read_property(l);
      } else {
        bad("unknown header keyword '" + key + "'", line_);
      }
    }
    if (format_ < 0) bad("no 'format' line");
    if (pos_ > text_.size()) pos_ = text_.size();
    ++line_;  // ASCII data: the line being read
    swap_ = (format_ == 2) != (std::endian::native == std::endian::big);
  }

  void read_property(std::istringstream& l) {
    if (elements_.empty()) bad("'property' before any 'element'", line_);
    Property p;
    std::string type;
    if (!(l >> type)) bad("malformed 'property' line", line_);
    if (type == "list") {
      std::string count_type;
      if (!(l >> count_type >> type)) bad("malformed list property", line_);
      p.list = true;
      p.count_type = scalar(count_type);
    }
    p.type = scalar(type);
    if (!(l >> p.name)) bad("property without a name", line_);
    elements_.back().properties.push_back(std::move(p));
  }

  int data_line() const { return format_ == 0 ? line_ : 0; }

  // A binary element without lists has a fixed row size: its count must fit the remaining data
  // (checked before reading, so a huge count fails at once).
  void check_binary_size(const Element& e) const {
    std::size_t row = 0;
    for (const Property& p : e.properties) {
      if (p.list) return;
      row += size_of(p.type);
    }
    if (row > 0 && e.count > (text_.size() - pos_) / row)
      bad("binary data is shorter than its header says (element '" + e.name + "')");
  }

  double read_ascii() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_])))
      if (text_[pos_++] == '\n') ++line_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    if (start == pos_) bad("data ends early", line_);
    const std::string token = text_.substr(start, pos_ - start);
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size()) bad("not a number: '" + token + "'", line_);
    return v;
  }

  double read(Scalar t) {
    if (format_ == 0) return read_ascii();
    const std::size_t n = size_of(t);
    if (pos_ + n > text_.size()) bad("binary data ends early");
    unsigned char b[8];
    std::memcpy(b, text_.data() + pos_, n);
    pos_ += n;
    if (swap_)
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    auto as = [&](auto v) {
      std::memcpy(&v, b, sizeof v);
      return static_cast<double>(v);
    };
    switch (t) {
      case Scalar::kI8:
        return as(std::int8_t{});
      case Scalar::kU8:
        return as(std::uint8_t{});
      case Scalar::kI16:
        return as(std::int16_t{});
      case Scalar::kU16:
        return as(std::uint16_t{});
      case Scalar::kI32:
        return as(std::int32_t{});
      case Scalar::kU32:
        return as(std::uint32_t{});
      case Scalar::kF32:
        return as(float{});
      case Scalar::kF64:
        return as(double{});
    }
    return 0.0;
  }

  // One element's rows: vertices (x, y, z) and faces (fan-triangulated polygons); any other
  // element is read and dropped.
  void read_element(const Element& e, TriangleMesh& mesh) {
    if (e.properties.empty()) return;  // its rows hold nothing (a huge count must not loop)
    if (format_ != 0) check_binary_size(e);
    const bool vertex = e.name == "vertex", face = e.name == "face";
    int ix = -1, iy = -1, iz = -1;
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (p.list) continue;
      if (p.name == "x") ix = static_cast<int>(k);
      if (p.name == "y") iy = static_cast<int>(k);
      if (p.name == "z") iz = static_cast<int>(k);
    }
    if (vertex && (ix < 0 || iy < 0 || iz < 0)) bad("vertex element lacks x, y or z");
    std::vector<double> row(e.properties.size());
    std::vector<long long> polygon;
    for (unsigned long long r = 0; r < e.count; ++r) {
      polygon.clear();
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (!p.list) {
          row[k] = read(p.type);
          continue;
        }
        const double n = read(p.count_type);
        if (!(n >= 0) || n != std::floor(n) || n > 1e6) bad("bad list length", data_line());
        const bool indices = face && (p.name == "vertex_indices" || p.name == "vertex_index");
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
          const double v = read(p.type);
          if (!indices) continue;
          if (!(v >= 0) || v != std::floor(v) || v >= static_cast<double>(mesh.vertices.size()))
            bad("face " + std::to_string(r) + " has an invalid vertex index", data_line());
          polygon.push_back(static_cast<long long>(v));
        }
      }
      if (vertex) {
        const Eigen::Vector3d v(row[static_cast<std::size_t>(ix)],
                                row[static_cast<std::size_t>(iy)],
                                row[static_cast<std::size_t>(iz)]);
        if (!v.allFinite()) bad("vertex " + std::to_string(r) + " is not finite", data_line());
        mesh.vertices.push_back(v);
      }
      for (std::size_t k = 2; k < polygon.size(); ++k)
        mesh.triangles.push_back({static_cast<int>(polygon[0]), static_cast<int>(polygon[k - 1]),
                                  static_cast<int>(polygon[k])});
    }
  }

  const std::string& text_;
  const std::filesystem::path& file_;
  std::size_t pos_ = 0;
  int line_ = 0;     ///< line being read (1-based; ASCII data lines counted too)
  int format_ = -1;  ///< 0 ascii, 1 little endian, 2 big endian
  bool swap_ = false;
  std::vector<Element> elements_;
};

}  // namespace

TriangleMesh read_ply(const std::string& text, const std::filesystem::path& file) {
  return PlyParser(text, file).parse();
}

}  // namespace recede::collision
