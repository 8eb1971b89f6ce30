#include "perception/model/mesh_io.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <new>

#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/model/mesh_file_check.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

void AppendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
                const std::string& path, double unit_m, TriangleMesh* mesh) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& part = *scene.mMeshes[node.mMeshes[m]];
    const int offset = static_cast<int>(mesh->vertices_O.size());
    for (unsigned v = 0; v < part.mNumVertices; ++v) {
      const aiVector3D p = transform * part.mVertices[v];
      const Eigen::Vector3d vertex(p.x, p.y, p.z);
      if (!vertex.allFinite()) {
        throw InputError(path,
                         "vertex " + std::to_string(v) + " of mesh '" + part.mName.C_Str() + "'",
                         "non-finite vertex coordinate");
      }
      mesh->vertices_O.push_back(vertex * unit_m);
    }
    for (unsigned f = 0; f < part.mNumFaces; ++f) {
      const aiFace& face = part.mFaces[f];
      // Points and lines (1-2 indices) are not surface; triangulation already split polygons.
      if (face.mNumIndices != 3) continue;
      mesh->triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                   offset + static_cast<int>(face.mIndices[1]),
                                   offset + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    AppendNode(scene, *node.mChildren[c], transform, path, unit_m, mesh);
  }
}

// The import itself, in the child: assimp with its validation step, then the scene flattened.
TriangleMesh ImportWithAssimp(const std::string& path, double unit_m) {
  Assimp::Importer importer;
  // Only post-processes that keep the face order: triangulation splits a polygon in place, and
  // joining vertices only renumbers them. Per-corner attributes (STL's face normals, texture
  // seams) are dropped first, so corners at one position become one vertex and a closed mesh
  // stays closed.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS |
                                  aiComponent_BONEWEIGHTS);
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_RemoveComponent |
                                  aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr ||
      (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    throw InputError(path, "", std::string("mesh does not load: ") + importer.GetErrorString());
  }
  TriangleMesh mesh;
  AppendNode(*scene, *scene->mRootNode, aiMatrix4x4(), path, unit_m, &mesh);
  return mesh;
}

// The child's answer on its pipe: 'M' and the mesh, or 'E' and an InputError's field and message.
void Put(std::string* out, const void* data, std::size_t bytes) {
  out->append(static_cast<const char*>(data), bytes);
}
void PutString(std::string* out, const std::string& text) {
  const std::uint64_t size = text.size();
  Put(out, &size, sizeof(size));
  out->append(text);
}

std::string EncodeMesh(const TriangleMesh& mesh) {
  std::string out = "M";
  const std::uint64_t vertices = mesh.vertices_O.size(), triangles = mesh.triangles.size();
  Put(&out, &vertices, sizeof(vertices));
  Put(&out, &triangles, sizeof(triangles));
  for (const Eigen::Vector3d& v : mesh.vertices_O) Put(&out, v.data(), 3 * sizeof(double));
  for (const Eigen::Vector3i& t : mesh.triangles) Put(&out, t.data(), 3 * sizeof(int));
  return out;
}

std::string EncodeError(const std::string& field, const std::string& message) {
  std::string out = "E";
  PutString(&out, field);
  PutString(&out, message);
  return out;
}

class Reader {
 public:
  explicit Reader(const std::string& data) : data_(data) {}
  bool Get(void* out, std::size_t bytes) {
    if (data_.size() - pos_ < bytes) return false;
    std::memcpy(out, data_.data() + pos_, bytes);
    pos_ += bytes;
    return true;
  }
  bool GetString(std::string* out) {
    std::uint64_t size = 0;
    if (!Get(&size, sizeof(size)) || data_.size() - pos_ < size) return false;
    *out = data_.substr(pos_, size);
    pos_ += size;
    return true;
  }

 private:
  const std::string& data_;
  std::size_t pos_ = 1;  // past the tag
};

void WriteAll(int fd, const std::string& data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

// This process's address space in bytes (/proc/self/statm), 0 where unknown.
std::size_t AddressSpaceBytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  statm >> pages;
  return pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

[[noreturn]] void RunChild(const std::string& path, double unit_m, const MeshImportLimits& limits,
                           int result_fd, int error_fd) {
  // A crash here must end this process by its signal, so the parent can name it: handlers the
  // parent installed (a sanitizer's, libFuzzer's, a crash reporter's) would report it as the
  // parent's own and exit some other way.
  for (const int signal : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGXCPU}) {
    std::signal(signal, SIG_DFL);
  }
  dup2(error_fd, STDERR_FILENO);
  rlimit memory{};
  memory.rlim_cur = memory.rlim_max = AddressSpaceBytes() + limits.memory_bytes;
  setrlimit(RLIMIT_AS, &memory);
  rlimit cpu{};
  cpu.rlim_cur = cpu.rlim_max = static_cast<rlim_t>(std::ceil(limits.timeout_s)) + 1;
  setrlimit(RLIMIT_CPU, &cpu);
  std::string answer;
  try {
    answer = EncodeMesh(ImportWithAssimp(path, unit_m));
  } catch (const InputError& error) {
    answer = EncodeError(error.field(), error.message());
  } catch (const std::bad_alloc&) {
    answer = EncodeError("", "mesh does not load: the import needed more than " +
                                 std::to_string(limits.memory_bytes >> 20) + " MiB");
  } catch (const std::exception& error) {
    answer = EncodeError("", std::string("mesh does not load: ") + error.what());
  }
  WriteAll(result_fd, answer);
  _exit(0);
}

// The last line the importer wrote to stderr (an assertion's text), or "".
std::string LastLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const std::size_t newline = text.find_last_of('\n');
  return newline == std::string::npos ? text : text.substr(newline + 1);
}

TriangleMesh ImportInChild(const std::string& path, double unit_m, const MeshImportLimits& limits) {
  int result_pipe[2], error_pipe[2];
  if (pipe2(result_pipe, O_CLOEXEC) != 0) {
    throw InputError(path, "", std::string("cannot import: pipe: ") + std::strerror(errno));
  }
  if (pipe2(error_pipe, O_CLOEXEC) != 0) {
    close(result_pipe[0]);
    close(result_pipe[1]);
    throw InputError(path, "", std::string("cannot import: pipe: ") + std::strerror(errno));
  }
  std::fflush(nullptr);  // the child must not write the parent's buffered output again
  const pid_t pid = fork();
  if (pid == 0) {
    close(result_pipe[0]);
    close(error_pipe[0]);
    RunChild(path, unit_m, limits, result_pipe[1], error_pipe[1]);
  }
  close(result_pipe[1]);
  close(error_pipe[1]);
  if (pid < 0) {
    close(result_pipe[0]);
    close(error_pipe[0]);
    throw InputError(path, "", std::string("cannot import: fork: ") + std::strerror(errno));
  }
  std::string answer, errors;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(limits.timeout_s);
  bool timed_out = false;
  pollfd fds[2] = {{result_pipe[0], POLLIN, 0}, {error_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  char buffer[1 << 16];
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    const int ready = poll(fds, 2, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR) break;
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t n = read(fds[k].fd, buffer, sizeof(buffer));
      if (n > 0) {
        std::string& into = k == 0 ? answer : errors;
        into.append(buffer, static_cast<std::size_t>(n));
        if (k == 1 && errors.size() > 8192) errors.erase(0, errors.size() - 4096);
      } else if (n == 0 || errno != EINTR) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& fd : fds) {
    if (fd.fd >= 0) close(fd.fd);
  }
  if (timed_out) kill(pid, SIGKILL);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    char seconds[32];
    std::snprintf(seconds, sizeof(seconds), "%g", limits.timeout_s);
    throw InputError(path, "",
                     std::string("mesh does not load: the import did not finish within ") +
                         seconds + " s and was stopped");
  }
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    const std::string last = LastLine(errors);
    throw InputError(path, "",
                     std::string("mesh does not load: the importer crashed (") + strsignal(signal) +
                         (signal == SIGXCPU ? ", CPU time limit" : "") + ")" +
                         (last.empty() ? "" : ": " + last));
  }
  if (answer.empty()) {
    throw InputError(path, "",
                     "mesh does not load: the import process ended (status " +
                         std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                         ") without an answer");
  }
  Reader reader(answer);
  if (answer[0] == 'E') {
    std::string field, message;
    if (reader.GetString(&field) && reader.GetString(&message)) {
      throw InputError(path, field, message);
    }
  } else if (answer[0] == 'M') {
    std::uint64_t vertices = 0, triangles = 0;
    if (reader.Get(&vertices, sizeof(vertices)) && reader.Get(&triangles, sizeof(triangles)) &&
        answer.size() == 17 + vertices * 3 * sizeof(double) + triangles * 3 * sizeof(int)) {
      TriangleMesh mesh;
      mesh.vertices_O.resize(vertices);
      mesh.triangles.resize(triangles);
      for (Eigen::Vector3d& v : mesh.vertices_O) reader.Get(v.data(), 3 * sizeof(double));
      for (Eigen::Vector3i& t : mesh.triangles) reader.Get(t.data(), 3 * sizeof(int));
      return mesh;
    }
  }
  throw InternalError("mesh import: a malformed answer from the import process");
}

}  // namespace

TriangleMesh LoadMesh(const std::string& path, double unit_m, const MeshImportLimits& limits) {
  if (!(std::isfinite(unit_m) && unit_m > 0.0)) {
    throw InputError(path, "units", "scale must be positive, got " + std::to_string(unit_m));
  }
  if (!fs::exists(path)) throw InputError(path, "", "mesh file does not exist");
  if (fs::is_directory(path)) throw InputError(path, "", "is a directory, not a mesh file");
  CheckMeshFile(path);
  TriangleMesh mesh = ImportInChild(path, unit_m, limits);
  if (mesh.triangles.empty()) throw InputError(path, "faces", "mesh has zero triangle faces");
  return mesh;
}

void SaveMesh(const TriangleMesh& mesh, const std::string& path) {
  const std::string extension = fs::path(path).extension().string();
  std::string format;
  if (extension == ".ply")
    format = "ply";
  else if (extension == ".obj")
    format = "obj";
  else if (extension == ".stl")
    format = "stl";
  else if (extension == ".glb")
    format = "glb2";
  else if (extension == ".gltf")
    format = "gltf2";
  else
    throw InputError(path, "", "unsupported mesh extension '" + extension + "'");

  // A minimal scene: one node, one mesh, one default material (some exporters need one).
  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene.mNumMaterials = 1;
  scene.mMeshes = new aiMesh* [1] { new aiMesh() };
  scene.mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mRootNode->mNumMeshes = 1;
  aiMesh& out = *scene.mMeshes[0];
  out.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  out.mMaterialIndex = 0;
  out.mNumVertices = static_cast<unsigned>(mesh.vertices_O.size());
  out.mVertices = new aiVector3D[out.mNumVertices];
  for (unsigned v = 0; v < out.mNumVertices; ++v) {
    const Eigen::Vector3d& p = mesh.vertices_O[v];
    out.mVertices[v] = aiVector3D(static_cast<ai_real>(p.x()), static_cast<ai_real>(p.y()),
                                  static_cast<ai_real>(p.z()));
  }
  out.mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  out.mFaces = new aiFace[out.mNumFaces];
  for (unsigned f = 0; f < out.mNumFaces; ++f) {
    out.mFaces[f].mNumIndices = 3;
    out.mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) out.mFaces[f].mIndices[k] = mesh.triangles[f][k];
  }

  // The temporary keeps the target's extension ("mesh.ply.tmp.ply").
  WriteFileAtomically(
      path,
      [&](const std::string& temporary) {
        Assimp::Exporter exporter;
        if (exporter.Export(&scene, format, temporary) != AI_SUCCESS) {
          throw InputError(path, "",
                           std::string("cannot write mesh: ") + exporter.GetErrorString());
        }
      },
      extension);
}

}  // namespace meshgrasp
