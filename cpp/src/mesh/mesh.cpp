#include "mesh/mesh.hpp"

#include <assimp/cimport.h>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <fstream>
#include <map>

#include "common/error.hpp"

namespace graspd {

void TriMesh::append(const TriMesh& other, const Pose& T) {
  const int base = static_cast<int>(vertices.size());
  for (const auto& v : other.vertices) vertices.push_back(T.apply(v));
  for (const auto& f : other.faces) faces.push_back(f + Eigen::Vector3i::Constant(base));
}

void TriMesh::transform(const Pose& T) {
  for (auto& v : vertices) v = T.apply(v);
}

double TriMesh::area() const {
  double a = 0;
  for (const auto& f : faces)
    a += 0.5 * (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).norm();
  return a;
}

void TriMesh::bounds(Vec3& lo, Vec3& hi) const {
  lo = Vec3::Constant(INFINITY);
  hi = Vec3::Constant(-INFINITY);
  for (const auto& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
}

TriMesh load_mesh(const std::string& path, const Vec3& scale) {
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(GRASPD_ERR_IO, "cannot open mesh file '", path, "'");
  }
  aiPropertyStore* props = aiCreatePropertyStore();
  aiSetImportPropertyInteger(props, AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, 1);
  aiSetImportPropertyInteger(props, AI_CONFIG_PP_SBP_REMOVE,
                             aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Read, validate, check what assimp's post-processing assumes, then post-process. A damaged
  // file (face indices past the vertices, a face of no index) crashed or aborted the process
  // in assimp's post-processing steps before (tests_py/test_fuzz.py): ValidateDataStructure
  // refuses the first, the loop below the second.
  const aiScene* raw = aiImportFileExWithProperties(path.c_str(), aiProcess_ValidateDataStructure, nullptr, props);
  aiReleasePropertyStore(props);
  if (!raw) fail(GRASPD_ERR_PARSE, "cannot read mesh '", path, "': ", aiGetErrorString());
  for (unsigned m = 0; m < raw->mNumMeshes; ++m) {
    const aiMesh* am = raw->mMeshes[m];
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& af = am->mFaces[f];
      if (af.mNumIndices == 0 || !af.mIndices) {
        aiReleaseImport(raw);
        fail(GRASPD_ERR_INVALID_MESH, "mesh '", path, "' is damaged: face ", f, " of mesh ", m, " has no vertex");
      }
      for (unsigned k = 0; k < af.mNumIndices; ++k)
        if (af.mIndices[k] >= am->mNumVertices) {
          const unsigned idx = af.mIndices[k], nv = am->mNumVertices;
          aiReleaseImport(raw);
          fail(GRASPD_ERR_INVALID_MESH, "mesh '", path, "' is damaged: face ", f, " of mesh ", m, " refers to vertex ",
               idx, " of its ", nv);
        }
    }
  }
  // On failure assimp frees the scene itself.
  const aiScene* scene = aiApplyPostProcessing(
      raw, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
               aiProcess_SortByPType);
  if (!scene) fail(GRASPD_ERR_PARSE, "cannot read mesh '", path, "': ", aiGetErrorString());
  TriMesh out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      out.vertices.emplace_back(am->mVertices[v].x * scale.x(), am->mVertices[v].y * scale.y(),
                                am->mVertices[v].z * scale.z());
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& af = am->mFaces[f];
      if (af.mNumIndices != 3) continue;  // indices in range: checked on the raw scene above
      out.faces.emplace_back(base + af.mIndices[0], base + af.mIndices[1], base + af.mIndices[2]);
    }
  }
  aiReleaseImport(scene);
  // A negative scale mirrors the mesh: flip the winding so normals stay outward.
  if (scale.x() * scale.y() * scale.z() < 0)
    for (auto& f : out.faces) std::swap(f[1], f[2]);
  if (out.faces.empty()) fail(GRASPD_ERR_INVALID_MESH, "mesh '", path, "' has no triangles");
  return out;
}

TriMesh mesh_from_arrays(const double* vertices, int64_t nv, const int32_t* faces, int64_t nf) {
  if (nv < 0 || nf < 0) fail(GRASPD_ERR_INVALID_ARGUMENT, "negative vertex or face count");
  if (nv > 0 && !vertices) fail(GRASPD_ERR_INVALID_ARGUMENT, "vertices must not be NULL");
  if (nf > 0 && !faces) fail(GRASPD_ERR_INVALID_ARGUMENT, "faces must not be NULL");
  TriMesh m;
  m.vertices.resize(nv);
  for (int64_t i = 0; i < nv; ++i) m.vertices[i] = Vec3(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]);
  m.faces.resize(nf);
  for (int64_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      const int32_t idx = faces[3 * i + k];
      if (idx < 0 || idx >= nv)
        fail(GRASPD_ERR_INVALID_MESH, "face ", i, " refers to vertex ", idx, " but the mesh has ",
             nv, " vertices");
      m.faces[i][k] = idx;
    }
  }
  return m;
}

void validate_mesh(const TriMesh& m, const std::string& what) {
  if (m.faces.empty()) fail(GRASPD_ERR_INVALID_MESH, what, " is empty (no triangles)");
  for (size_t i = 0; i < m.vertices.size(); ++i)
    if (!m.vertices[i].allFinite())
      fail(GRASPD_ERR_NON_FINITE, what, ": vertex ", i, " is not finite");
  for (size_t i = 0; i < m.faces.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (m.faces[i][k] < 0 || m.faces[i][k] >= static_cast<int>(m.vertices.size()))
        fail(GRASPD_ERR_INVALID_MESH, what, ": face ", i, " has an index out of range");
  Vec3 lo, hi;
  m.bounds(lo, hi);
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0) || !(m.area() > 1e-12 * extent * extent))
    fail(GRASPD_ERR_INVALID_MESH, what, " is degenerate (zero area or zero extent)");
}

TriMesh make_box(const Vec3& size) {
  TriMesh m;
  const Vec3 h = 0.5 * size;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (auto& t : f) m.faces.emplace_back(t[0], t[1], t[2]);
  return m;
}

TriMesh make_cylinder(double radius, double length, int segments) {
  TriMesh m;
  const double h = 0.5 * length;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), -h);
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), h);
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0, 0, -h);
  m.vertices.emplace_back(0, 0, h);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    const int b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * j, t1 = 2 * j + 1;
    m.faces.emplace_back(b0, b1, t1);
    m.faces.emplace_back(b0, t1, t0);
    m.faces.emplace_back(bottom, b1, b0);
    m.faces.emplace_back(bottom + 1, t0, t1);
  }
  return m;
}

TriMesh make_sphere(double radius, int subdivisions) {
  TriMesh m;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  const double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v) m.vertices.push_back(Vec3(p[0], p[1], p[2]).normalized());
  for (auto& p : f) m.faces.emplace_back(p[0], p[1], p[2]);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      return mid[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<Eigen::Vector3i> nf;
    for (const auto& tri : m.faces) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      nf.emplace_back(tri[0], a, c);
      nf.emplace_back(tri[1], b, a);
      nf.emplace_back(tri[2], c, b);
      nf.emplace_back(a, b, c);
    }
    m.faces = nf;
  }
  for (auto& p : m.vertices) p *= radius;
  return m;
}

}  // namespace graspd
