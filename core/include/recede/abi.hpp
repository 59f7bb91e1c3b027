#pragma once
// The plugin ABI version. Bump it whenever a change to a public header alters the layout or the
// virtual interface of anything that crosses the core/plugin boundary (Descriptor, Params,
// ConfigNode, the kind interfaces, the feature interfaces, Context). Descriptor keeps
// abi_version as its first member in every version, so a plugin of any ABI can be read far enough
// to be refused with its version named. The package's semantic version (version.hpp) moves
// independently: see docs/versioning.md.
#include <cstdint>

#define RECEDE_ABI_VERSION 4

namespace recede {
inline constexpr std::uint32_t kAbiVersion = RECEDE_ABI_VERSION;
}  // namespace recede
