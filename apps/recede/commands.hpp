#pragma once
// The `recede` subcommands, apart from CLI parsing (CLI11 stays in main.cpp).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace recede::cli {

struct RunArgs {
  std::string config;
  std::string out_dir = "out";
  std::vector<std::string> overrides;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

int run(const RunArgs& args);
int validate(const std::string& config, const std::vector<std::string>& overrides);
int plugins(const std::string& name, const std::vector<std::string>& paths);

}  // namespace recede::cli
