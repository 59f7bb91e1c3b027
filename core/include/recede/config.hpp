#pragma once
// ConfigNode: recede's own YAML-like value tree. Every node remembers where it came from (file,
// line, column) and its key path ("planner.params.max_time_s"), so any error can name both.
// Plugins only ever see ConfigNode, never a yaml-cpp type (yaml-cpp stays out of the ABI).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <recede/error.hpp>

namespace recede {

class ConfigNode final {
 public:
  enum class Type { kNull, kScalar, kSequence, kMap };

  ConfigNode() = default;  // a null node
  static ConfigNode make_scalar(std::string value, SourceMark mark, std::string path);
  static ConfigNode make_sequence(SourceMark mark, std::string path);
  static ConfigNode make_map(SourceMark mark, std::string path);
  static ConfigNode make_null(SourceMark mark, std::string path);

  Type type() const noexcept { return type_; }
  bool is_null() const noexcept { return type_ == Type::kNull; }
  bool is_scalar() const noexcept { return type_ == Type::kScalar; }
  bool is_sequence() const noexcept { return type_ == Type::kSequence; }
  bool is_map() const noexcept { return type_ == Type::kMap; }
  const SourceMark& mark() const noexcept { return mark_; }
  /// Dotted key path from the document root ("" for the root; sequence items as "a.b[2]").
  const std::string& path() const noexcept { return path_; }

  // --- maps ---
  bool has(std::string_view key) const;
  /// The child or nullptr.
  const ConfigNode* find(std::string_view key) const;
  ConfigNode* find(std::string_view key);
  /// The child; throws ConfigError "missing required key" naming this node's position.
  const ConfigNode& at(std::string_view key) const;
  const std::vector<std::pair<std::string, ConfigNode>>& items() const;
  /// Inserts or replaces a child (this node becomes a map if it was null).
  ConfigNode& set(const std::string& key, ConfigNode value);
  bool erase(std::string_view key);
  /// Throws ConfigError for the first key not in `allowed`, with a "did you mean" suggestion.
  void require_keys_in(const std::vector<std::string>& allowed, std::string_view what) const;

  // --- sequences ---
  const std::vector<ConfigNode>& elements() const;
  void push_back(ConfigNode value);
  std::size_t size() const noexcept;

  // --- scalars; each throws ConfigError naming position and key on a type mismatch ---
  const std::string& scalar() const;
  std::string as_string() const { return scalar(); }
  /// A finite real number (NaN and infinity are rejected).
  double as_double() const;
  std::int64_t as_int() const;
  bool as_bool() const;
  std::vector<double> as_double_vector() const;
  std::vector<std::string> as_string_vector() const;
  /// A path; relative paths resolve against the folder of the file this value came from
  /// (the current directory for command-line values).
  std::filesystem::path as_path() const;

  /// ConfigError at this node's position for this node's key path.
  [[noreturn]] void fail(const std::string& message) const;

  /// Deep merge: maps merge key by key (other wins), everything else is replaced by other.
  void merge_from(const ConfigNode& other);
  /// Re-roots key paths below `path` (used after merging or for sub-documents).
  void set_path(const std::string& path);
  /// Emits YAML (block style, strings quoted when needed).
  std::string to_yaml(int indent = 0) const;

 private:
  Type type_ = Type::kNull;
  std::string scalar_;
  bool quoted_ = false;
  std::vector<ConfigNode> elements_;
  std::vector<std::pair<std::string, ConfigNode>> items_;
  SourceMark mark_;
  std::string path_;
  friend ConfigNode parse_yaml(const std::string&, const std::string&);
  friend class YamlBuilder;
};

/// Input files (configs, scenes, limits, trajectories) are read only when they are regular files
/// of at most this many bytes (64 MiB): a device, a FIFO or a folder is refused before reading.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{64} << 20;
/// Converting one YAML document visits at most this many nodes (an alias counts each time it is
/// expanded, so an alias bomb is refused) nested at most kMaxYamlDepth deep.
inline constexpr std::size_t kMaxYamlNodes = 1'000'000;
inline constexpr int kMaxYamlDepth = 256;
/// Throws ConfigError at `mark` for `key_path` (default: the file itself) unless `file` is a
/// regular file of at most kMaxInputFileBytes.
void check_input_file(const std::filesystem::path& file, const SourceMark& mark = {},
                      const std::string& key_path = {});
/// The bytes of a file that passes check_input_file; ConfigError when it cannot be read.
std::string read_input_file(const std::filesystem::path& file);

/// Parses YAML text; `origin` names the source in error messages (a file path or "<command line>").
ConfigNode parse_yaml(const std::string& text, const std::string& origin);
/// Reads and parses a YAML file; a missing, oversized, non-regular or malformed file throws
/// ConfigError.
ConfigNode load_yaml_file(const std::filesystem::path& file);

/// Loads a pipeline config: follows `extends:` (relative to the file, recursively, at most
/// kMaxExtendsDepth deep; cycles are errors), then applies overrides "a.b.c=value" (value parsed
/// as YAML).
inline constexpr int kMaxExtendsDepth = 32;
ConfigNode load_config(const std::filesystem::path& file,
                       const std::vector<std::string>& overrides = {});

/// The closest candidate by edit distance, or "" if none is reasonably close.
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace recede
