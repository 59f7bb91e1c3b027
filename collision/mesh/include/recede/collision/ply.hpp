#pragma once
// The PLY reader of recede's meshes and point clouds (ASCII, binary little and big endian). It
// checks every count, index and number against the data: a corrupt file is a ConfigError naming
// the file (and the header line), never a crash, a hang or an allocation the data does not back.
#include <filesystem>
#include <string>

#include <recede/collision/mesh.hpp>

namespace recede::collision {

/// Parses `text`, the content of `file` (named in errors): the vertices (x, y, z as written) and
/// the faces, fan-triangulated; other elements and properties are read and dropped. Throws
/// ConfigError on a malformed header, data shorter than the header says, a non-finite vertex or a
/// face index out of range.
TriangleMesh read_ply(const std::string& text, const std::filesystem::path& file);

}  // namespace recede::collision
