#pragma once
// A first pass over URDF text with tinyxml2, before urdfdom sees it: the element counts against
// the ceilings, the line of every link, joint and collision element, and a strict check of every
// <collision> element (urdfdom drops one that fails to parse and keeps the link).
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace recede::detail {

struct UrdfCollisionElement {
  std::string label;   ///< "collision 'NAME'" or "collision #K" (1-based) for messages
  int line = 0;        ///< the <collision> element
  int shape_line = 0;  ///< its shape element (<mesh>, <box>, ...)
};

struct UrdfLinkScan {
  std::string name;
  int line = 0;
  int visual_line = 0;  ///< first <visual> element; 0 when the link has none
  std::vector<UrdfCollisionElement> collisions;
};

struct UrdfScan {
  std::vector<UrdfLinkScan> links;  ///< document order
  std::unordered_map<std::string, int> link_index;
  std::unordered_map<std::string, int> joint_line;

  /// nullptr when there is no such link.
  const UrdfLinkScan* link(std::string_view name) const;
  int link_line(std::string_view name) const;
  int joint_line_of(std::string_view name) const;
};

/// Throws ConfigError (file `origin`, with the line) for XML that is not well-formed, a missing
/// <robot>, more than kMaxLinks links or kMaxJoints joints, duplicate link names, and any
/// <collision> element whose origin or geometry does not parse into finite, positive values.
UrdfScan scan_urdf(const std::string& text, const std::string& origin);

/// Strictly parsed numbers: "1 2 3" -> {1, 2, 3}; empty when any token is not a finite number.
std::vector<double> parse_finite_numbers(std::string_view text);

}  // namespace recede::detail
