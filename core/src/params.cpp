#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <recede/params.hpp>

namespace recede {

const char* to_string(ParamType type) noexcept {
  switch (type) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kReal:
      return "real";
    case ParamType::kString:
      return "string";
    case ParamType::kPath:
      return "path";
    case ParamType::kRealVector:
      return "real[]";
    case ParamType::kChoice:
      return "choice";
    case ParamType::kNode:
      return "yaml";
  }
  return "?";
}

namespace {
std::string num(double v) {  // shortest text that reads back to the same double
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
}  // namespace

ParamSchema& ParamSchema::add(ParamSpec spec) {
  if (find(spec.name) != nullptr || removed_message(spec.name) != nullptr)
    throw std::logic_error("parameter '" + spec.name + "' declared twice");
  specs_.push_back(std::move(spec));
  return *this;
}
ParamSchema& ParamSchema::real(std::string name, double def, std::string unit, double min,
                               double max, std::string doc) {
  ParamSpec s{std::move(name), ParamType::kReal, num(def), std::move(unit), min, max, {},
              std::move(doc)};
  return add(std::move(s));
}
ParamSchema& ParamSchema::integer(std::string name, std::int64_t def, double min, double max,
                                  std::string doc) {
  ParamSpec s{std::move(name), ParamType::kInt, std::to_string(def), "", min, max, {},
              std::move(doc)};
  return add(std::move(s));
}
ParamSchema& ParamSchema::boolean(std::string name, bool def, std::string doc) {
  ParamSpec s{std::move(name), ParamType::kBool, def ? "true" : "false", "", 0, 0, {},
              std::move(doc)};
  s.min = -std::numeric_limits<double>::infinity();
  s.max = std::numeric_limits<double>::infinity();
  return add(std::move(s));
}
ParamSchema& ParamSchema::string(std::string name, std::string def, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kString;
  s.default_value = std::move(def);
  s.doc = std::move(doc);
  return add(std::move(s));
}
ParamSchema& ParamSchema::path(std::string name, std::string def, std::string doc, bool required) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kPath;
  s.default_value = std::move(def);
  s.doc = std::move(doc);
  s.required = required;
  return add(std::move(s));
}
ParamSchema& ParamSchema::choice(std::string name, std::string def,
                                 std::vector<std::string> choices, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kChoice;
  s.default_value = std::move(def);
  s.choices = std::move(choices);
  s.doc = std::move(doc);
  return add(std::move(s));
}
ParamSchema& ParamSchema::reals(std::string name, std::string def_yaml, std::string unit,
                                double min, double max, std::string doc, int length) {
  ParamSpec s{
      std::move(name), ParamType::kRealVector, std::move(def_yaml), std::move(unit), min, max, {},
      std::move(doc)};
  s.length = length;
  return add(std::move(s));
}
ParamSchema& ParamSchema::node(std::string name, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kNode;
  s.default_value = "{}";
  s.doc = std::move(doc);
  return add(std::move(s));
}

const ParamSpec* ParamSchema::find(std::string_view name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

ParamSchema& ParamSchema::removed(std::string name, std::string message) {
  if (find(name) != nullptr || removed_message(name) != nullptr)
    throw std::logic_error("parameter '" + name + "' declared twice");
  removed_.emplace_back(std::move(name), std::move(message));
  return *this;
}

const std::string* ParamSchema::removed_message(std::string_view name) const {
  for (const auto& [n, message] : removed_)
    if (n == name) return &message;
  return nullptr;
}

const Params::Entry& Params::entry(std::string_view name) const {
  auto it = values_.find(name);
  if (it == values_.end())
    throw std::logic_error("plugin '" + plugin_ + "' read undeclared parameter '" +
                           std::string(name) + "'");
  return it->second;
}

namespace {
template <class T>
const T& get_as(const ParamValue& v, std::string_view name, const std::string& plugin) {
  if (const T* p = std::get_if<T>(&v)) return *p;
  throw std::logic_error("plugin '" + plugin + "' read parameter '" + std::string(name) +
                         "' with the wrong type");
}
}  // namespace

bool Params::get_bool(std::string_view n) const { return get_as<bool>(entry(n).value, n, plugin_); }
std::int64_t Params::get_int(std::string_view n) const {
  return get_as<std::int64_t>(entry(n).value, n, plugin_);
}
double Params::get_real(std::string_view n) const {
  const ParamValue& v = entry(n).value;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return get_as<double>(v, n, plugin_);
}
const std::string& Params::get_string(std::string_view n) const {
  return get_as<std::string>(entry(n).value, n, plugin_);
}
std::filesystem::path Params::get_path(std::string_view n) const { return get_string(n); }
const std::vector<double>& Params::get_reals(std::string_view n) const {
  return get_as<std::vector<double>>(entry(n).value, n, plugin_);
}
const ConfigNode& Params::get_node(std::string_view n) const {
  return get_as<ConfigNode>(entry(n).value, n, plugin_);
}
bool Params::was_set(std::string_view n) const { return entry(n).set; }
const SourceMark& Params::mark(std::string_view n) const { return entry(n).mark; }
void Params::fail(std::string_view n, const std::string& message) const {
  const Entry& e = entry(n);
  throw ConfigError("plugin '" + plugin_ + "', parameter '" + std::string(n) + "': " + message,
                    e.mark, e.path);
}

ConfigNode Params::to_node() const {
  ConfigNode out = ConfigNode::make_map({}, "");
  for (const auto& [name, e] : values_) {
    const SourceMark m = e.mark;
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, bool>) {
            out.set(name, ConfigNode::make_scalar(v ? "true" : "false", m, ""));
          } else if constexpr (std::is_same_v<T, std::int64_t>) {
            out.set(name, ConfigNode::make_scalar(std::to_string(v), m, ""));
          } else if constexpr (std::is_same_v<T, double>) {
            out.set(name, ConfigNode::make_scalar(num(v), m, ""));
          } else if constexpr (std::is_same_v<T, std::string>) {
            out.set(name, ConfigNode::make_scalar(v, m, ""));
          } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            ConfigNode s = ConfigNode::make_sequence(m, "");
            for (double x : v) s.push_back(ConfigNode::make_scalar(num(x), m, ""));
            out.set(name, std::move(s));
          } else {
            out.set(name, v);
          }
        },
        e.value);
  }
  return out;
}

namespace {

void check_range(const ParamSpec& s, double v, const ConfigNode& at, const std::string& plugin) {
  if (v < s.min || v > s.max) {
    at.fail("plugin '" + plugin + "', parameter '" + s.name + "': value " + num(v) +
            " is out of range [" + num(s.min) + ", " + num(s.max) + "]" +
            (s.unit.empty() ? "" : " " + s.unit));
  }
}

ParamValue convert(const ParamSpec& s, const ConfigNode& n, const std::string& plugin) {
  const std::string where = "plugin '" + plugin + "', parameter '" + s.name + "': ";
  try {
    switch (s.type) {
      case ParamType::kBool:
        return n.as_bool();
      case ParamType::kInt: {
        const std::int64_t v = n.as_int();
        check_range(s, static_cast<double>(v), n, plugin);
        return v;
      }
      case ParamType::kReal: {
        const double v = n.as_double();
        check_range(s, v, n, plugin);
        return v;
      }
      case ParamType::kString:
        return n.scalar();
      case ParamType::kPath:  // an empty string means "not set"
        return n.scalar().empty() ? std::string() : n.as_path().string();
      case ParamType::kChoice: {
        const std::string v = n.scalar();
        for (const auto& c : s.choices)
          if (c == v) return v;
        std::string list;
        for (const auto& c : s.choices) list += (list.empty() ? "" : ", ") + c;
        const std::string guess = closest_match(v, s.choices);
        n.fail(where + "'" + v + "' is not one of: " + list +
               (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
      }
      case ParamType::kRealVector: {
        std::vector<double> v = n.as_double_vector();
        if (s.length > 0 && static_cast<int>(v.size()) != s.length)
          n.fail(where + "expected " + std::to_string(s.length) + " numbers, got " +
                 std::to_string(v.size()));
        for (double x : v) check_range(s, x, n, plugin);
        return v;
      }
      case ParamType::kNode: {
        if (!n.is_map() && !n.is_null()) n.fail(where + "expected a map");
        return n;
      }
    }
  } catch (const ConfigError& e) {
    if (e.detail().rfind("plugin '", 0) == 0) throw;
    throw ConfigError(where + e.detail(), e.mark(), e.key_path());
  }
  throw std::logic_error("unhandled parameter type");
}

}  // namespace

Params validate_params(const ParamSchema& schema, const ConfigNode& params,
                       std::string_view plugin_name) {
  Params out;
  out.plugin_ = std::string(plugin_name);
  if (!params.is_null() && !params.is_map())
    params.fail("parameters of plugin '" + out.plugin_ + "' must be a map");
  std::vector<std::string> names;
  for (const auto& s : schema.specs()) names.push_back(s.name);
  for (const auto& [k, v] : params.items()) {
    if (schema.find(k) != nullptr) continue;
    if (const std::string* why = schema.removed_message(k))
      throw ConfigError("plugin '" + out.plugin_ + "' no longer has parameter '" + k +
                            "': it was removed; " + *why,
                        v.mark(), v.path());
    std::string msg = "plugin '" + out.plugin_ + "' has no parameter '" + k + "'";
    const std::string guess = closest_match(k, names);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
    if (names.empty()) msg += " (it takes no parameters)";
    throw ConfigError(msg, v.mark(), v.path());
  }
  for (const auto& s : schema.specs()) {
    const ConfigNode* given = params.find(s.name);
    Params::Entry e;
    if (given != nullptr && !given->is_null()) {
      e.value = convert(s, *given, out.plugin_);
      e.mark = given->mark();
      e.path = given->path();
      e.set = true;
    } else {
      if (s.required) {
        throw ConfigError(
            "plugin '" + out.plugin_ + "' requires parameter '" + s.name + "' (" + s.doc + ")",
            params.mark(), params.path().empty() ? s.name : params.path() + "." + s.name);
      }
      const std::string origin = "<default of " + out.plugin_ + "." + s.name + ">";
      ConfigNode def = s.default_value.empty() && s.type != ParamType::kString ? ConfigNode()
                       : (s.type == ParamType::kString || s.type == ParamType::kPath)
                           ? ConfigNode::make_scalar(s.default_value, {origin, 0, 0}, s.name)
                           : parse_yaml(s.default_value, origin);
      if (def.is_null() && s.type != ParamType::kNode) {
        e.value =
            s.type == ParamType::kPath ? ParamValue(std::string()) : ParamValue(std::string());
      } else if (s.type == ParamType::kPath) {
        e.value = s.default_value;  // defaults are taken as given (relative to the current folder)
      } else {
        e.value = convert(s, def, out.plugin_);
      }
      e.mark = params.mark();
      e.path = params.path().empty() ? s.name : params.path() + "." + s.name;
    }
    out.values_.emplace(s.name, std::move(e));
  }
  return out;
}

}  // namespace recede
