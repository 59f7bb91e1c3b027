// ConfigNode methods (no yaml-cpp here; parsing is in config_yaml.cpp).
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <utility>

#include <recede/config.hpp>

namespace recede {

ConfigNode ConfigNode::make_scalar(std::string value, SourceMark mark, std::string path) {
  ConfigNode n;
  n.type_ = Type::kScalar;
  n.scalar_ = std::move(value);
  n.mark_ = std::move(mark);
  n.path_ = std::move(path);
  return n;
}
ConfigNode ConfigNode::make_sequence(SourceMark mark, std::string path) {
  ConfigNode n;
  n.type_ = Type::kSequence;
  n.mark_ = std::move(mark);
  n.path_ = std::move(path);
  return n;
}
ConfigNode ConfigNode::make_map(SourceMark mark, std::string path) {
  ConfigNode n;
  n.type_ = Type::kMap;
  n.mark_ = std::move(mark);
  n.path_ = std::move(path);
  return n;
}
ConfigNode ConfigNode::make_null(SourceMark mark, std::string path) {
  ConfigNode n;
  n.mark_ = std::move(mark);
  n.path_ = std::move(path);
  return n;
}

void ConfigNode::fail(const std::string& message) const {
  throw ConfigError(message, mark_, path_);
}

namespace {
const char* type_name(ConfigNode::Type t) {
  switch (t) {
    case ConfigNode::Type::kNull:
      return "null";
    case ConfigNode::Type::kScalar:
      return "a scalar";
    case ConfigNode::Type::kSequence:
      return "a sequence";
    case ConfigNode::Type::kMap:
      return "a map";
  }
  return "?";
}
std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}
}  // namespace

bool ConfigNode::has(std::string_view key) const { return find(key) != nullptr; }

const ConfigNode* ConfigNode::find(std::string_view key) const {
  if (type_ != Type::kMap) return nullptr;
  for (const auto& [k, v] : items_)
    if (k == key) return &v;
  return nullptr;
}

ConfigNode* ConfigNode::find(std::string_view key) {
  return const_cast<ConfigNode*>(std::as_const(*this).find(key));  // NOLINT: same object
}

const ConfigNode& ConfigNode::at(std::string_view key) const {
  if (type_ != Type::kMap)
    fail("expected a map containing '" + std::string(key) + "', got " + type_name(type_));
  const ConfigNode* n = find(key);
  if (n == nullptr)
    throw ConfigError("missing required key '" + std::string(key) + "'", mark_,
                      child_path(path_, std::string(key)));
  return *n;
}

const std::vector<std::pair<std::string, ConfigNode>>& ConfigNode::items() const {
  if (type_ != Type::kMap && type_ != Type::kNull)
    fail(std::string("expected a map, got ") + type_name(type_));
  return items_;
}

ConfigNode& ConfigNode::set(const std::string& key, ConfigNode value) {
  if (type_ == Type::kNull) type_ = Type::kMap;
  if (type_ != Type::kMap) fail("cannot set key '" + key + "' on " + type_name(type_));
  value.set_path(child_path(path_, key));
  for (auto& [k, v] : items_) {
    if (k == key) {
      v = std::move(value);
      return v;
    }
  }
  items_.emplace_back(key, std::move(value));
  return items_.back().second;
}

bool ConfigNode::erase(std::string_view key) {
  auto it =
      std::find_if(items_.begin(), items_.end(), [&](const auto& kv) { return kv.first == key; });
  if (it == items_.end()) return false;
  items_.erase(it);
  return true;
}

void ConfigNode::require_keys_in(const std::vector<std::string>& allowed,
                                 std::string_view what) const {
  if (type_ == Type::kNull) return;
  if (type_ != Type::kMap)
    fail(std::string("expected a map for ") + std::string(what) + ", got " + type_name(type_));
  for (const auto& [k, v] : items_) {
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    std::string msg = "unknown key '" + k + "' in " + std::string(what);
    const std::string guess = closest_match(k, allowed);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    msg += " (allowed: " + list + ")";
    throw ConfigError(msg, v.mark_, v.path_);
  }
}

const std::vector<ConfigNode>& ConfigNode::elements() const {
  if (type_ != Type::kSequence && type_ != Type::kNull)
    fail(std::string("expected a sequence, got ") + type_name(type_));
  return elements_;
}

void ConfigNode::push_back(ConfigNode value) {
  if (type_ == Type::kNull) type_ = Type::kSequence;
  if (type_ != Type::kSequence) fail("cannot append to " + std::string(type_name(type_)));
  value.set_path(path_ + "[" + std::to_string(elements_.size()) + "]");
  elements_.push_back(std::move(value));
}

std::size_t ConfigNode::size() const noexcept {
  return type_ == Type::kSequence ? elements_.size() : type_ == Type::kMap ? items_.size() : 0;
}

const std::string& ConfigNode::scalar() const {
  if (type_ != Type::kScalar) fail(std::string("expected a scalar value, got ") + type_name(type_));
  return scalar_;
}

double ConfigNode::as_double() const {
  const std::string& s = scalar();
  std::string t = s;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  if (t == ".nan" || t == "nan" || t == ".inf" || t == "-.inf" || t == "+.inf" || t == "inf" ||
      t == "-inf")
    fail("expected a finite number, got '" + s + "'");
  if (quoted_) fail("expected a number, got the string \"" + s + "\"");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
    fail("expected a finite number, got '" + s + "'");
  return v;
}

std::int64_t ConfigNode::as_int() const {
  const std::string& s = scalar();
  if (quoted_) fail("expected an integer, got the string \"" + s + "\"");
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    fail("expected an integer, got '" + s + "'");
  return v;
}

bool ConfigNode::as_bool() const {
  const std::string& s = scalar();
  if (!quoted_) {
    if (s == "true" || s == "True" || s == "TRUE" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "False" || s == "FALSE" || s == "no" || s == "off") return false;
  }
  fail("expected true or false, got '" + s + "'");
}

std::vector<double> ConfigNode::as_double_vector() const {
  if (type_ != Type::kSequence)
    fail(std::string("expected a sequence of numbers, got ") + type_name(type_));
  std::vector<double> v;
  v.reserve(elements_.size());
  for (const auto& e : elements_) v.push_back(e.as_double());
  return v;
}

std::vector<std::string> ConfigNode::as_string_vector() const {
  if (type_ != Type::kSequence)
    fail(std::string("expected a sequence of strings, got ") + type_name(type_));
  std::vector<std::string> v;
  for (const auto& e : elements_) v.push_back(e.scalar());
  return v;
}

std::filesystem::path ConfigNode::as_path() const {
  std::filesystem::path p(scalar());
  if (p.empty()) fail("expected a path, got an empty string");
  if (p.is_absolute()) return p;
  if (!mark_.file.empty() && mark_.file.front() != '<')
    return std::filesystem::absolute(std::filesystem::path(mark_.file).parent_path() / p)
        .lexically_normal();
  return std::filesystem::absolute(p).lexically_normal();
}

void ConfigNode::merge_from(const ConfigNode& other) {
  if (type_ == Type::kMap && other.type_ == Type::kMap) {
    // An index of this map's keys keeps the merge linear in the sizes of both maps.
    std::unordered_map<std::string, std::size_t> index;
    index.reserve(items_.size() + other.items_.size());
    for (std::size_t i = 0; i < items_.size(); ++i) index.emplace(items_[i].first, i);
    for (const auto& [k, v] : other.items_) {
      if (const auto it = index.find(k); it != index.end()) {
        items_[it->second].second.merge_from(v);
        continue;
      }
      index.emplace(k, items_.size());
      items_.emplace_back(k, v);
      items_.back().second.set_path(child_path(path_, k));
    }
    return;
  }
  const std::string keep = path_;
  *this = other;
  set_path(keep);
}

void ConfigNode::set_path(const std::string& path) {
  path_ = path;
  for (std::size_t i = 0; i < elements_.size(); ++i)
    elements_[i].set_path(path + "[" + std::to_string(i) + "]");
  for (auto& [k, v] : items_) v.set_path(child_path(path, k));
}

namespace {
// A scalar is written plain only when it is made of characters that YAML reads the same in every
// context (block, flow, key); everything else is double-quoted, so the text always reads back.
bool needs_quotes(const std::string& s) {
  if (s.empty()) return true;
  static const std::string plain_punct = "_.+-/";
  const bool all_plain = std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 ||
           plain_punct.find(c) != std::string::npos;
  });
  if (!all_plain) return true;
  if (s == "-") return true;  // a sequence entry
  if (s.rfind("---", 0) == 0 || s.rfind("...", 0) == 0) return true;  // document markers
  static const std::array<std::string_view, 4> nulls = {"null", "Null", "NULL", "~"};
  return std::find(nulls.begin(), nulls.end(), s) != nulls.end();
}
// Code points YAML treats as line breaks or byte-order marks, the C1 controls, and what is not
// UTF-8 text (surrogates and values past U+10FFFF, which YAML escapes can produce): escaped.
bool needs_escape(char32_t c) {
  return c < 0x20 || c == 0x7f || (c >= 0x80 && c <= 0x9f) || c == 0x2028 || c == 0x2029 ||
         c == 0xfeff || (c >= 0xd800 && c <= 0xdfff) || c > 0x10ffff;
}
constexpr char32_t kInvalidUtf8 = 0xffffffff;
// Decodes the UTF-8 sequence at s[i] (config text is checked to be UTF-8); an invalid byte is
// kInvalidUtf8 with length 1.
std::pair<char32_t, std::size_t> utf8_at(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char lead = b(i);
  const std::size_t n = lead < 0x80         ? 1
                        : (lead >> 5) == 6  ? 2
                        : (lead >> 4) == 14 ? 3
                        : (lead >> 3) == 30 ? 4
                                            : 0;
  if (n == 0 || i + n > s.size()) return {kInvalidUtf8, 1};
  char32_t c = n == 1 ? lead : lead & (0x7f >> n);
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xc0) != 0x80) return {kInvalidUtf8, 1};
    c = (c << 6) | (b(i + k) & 0x3f);
  }
  return {c, n};
}
std::string quote(const std::string& s) {
  static const char* hex = "0123456789abcdef";
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size();) {
    const auto [c, n] = utf8_at(s, i);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == kInvalidUtf8) {
      // yaml-cpp reads the escapes \_ and \N as the single bytes 0xa0 and 0x85 (not UTF-8):
      // written back the same way; any other such byte cannot come from YAML text.
      const auto u = static_cast<unsigned char>(s[i]);
      if (u == 0xa0) {
        out += "\\_";
      } else if (u == 0x85) {
        out += "\\N";
      } else {
        out += s[i];
      }
    } else if (needs_escape(c)) {
      const bool wide = c > 0xffff;
      out += wide ? "\\U" : "\\u";
      for (int shift = wide ? 28 : 12; shift >= 0; shift -= 4) out += hex[(c >> shift) & 15];
    } else {
      out.append(s, i, n);
    }
    i += n;
  }
  return out + "\"";
}
std::string scalar_text(const ConfigNode& n, bool quoted) {
  return (quoted || needs_quotes(n.scalar())) ? quote(n.scalar()) : n.scalar();
}
bool is_flow_sequence(const std::vector<ConfigNode>& e) {
  return std::all_of(e.begin(), e.end(), [](const ConfigNode& x) { return x.is_scalar(); });
}
}  // namespace

std::string ConfigNode::to_yaml(int indent) const {
  std::ostringstream os;
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  auto inline_value = [&](const ConfigNode& v) -> std::string {
    if (v.is_null()) return "null";
    if (v.is_scalar()) return scalar_text(v, v.quoted_);
    if (v.is_sequence() && is_flow_sequence(v.elements_)) {
      std::string s = "[";
      for (std::size_t i = 0; i < v.elements_.size(); ++i)
        s += (i ? ", " : "") + scalar_text(v.elements_[i], v.elements_[i].quoted_);
      return s + "]";
    }
    if (v.size() == 0) return v.is_map() ? "{}" : "[]";
    return "";
  };
  if (type_ == Type::kMap && !items_.empty()) {
    for (const auto& [k, v] : items_) {
      const std::string iv = inline_value(v);
      const std::string key = needs_quotes(k) ? quote(k) : k;
      // YAML limits implicit keys to 1024 characters; a longer one is written as an explicit key.
      if (key.size() > 1000) {
        os << pad << "? " << key << "\n" << pad << ":";
      } else {
        os << pad << key << ":";
      }
      if (!iv.empty()) {
        os << " " << iv << "\n";
      } else {
        os << "\n" << v.to_yaml(indent + 2);
      }
    }
  } else if (type_ == Type::kSequence && !elements_.empty()) {
    for (const auto& v : elements_) {
      const std::string iv = inline_value(v);
      if (!iv.empty()) {
        os << pad << "- " << iv << "\n";
      } else {
        std::string body = v.to_yaml(indent + 2);
        body.replace(static_cast<std::size_t>(indent), 2, "- ");
        os << body;
      }
    }
  } else {
    os << pad << inline_value(*this) << "\n";
  }
  return os.str();
}

std::string closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    std::vector<std::size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j) {
        const std::size_t sub =
            prev[j - 1] + (std::tolower(word[i - 1]) == std::tolower(c[j - 1]) ? 0 : 1);
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      }
      std::swap(prev, cur);
    }
    std::size_t d = prev[c.size()];
    // A word that is a prefix of a candidate ("resolution" -> "resolution_rad") is a close match.
    if (word.size() >= 3 && c.size() > word.size() && c.compare(0, word.size(), word) == 0)
      d = std::min<std::size_t>(d, 1);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= limit ? best : std::string();
}

}  // namespace recede
