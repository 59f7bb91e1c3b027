#pragma once
// The core's own config sections (`execution`, `validation`, ...) declared like plugin parameters:
// the schemas `recede schema` lists and the pipeline validates a config against.
#include <string>
#include <vector>

#include <recede/params.hpp>

namespace recede {

struct CoreSection {
  std::string name;  ///< the section's key ("top" for the config's top level)
  std::string description;
  ParamSchema schema;
};

/// Every core section, in the order of a config file.
std::vector<CoreSection> core_sections();

}  // namespace recede
