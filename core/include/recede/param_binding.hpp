#pragma once
// Parameters declared once, in the style of OMPL's declareParam: each declaration ties a YAML key
// to a field of an options struct. The field's value in a default-constructed struct is the
// schema's default; bind() fills a struct from validated Params.
//
//   struct Options { double step_size_rad = 0.3; bool bidirectional = false; };
//   ParamBinding<Options> binding() {
//     return ParamBinding<Options>()
//         .real("step_size_rad", &Options::step_size_rad, "rad", 1e-6, 10, "tree step length")
//         .boolean("bidirectional", &Options::bidirectional, "RRT-Connect instead of RRT");
//   }
//   ParamSchema schema() { return binding().schema(); }
//   Options o = binding().bind(params);
#include <charconv>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <recede/params.hpp>

namespace recede {

namespace binding_detail {  // constraints on the fields a declaration binds
template <class C, class Options>
concept BaseOf = std::is_base_of_v<C, Options>;
template <class E>
concept Enum = std::is_enum_v<E>;
}  // namespace binding_detail

template <class Options>
class ParamBinding final {
 public:
  /// Defaults from a default-constructed Options.
  ParamBinding() : defaults_() {}
  /// Defaults from `defaults`, for a plugin family whose defaults differ per member (declare
  /// parameters after construction: each takes its default from here).
  explicit ParamBinding(Options defaults) : defaults_(std::move(defaults)) {}

  /// A real number with its SI unit and inclusive range.
  ParamBinding& real(std::string name, double Options::*field, std::string unit, double min,
                     double max, std::string doc) {
    schema_.real(name, defaults_.*field, std::move(unit), min, max, std::move(doc));
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = p.get_real(n);
    });
  }
  /// An integer of any integral field type; the range must fit that type. The field may be a
  /// member of a base of Options (as the other declarations' fields may, by conversion).
  template <std::integral I, binding_detail::BaseOf<Options> C>
  ParamBinding& integer(std::string name, I C::*field, double min, double max, std::string doc) {
    if (min < static_cast<double>(std::numeric_limits<I>::lowest()) ||
        max > static_cast<double>(std::numeric_limits<I>::max()))
      throw std::logic_error("parameter '" + name + "': range does not fit its field's type");
    schema_.integer(name, static_cast<std::int64_t>(defaults_.*field), min, max, std::move(doc));
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = static_cast<I>(p.get_int(n));
    });
  }
  ParamBinding& boolean(std::string name, bool Options::*field, std::string doc) {
    schema_.boolean(name, defaults_.*field, std::move(doc));
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = p.get_bool(n);
    });
  }
  ParamBinding& string(std::string name, std::string Options::*field, std::string doc) {
    schema_.string(name, defaults_.*field, std::move(doc));
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = p.get_string(n);
    });
  }
  /// A file path (resolved against the config's folder by validation); empty default = unset.
  ParamBinding& path(std::string name, std::filesystem::path Options::*field, std::string doc,
                     bool required = false) {
    schema_.path(name, (defaults_.*field).string(), std::move(doc), required);
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = p.get_path(n);
    });
  }
  /// One of `choices`, kept as its text.
  ParamBinding& choice(std::string name, std::string Options::*field,
                       std::vector<std::string> choices, std::string doc) {
    schema_.choice(name, defaults_.*field, std::move(choices), std::move(doc));
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = p.get_string(n);
    });
  }
  /// One of the names in `choices`, stored as its enum value (the default's name is the one of
  /// the default value). The field may be a member of a base of Options.
  template <binding_detail::Enum E, binding_detail::BaseOf<Options> C>
  ParamBinding& choice(std::string name, E C::*field,
                       std::vector<std::pair<std::string, E>> choices, std::string doc) {
    std::vector<std::string> names;
    const std::string* def = nullptr;
    for (const auto& [text, value] : choices) {
      names.push_back(text);
      if (value == defaults_.*field && def == nullptr) def = &text;
    }
    if (def == nullptr)
      throw std::logic_error("parameter '" + name + "': the default value is not a choice");
    schema_.choice(name, *def, std::move(names), std::move(doc));
    return fill(std::move(name), [field, choices = std::move(choices)](
                                     const Params& p, const std::string& n, Options& o) {
      const std::string& text = p.get_string(n);
      for (const auto& [t, value] : choices)
        if (t == text) o.*field = value;
    });
  }
  /// A vector of reals, each in [min, max]; `length` 0 = any length.
  ParamBinding& reals(std::string name, std::vector<double> Options::*field, std::string unit,
                      double min, double max, std::string doc, int length = 0) {
    schema_.reals(name, yaml_list(defaults_.*field), std::move(unit), min, max, std::move(doc),
                  length);
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = p.get_reals(n);
    });
  }
  /// A free-form sub-tree kept as a node (e.g. an inner plugin's parameters); `required`: no
  /// default, the config must give it.
  ParamBinding& node(std::string name, ConfigNode Options::*field, std::string doc,
                     bool required = false) {
    if (required) {
      ParamSpec spec;
      spec.name = name;
      spec.type = ParamType::kNode;
      spec.doc = std::move(doc);
      spec.required = true;
      schema_.add(std::move(spec));
    } else {
      schema_.node(name, std::move(doc));
    }
    return fill(std::move(name), [field](const Params& p, const std::string& n, Options& o) {
      o.*field = p.get_node(n);
    });
  }
  /// The parameters of a nested options struct, declared by its own binding, under the same keys.
  template <class Sub>
  ParamBinding& nested(Sub Options::*field, const ParamBinding<Sub>& sub) {
    for (const ParamSpec& s : sub.schema().specs()) schema_.add(s);
    fillers_.push_back([field, sub](const Params& p, Options& o) { o.*field = sub.bind(p); });
    return *this;
  }
  /// A parameter that no longer exists (see ParamSchema::removed).
  ParamBinding& removed(std::string name, std::string message) {
    schema_.removed(std::move(name), std::move(message));
    return *this;
  }

  const ParamSchema& schema() const noexcept { return schema_; }
  /// The options struct: defaults, then every declared field from `params`.
  Options bind(const Params& params) const {
    Options o = defaults_;
    for (const auto& f : fillers_) f(params, o);
    return o;
  }

 private:
  template <class F>
  ParamBinding& fill(std::string name, F f) {
    fillers_.push_back([name = std::move(name), f](const Params& p, Options& o) { f(p, name, o); });
    return *this;
  }
  static std::string yaml_list(const std::vector<double>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, v[i]);
      s += (i ? ", " : "") + std::string(buf, r.ptr);
    }
    return s + "]";
  }

  Options defaults_{};
  ParamSchema schema_;
  std::vector<std::function<void(const Params&, Options&)>> fillers_;
};

}  // namespace recede
