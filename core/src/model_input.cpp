// Model input files: regular files of bounded size only, so a folder, a FIFO or /dev/zero given
// as a URDF, SRDF, limits file or mesh is a clear error instead of a hang or an exhausted memory.
#include "model_input.hpp"

#include <fstream>

#include <recede/error.hpp>
#include <recede/robot_model.hpp>

namespace recede {

namespace fs = std::filesystem;

void check_model_file(const fs::path& file, std::string_view what) {
  const std::string name(what);
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec || !fs::exists(st))
    throw ConfigError(name + " file does not exist", {file.string(), 0, 0});
  if (!fs::is_regular_file(st))
    throw ConfigError(name + " is not a regular file (a folder, FIFO or device cannot be read)",
                      {file.string(), 0, 0});
  const std::uintmax_t bytes = fs::file_size(file, ec);
  if (ec) throw ConfigError(name + " file size cannot be read", {file.string(), 0, 0});
  if (bytes > kMaxModelFileBytes)
    throw ConfigError(name + " file has " + std::to_string(bytes) +
                          " bytes; recede reads at most " + std::to_string(kMaxModelFileBytes) +
                          " (64 MiB)",
                      {file.string(), 0, 0});
}

namespace detail {

std::string read_model_file(const fs::path& file, std::string_view what) {
  check_model_file(file, what);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(std::string(what) + " file cannot be opened", {file.string(), 0, 0});
  // Chunks up to one past the limit: a file that grew since the check is still refused.
  std::string text;
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxModelFileBytes)
      throw ConfigError(std::string(what) + " file grew beyond 64 MiB while being read",
                        {file.string(), 0, 0});
  }
  return text;
}

}  // namespace detail
}  // namespace recede
