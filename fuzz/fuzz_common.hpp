#pragma once
// Shared by the fuzz targets: the input as text or as a private temporary file (for readers that
// take a path), and the Panda model the SRDF and trajectory targets read against. A target catches
// only the exceptions its reader documents; anything else escaping is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include <recede/robot_model.hpp>

namespace recede::fuzz {

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// The input written to a fresh mkstemps() file named "<TMPDIR>/recede_fuzz_XXXXXX<suffix>";
/// removed again by the destructor.
class TempFile {
 public:
  TempFile(const std::uint8_t* data, std::size_t size, const std::string& suffix) {
    const char* tmp = std::getenv("TMPDIR");
    std::string name = std::string(tmp && *tmp ? tmp : "/tmp") + "/recede_fuzz_XXXXXX" + suffix;
    std::vector<char> buf(name.begin(), name.end());
    buf.push_back('\0');
    const int fd = mkstemps(buf.data(), static_cast<int>(suffix.size()));
    if (fd < 0) {
      std::perror("recede fuzz: mkstemps");
      std::abort();
    }
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = write(fd, data + done, size - done);
      if (n <= 0) {
        std::perror("recede fuzz: write");
        std::abort();
      }
      done += static_cast<std::size_t>(n);
    }
    close(fd);
    path_ = buf.data();
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

/// The project's Panda files (configs/robots/panda in the source tree, set by fuzz/CMakeLists.txt).
inline std::filesystem::path robot_dir() { return RECEDE_FUZZ_ROBOT_DIR; }

/// The project's Panda (URDF and limits), loaded once on first use.
inline const RobotModel& panda() {
  static const RobotModel model = [] {
    RobotLoadOptions o;
    o.urdf = robot_dir() / "panda.urdf";
    o.limits = robot_dir() / "limits.yaml";
    return RobotModel::load(o);
  }();
  return model;
}

}  // namespace recede::fuzz
