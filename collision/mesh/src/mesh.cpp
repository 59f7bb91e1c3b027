#include <bit>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <poll.h>
#include <signal.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <utility>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <recede/collision/mesh.hpp>
#include <recede/collision/ply.hpp>
#include <recede/error.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede::collision {

namespace {

// PLY files are read by recede's own reader (recede/collision/ply.hpp), not by assimp.
TriangleMesh load_ply(const std::filesystem::path& file, const Eigen::Vector3d& scale) {
  std::ifstream in(file, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  TriangleMesh mesh = read_ply(text, file);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    mesh.vertices[i] = mesh.vertices[i].cwiseProduct(scale);
    if (!mesh.vertices[i].allFinite())
      throw ConfigError("PLY: vertex " + std::to_string(i) + " is not finite once scaled",
                        {file.string(), 0, 0});
  }
  return mesh;
}

// Every mesh of the node tree with its node transforms, walked with an explicit stack (a deep
// node tree cannot exhaust the call stack).
void collect(const aiScene* scene, const Eigen::Vector3d& scale, TriangleMesh& out) {
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> stack{{scene->mRootNode, aiMatrix4x4()}};
  while (!stack.empty()) {
    const auto [node, parent] = stack.back();
    stack.pop_back();
    const aiMatrix4x4 X = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
      const int base = static_cast<int>(out.vertices.size());
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = X * mesh->mVertices[v];
        out.vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines (aiProcess_SortByPType)
        out.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                                 base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2])});
      }
    }
    for (unsigned c = node->mNumChildren; c > 0; --c) stack.emplace_back(node->mChildren[c - 1], X);
  }
}

// Everything assimp reads, in this process (STL and OBJ; other formats through the child below).
TriangleMesh load_assimp(const std::filesystem::path& file, const Eigen::Vector3d& scale) {
  Assimp::Importer importer;
  // ROS convention: mesh coordinates are taken as they are (z up), not rotated to Collada's
  // declared up axis.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(file.string(),
                              aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  } catch (const std::exception& e) {  // assimp reports through the return value; be safe
    throw ConfigError(std::string("cannot read mesh: ") + e.what(), {file.string(), 0, 0});
  }
  if (scene == nullptr || scene->mRootNode == nullptr)
    throw ConfigError(std::string("cannot read mesh: ") + importer.GetErrorString(),
                      {file.string(), 0, 0});
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0)
    throw ConfigError(std::string("mesh file is incomplete (assimp: ") +
                          (*importer.GetErrorString() ? importer.GetErrorString() : "no geometry") +
                          ")",
                      {file.string(), 0, 0});
  TriangleMesh mesh;
  collect(scene, scale, mesh);
  if (mesh.triangles.empty()) throw ConfigError("mesh has no triangles", {file.string(), 0, 0});
  for (const auto& v : mesh.vertices)
    if (!v.allFinite()) throw ConfigError("mesh has non-finite vertices", {file.string(), 0, 0});
  const int n = static_cast<int>(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int i : t)
      if (i < 0 || i >= n)
        throw ConfigError("mesh has a triangle with an invalid vertex index",
                          {file.string(), 0, 0});
  return mesh;
}

// assimp 5.2 is not safe on corrupt input: the fuzz test found an endless loop in its Collada
// reader (a non-number in <p>) and in its PLY reader, and an ai_assert abort in
// TriangulateProcess. So assimp runs in a forked child that sends the mesh back through a pipe;
// a hang (> reader_timeout_s), a crash or an abort becomes a ConfigError naming the file. Mesh
// loading happens once at set-up.
TriangleMesh load_assimp_isolated(const std::filesystem::path& file, const Eigen::Vector3d& scale,
                                  double timeout_s) {
  auto fail = [&](const std::string& what) -> void {
    throw ConfigError(what, {file.string(), 0, 0});
  };
  int fds[2];
  if (::pipe(fds) != 0) fail("cannot read mesh: pipe() failed");
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    fail("cannot read mesh: fork() failed");
  }
  if (pid == 0) {  // child: load, write {ok, sizes, data} or {error, message}, _exit
    ::close(fds[0]);
    std::string out;
    auto put = [&](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
    try {
      const TriangleMesh m = load_assimp(file, scale);
      const std::uint64_t head[3] = {1, m.vertices.size(), m.triangles.size()};
      put(head, sizeof head);
      for (const auto& v : m.vertices) put(v.data(), 3 * sizeof(double));
      for (const auto& t : m.triangles) put(t.data(), 3 * sizeof(int));
    } catch (const ConfigError& e) {
      const std::uint64_t head[3] = {0, e.detail().size(), 0};
      put(head, sizeof head);
      put(e.detail().data(), e.detail().size());
    } catch (...) {
      const std::string msg = "cannot read mesh";
      const std::uint64_t head[3] = {0, msg.size(), 0};
      put(head, sizeof head);
      put(msg.data(), msg.size());
    }
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t w = ::write(fds[1], out.data() + done, out.size() - done);
      if (w <= 0) break;
      done += static_cast<std::size_t>(w);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string data;
  char buf[65536];
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd pfd{fds[0], POLLIN, 0};
    const int r = ::poll(&pfd, 1, static_cast<int>(left));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      timed_out = r == 0;
      break;
    }
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    data.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out)
    fail("cannot read mesh: the mesh reader did not finish within " + std::to_string(timeout_s) +
         " s (corrupt file?)");
  if (WIFSIGNALED(status))
    fail("cannot read mesh: the mesh reader crashed (signal " + std::to_string(WTERMSIG(status)) +
         "; corrupt file?)");
  std::uint64_t head[3];
  if (data.size() < sizeof head) fail("cannot read mesh: the mesh reader returned nothing");
  std::memcpy(head, data.data(), sizeof head);
  std::size_t pos = sizeof head;
  if (head[0] != 1) fail(data.substr(pos, static_cast<std::size_t>(head[1])));
  const std::size_t nv = static_cast<std::size_t>(head[1]), nt = static_cast<std::size_t>(head[2]);
  if (data.size() != pos + nv * 3 * sizeof(double) + nt * 3 * sizeof(int))
    fail("cannot read mesh: the mesh reader's answer is incomplete");
  TriangleMesh mesh;
  mesh.vertices.resize(nv);
  mesh.triangles.resize(nt);
  for (auto& v : mesh.vertices) {
    std::memcpy(v.data(), data.data() + pos, 3 * sizeof(double));
    pos += 3 * sizeof(double);
  }
  for (auto& t : mesh.triangles) {
    std::memcpy(t.data(), data.data() + pos, 3 * sizeof(int));
    pos += 3 * sizeof(int);
  }
  return mesh;
}

}  // namespace

namespace {

TriangleMesh read_any_format(const std::filesystem::path& file, const Eigen::Vector3d& scale,
                             double reader_timeout_s) {
  std::string ext = file.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply") {
    TriangleMesh mesh = load_ply(file, scale);
    if (mesh.triangles.empty()) throw ConfigError("mesh has no triangles", {file.string(), 0, 0});
    return mesh;
  }
  // STL and OBJ survived the fuzz test in assimp itself: read them in-process (a fork per file is
  // costly with a large parent process); every other format is isolated.
  if (ext == ".stl" || ext == ".obj") return load_assimp(file, scale);
  return load_assimp_isolated(file, scale, reader_timeout_s);
}

}  // namespace

TriangleMesh load_mesh(const std::filesystem::path& file, const Eigen::Vector3d& scale,
                       double reader_timeout_s) {
  check_model_file(file, "mesh");
  TriangleMesh mesh = read_any_format(file, scale, reader_timeout_s);
  // The bound every obstacle coordinate has, so no mesh brings larger numbers to FCL.
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (mesh.vertices[i].cwiseAbs().maxCoeff() > kMaxObstaclePositionM)
      throw ConfigError("mesh vertex " + std::to_string(i) + " (after scaling) lies beyond +-" +
                            std::to_string(static_cast<int>(kMaxObstaclePositionM)) +
                            " m of the mesh origin",
                        {file.string(), 0, 0});
  return mesh;
}

}  // namespace recede::collision
