#include "perception/model/mesh_io.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>

#include "perception/core/atomic_file.h"
#include "perception/core/error.h"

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

}  // namespace

TriangleMesh LoadMesh(const std::string& path, double unit_m) {
  if (!(std::isfinite(unit_m) && unit_m > 0.0)) {
    throw InputError(path, "units", "scale must be positive, got " + std::to_string(unit_m));
  }
  if (!fs::exists(path)) throw InputError(path, "", "mesh file does not exist");
  if (fs::is_directory(path)) throw InputError(path, "", "is a directory, not a mesh file");
  Assimp::Importer importer;
  // Only post-processes that keep the face order: triangulation splits a polygon in place, and
  // joining vertices only renumbers them. Per-corner attributes (STL's face normals, texture
  // seams) are dropped first, so corners at one position become one vertex and a closed mesh
  // stays closed.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS |
                                  aiComponent_BONEWEIGHTS);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr ||
      (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    throw InputError(path, "", std::string("mesh does not load: ") + importer.GetErrorString());
  }
  TriangleMesh mesh;
  AppendNode(*scene, *scene->mRootNode, aiMatrix4x4(), path, unit_m, &mesh);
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
