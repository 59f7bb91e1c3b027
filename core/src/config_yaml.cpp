// The only yaml-cpp include in recede: YAML text -> ConfigNode with positions.
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>
#include <unordered_map>

#include <yaml-cpp/yaml.h>

#include <recede/config.hpp>

namespace recede {

namespace fs = std::filesystem;

/// Converts one document; counts the nodes it visits (aliases expand into shared nodes, so the
/// count, not the text size, bounds the work) and the nesting depth.
class YamlBuilder {
 public:
  explicit YamlBuilder(std::string origin) : origin_(std::move(origin)) {}
  ConfigNode build(const YAML::Node& y, const std::string& path, int depth) {
    const SourceMark mark = mark_of(y.Mark());
    if (++visited_ > kMaxYamlNodes)
      throw ConfigError("the YAML document expands to more than " + std::to_string(kMaxYamlNodes) +
                            " nodes (an alias counts each time it is used)",
                        mark, path);
    if (depth > kMaxYamlDepth)
      throw ConfigError("YAML nested deeper than " + std::to_string(kMaxYamlDepth) + " levels",
                        mark, path);
    switch (y.Type()) {
      case YAML::NodeType::Undefined:
      case YAML::NodeType::Null:
        return ConfigNode::make_null(mark, path);
      case YAML::NodeType::Scalar: {
        ConfigNode n = ConfigNode::make_scalar(y.Scalar(), mark, path);
        n.quoted_ = (y.Tag() == "!");
        return n;
      }
      case YAML::NodeType::Sequence: {
        ConfigNode n = ConfigNode::make_sequence(mark, path);
        std::size_t i = 0;
        for (const auto& e : y)
          n.elements_.push_back(build(e, path + "[" + std::to_string(i++) + "]", depth + 1));
        return n;
      }
      case YAML::NodeType::Map:
        return build_map(y, mark, path, depth);
    }
    return ConfigNode::make_null(mark, path);
  }

 private:
  SourceMark mark_of(const YAML::Mark& m) const {
    return {origin_, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
  }

  /// Keys must be scalars and unique (a hash of the keys seen: linear in the map's size).
  ConfigNode build_map(const YAML::Node& y, const SourceMark& mark, const std::string& path,
                       int depth) {
    ConfigNode n = ConfigNode::make_map(mark, path);
    std::unordered_map<std::string, int> first_line;
    for (const auto& kv : y) {
      if (!kv.first.IsScalar())
        throw ConfigError("map keys must be scalars", mark_of(kv.first.Mark()), path);
      const std::string key = kv.first.Scalar();
      const std::string child = path.empty() ? key : path + "." + key;
      const SourceMark key_mark = mark_of(kv.first.Mark());
      const auto [it, inserted] = first_line.emplace(key, key_mark.line);
      if (!inserted)
        throw ConfigError(
            "duplicate key '" + key + "' (first at line " + std::to_string(it->second) + ")",
            key_mark, child);
      n.items_.emplace_back(key, build(kv.second, child, depth + 1));
    }
    return n;
  }

  std::string origin_;
  std::size_t visited_ = 0;
};

namespace {

/// The position (1-based line and column) of the first NUL byte or byte that is not part of
/// well-formed UTF-8, or line 0 when there is none. A leading UTF-8 byte-order mark is allowed.
SourceMark first_invalid_utf8(const std::string& text, const std::string& origin) {
  int line = 1, column = 1;
  std::size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len != 0 && i + len <= text.size();
    for (std::size_t k = 1; ok && k < len; ++k)
      ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
    if (ok && len == 2) ok = c >= 0xC2;  // no overlong encodings
    if (ok && len == 3) {
      const auto c1 = static_cast<unsigned char>(text[i + 1]);
      ok = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0);  // overlong, surrogates
      ok = ok && !(c == 0xEF && c1 == 0xBB && static_cast<unsigned char>(text[i + 2]) == 0xBF);
    }
    if (ok && len == 4) {
      const auto c1 = static_cast<unsigned char>(text[i + 1]);
      ok = !(c == 0xF0 && c1 < 0x90) && !(c == 0xF4 && c1 >= 0x90) && c <= 0xF4;
    }
    if (!ok || c == 0) return {origin, line, column};
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += len;
  }
  return {origin, 0, 0};
}

}  // namespace

ConfigNode parse_yaml(const std::string& text, const std::string& origin) {
  // YAML is Unicode text: NUL bytes, bytes that are not UTF-8 or a byte-order mark past the start
  // make yaml-cpp guess another encoding (UTF-16/32), so that an emitted config would not read
  // back as the same text.
  if (const SourceMark bad = first_invalid_utf8(text, origin); bad.line != 0)
    throw ConfigError("the file is not UTF-8 text (a NUL byte, a byte that is not UTF-8, or a "
                      "byte-order mark inside the text)",
                      bad);
  YAML::Node y;
  try {
    y = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("malformed YAML: " + e.msg, {origin, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                                                   e.mark.column >= 0 ? e.mark.column + 1 : 0});
  }
  return YamlBuilder(origin).build(y, "", 0);
}

void check_input_file(const fs::path& file, const SourceMark& mark, const std::string& key_path) {
  const SourceMark at = mark.file.empty() ? SourceMark{file.string(), 0, 0} : mark;
  std::string name;  // appended piecewise: GCC 12 warns (-Wrestrict) on "'" + string
  if (!mark.file.empty()) name.append("'").append(file.string()).append("' ");
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec || !fs::exists(st))
    throw ConfigError(name + "cannot open file (does it exist?)", at, key_path);
  if (!fs::is_regular_file(st))
    throw ConfigError(name + "is not a regular file (a device, FIFO or folder is not read)", at,
                      key_path);
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size > kMaxInputFileBytes)
    throw ConfigError(name + "is larger than " + std::to_string(kMaxInputFileBytes >> 20) +
                          " MiB (the limit for input files)",
                      at, key_path);
}

std::string read_input_file(const fs::path& file) {
  check_input_file(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError("cannot open file (does it exist?)", {file.string(), 0, 0});
  std::string text;
  text.resize(static_cast<std::size_t>(fs::file_size(file)));
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw ConfigError("cannot read file", {file.string(), 0, 0});
  return text;
}

ConfigNode load_yaml_file(const fs::path& file) {
  return parse_yaml(read_input_file(file), file.string());
}

namespace {

/// The files named by `extends:` (a path or a list of paths), each checked before it is read.
std::vector<fs::path> extended_files(const ConfigNode& ext) {
  std::vector<const ConfigNode*> nodes;
  if (ext.is_sequence()) {
    for (const auto& e : ext.elements()) nodes.push_back(&e);
  } else {
    nodes.push_back(&ext);
  }
  std::vector<fs::path> files;
  for (const ConfigNode* b : nodes) {
    const fs::path base = b->as_path();
    if (!fs::exists(base)) b->fail("extended file '" + base.string() + "' does not exist");
    check_input_file(base, b->mark(), b->path());
    files.push_back(base);
  }
  return files;
}

ConfigNode load_with_extends(const fs::path& file, std::set<std::string>& stack) {
  const std::string key = fs::weakly_canonical(file).string();
  if (stack.count(key))
    throw ConfigError("circular 'extends:' chain", {file.string(), 0, 0}, "extends");
  if (static_cast<int>(stack.size()) >= kMaxExtendsDepth)
    throw ConfigError("'extends:' chain deeper than " + std::to_string(kMaxExtendsDepth) + " files",
                      {file.string(), 0, 0}, "extends");
  stack.insert(key);
  ConfigNode doc = load_yaml_file(file);
  if (doc.is_null()) doc = ConfigNode::make_map({file.string(), 1, 1}, "");
  if (!doc.is_map()) doc.fail("a config file must be a map of keys");
  ConfigNode result = ConfigNode::make_map(doc.mark(), "");
  if (const ConfigNode* ext = doc.find("extends")) {
    for (const fs::path& base : extended_files(*ext))
      result.merge_from(load_with_extends(base, stack));
    doc.erase("extends");
  }
  result.merge_from(doc);
  stack.erase(key);
  return result;
}

/// Applies one "a.b.c=value" override; missing intermediate maps are created.
void apply_override(ConfigNode& root, const std::string& ov) {
  const auto eq = ov.find('=');
  const std::string origin = "<command line --set " + ov + ">";
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set expects KEY=VALUE (e.g. planner.params.max_time_s=2.0)",
                      {origin, 0, 0});
  const std::string keypath = ov.substr(0, eq);
  ConfigNode value = parse_yaml(ov.substr(eq + 1), origin);
  ConfigNode* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = keypath.find('.', start);
    const std::string part =
        keypath.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ConfigError("empty key in '" + keypath + "'", {origin, 0, 0});
    if (dot == std::string::npos) {
      node->set(part, std::move(value));
      return;
    }
    const ConfigNode* child = node->find(part);
    if (child == nullptr || !child->is_map()) {
      if (child != nullptr && !child->is_null())
        throw ConfigError("cannot set '" + keypath + "': '" + part + "' is not a map",
                          child->mark(), child->path());
      node->set(part, ConfigNode::make_map({origin, 0, 0}, ""));
    }
    node = node->find(part);
    start = dot + 1;
  }
}

}  // namespace

ConfigNode load_config(const fs::path& file, const std::vector<std::string>& overrides) {
  check_input_file(file);
  std::set<std::string> stack;
  ConfigNode root = load_with_extends(file, stack);
  for (const std::string& ov : overrides) apply_override(root, ov);
  root.set_path("");
  return root;
}

}  // namespace recede
