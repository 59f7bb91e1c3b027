// `recede schema`: the core's own config sections, listed with the printer of `recede plugins`.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <recede/config.hpp>
#include <recede/core_sections.hpp>
#include <recede/error.hpp>

#include "commands.hpp"

namespace recede::cli {

namespace {

void print_sections(const std::vector<CoreSection>& sections, std::ostream& os) {
  std::size_t width = 12;  // the longest name plus a space
  for (const auto& s : sections) width = std::max(width, s.name.size() + 1);
  for (const auto& s : sections)
    os << std::left << std::setw(static_cast<int>(width)) << s.name << s.description << "\n";
  os << sections.size() << " core sections; `recede schema SECTION` lists one section's keys\n";
}

void md_sections(const std::vector<CoreSection>& sections, std::ostream& os) {
  os << "| section | keys | description |\n|---|---|---|\n";
  for (const auto& s : sections)
    os << "| `" << s.name << "` | " << s.schema.specs().size() << " | " << s.description << " |\n";
  os << "\n";
}

/// The section named `name`; a usage error (exit 2) with a suggestion when there is none.
const CoreSection& section_named(const std::vector<CoreSection>& sections,
                                 const std::string& name) {
  std::vector<std::string> names;
  for (const auto& s : sections) {
    if (s.name == name) return s;
    names.push_back(s.name);
  }
  std::string msg = "schema: no core section named '" + name + "'";
  const std::string guess = closest_match(name, names);
  if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw Error(msg + " (sections: " + list + ")", ExitCode::kUsage);
}

}  // namespace

int schema(const SchemaArgs& args) {
  const std::vector<CoreSection> sections = core_sections();
  if (args.section.empty()) {
    if (args.markdown) {
      md_sections(sections, std::cout);
    } else {
      print_sections(sections, std::cout);
    }
    return 0;
  }
  const CoreSection& s = section_named(sections, args.section);
  if (args.markdown) {
    md_params(s.schema, std::cout);
    return 0;
  }
  std::cout << "section '" << s.name << "' — " << s.description << "\n  keys:\n";
  print_params(s.schema, std::cout);
  return 0;
}

}  // namespace recede::cli
