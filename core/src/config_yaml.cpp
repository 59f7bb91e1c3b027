// The only yaml-cpp include in recede: YAML text -> ConfigNode with positions.
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include <recede/config.hpp>

namespace recede {

class YamlBuilder {
 public:
  explicit YamlBuilder(std::string origin) : origin_(std::move(origin)) {}
  ConfigNode build(const YAML::Node& y, const std::string& path) const {
    const YAML::Mark m = y.Mark();
    SourceMark mark{origin_, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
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
          n.elements_.push_back(build(e, path + "[" + std::to_string(i++) + "]"));
        return n;
      }
      case YAML::NodeType::Map: {
        ConfigNode n = ConfigNode::make_map(mark, path);
        for (const auto& kv : y) {
          if (!kv.first.IsScalar()) {
            const YAML::Mark km = kv.first.Mark();
            throw ConfigError("map keys must be scalars", {origin_, km.line + 1, km.column + 1},
                              path);
          }
          const std::string key = kv.first.Scalar();
          const std::string child = path.empty() ? key : path + "." + key;
          for (const auto& [k, v] : n.items_) {
            if (k == key) {
              const YAML::Mark km = kv.first.Mark();
              throw ConfigError("duplicate key '" + key + "' (first at line " +
                                    std::to_string(v.mark().line) + ")",
                                {origin_, km.line + 1, km.column + 1}, child);
            }
          }
          n.items_.emplace_back(key, build(kv.second, child));
        }
        return n;
      }
    }
    return ConfigNode::make_null(mark, path);
  }

 private:
  std::string origin_;
};

ConfigNode parse_yaml(const std::string& text, const std::string& origin) {
  YAML::Node y;
  try {
    y = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("malformed YAML: " + e.msg, {origin, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                                                   e.mark.column >= 0 ? e.mark.column + 1 : 0});
  }
  return YamlBuilder(origin).build(y, "");
}

ConfigNode load_yaml_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError("cannot open file (does it exist?)", {file.string(), 0, 0});
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_yaml(ss.str(), file.string());
}

namespace {

ConfigNode load_with_extends(const std::filesystem::path& file, std::set<std::string>& stack) {
  const std::string key = std::filesystem::weakly_canonical(file).string();
  if (stack.count(key))
    throw ConfigError("circular 'extends:' chain", {file.string(), 0, 0}, "extends");
  stack.insert(key);
  ConfigNode doc = load_yaml_file(file);
  if (doc.is_null()) doc = ConfigNode::make_map({file.string(), 1, 1}, "");
  if (!doc.is_map()) doc.fail("a config file must be a map of keys");
  ConfigNode result = ConfigNode::make_map(doc.mark(), "");
  if (const ConfigNode* ext = doc.find("extends")) {
    std::vector<const ConfigNode*> bases;
    if (ext->is_sequence()) {
      for (const auto& e : ext->elements()) bases.push_back(&e);
    } else {
      bases.push_back(ext);
    }
    for (const ConfigNode* b : bases) {
      const std::filesystem::path base = b->as_path();
      if (!std::filesystem::exists(base))
        b->fail("extended file '" + base.string() + "' does not exist");
      result.merge_from(load_with_extends(base, stack));
    }
    doc.erase("extends");
  }
  result.merge_from(doc);
  stack.erase(key);
  return result;
}

}  // namespace

ConfigNode load_config(const std::filesystem::path& file,
                       const std::vector<std::string>& overrides) {
  std::set<std::string> stack;
  ConfigNode root = load_with_extends(file, stack);
  for (const std::string& ov : overrides) {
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
        break;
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
  root.set_path("");
  return root;
}

}  // namespace recede
