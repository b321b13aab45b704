#include "cairn/sim/world.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <embree3/rtcore.h>
#include <fmt/format.h>

namespace cairn::sim {

double FogRegion::density_at(double t_s) const {
  if (t_s < start_s) return 0.0;
  if (fill_s <= 0.0) return density_per_m;
  return density_per_m * std::min(1.0, (t_s - start_s) / fill_s);
}

void TriangleMesh::append(const TriangleMesh& other) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const Eigen::Vector3i& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

void TriangleMesh::transform(const Rigid3d& pose, double scale) {
  for (Eigen::Vector3f& v : vertices) {
    const Eigen::Vector3d scaled = v.cast<double>() * scale;
    v = (pose * scaled).cast<float>();
  }
}

TriangleMesh make_hexahedron_mesh(const std::array<Eigen::Vector3d, 8>& c) {
  TriangleMesh m;
  for (const Eigen::Vector3d& v : c) m.vertices.push_back(v.cast<float>());
  // Quads as (a, b, c, d), outward for a box with the documented corner order.
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TriangleMesh make_box_mesh(const Eigen::Vector3d& size_m) {
  const Eigen::Vector3d h = size_m / 2.0;
  return make_hexahedron_mesh({Eigen::Vector3d(-h.x(), -h.y(), -h.z()), Eigen::Vector3d(h.x(), -h.y(), -h.z()),
                               Eigen::Vector3d(h.x(), h.y(), -h.z()), Eigen::Vector3d(-h.x(), h.y(), -h.z()),
                               Eigen::Vector3d(-h.x(), -h.y(), h.z()), Eigen::Vector3d(h.x(), -h.y(), h.z()),
                               Eigen::Vector3d(h.x(), h.y(), h.z()), Eigen::Vector3d(-h.x(), h.y(), h.z())});
}

TriangleMesh make_cylinder_mesh(double radius_m, double length_m, int segments) {
  TriangleMesh m;
  const int n = std::max(segments, 3);
  const float h = static_cast<float>(length_m / 2.0);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    const float x = static_cast<float>(radius_m * std::cos(a));
    const float y = static_cast<float>(radius_m * std::sin(a));
    m.vertices.emplace_back(x, y, -h);
    m.vertices.emplace_back(x, y, h);
  }
  m.vertices.emplace_back(0.0F, 0.0F, -h);
  m.vertices.emplace_back(0.0F, 0.0F, h);
  const int bottom = 2 * n;
  const int top = 2 * n + 1;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(2 * i, 2 * j, 2 * j + 1);
    m.triangles.emplace_back(2 * i, 2 * j + 1, 2 * i + 1);
    m.triangles.emplace_back(bottom, 2 * j, 2 * i);
    m.triangles.emplace_back(top, 2 * i + 1, 2 * j + 1);
  }
  return m;
}

TriangleMesh make_heightfield_mesh(const std::vector<double>& heights_m, int rows, int cols, double cell_m) {
  if (rows < 2 || cols < 2 || heights_m.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    throw std::invalid_argument(fmt::format("heightfield needs rows x cols >= 2 x 2 heights (got {} for {} x {})",
                                            heights_m.size(), rows, cols));
  }
  TriangleMesh m;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      m.vertices.emplace_back(static_cast<float>(c * cell_m), static_cast<float>(r * cell_m),
                              static_cast<float>(heights_m[static_cast<std::size_t>(r * cols + c)]));
    }
  }
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const int a = r * cols + c;
      m.triangles.emplace_back(a, a + 1, a + cols + 1);
      m.triangles.emplace_back(a, a + cols + 1, a + cols);
    }
  }
  return m;
}

struct World::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  bool committed = false;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

World::World() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("threads=1");
  if (!impl_->device) throw std::runtime_error("embree: rtcNewDevice failed");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  materials_.push_back(Material{});
}

World::~World() = default;

std::uint32_t World::add_material(const Material& material) {
  if (auto existing = find_material(material.name)) {
    materials_[*existing] = material;
    return *existing;
  }
  materials_.push_back(material);
  return static_cast<std::uint32_t>(materials_.size() - 1);
}

std::optional<std::uint32_t> World::find_material(const std::string& name) const {
  for (std::size_t i = 0; i < materials_.size(); ++i) {
    if (materials_[i].name == name) return static_cast<std::uint32_t>(i);
  }
  return std::nullopt;
}

void World::add_mesh(const TriangleMesh& mesh, std::uint32_t material) {
  if (impl_->committed) throw std::logic_error("World::add_mesh after commit()");
  if (mesh.triangles.empty()) return;
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertices.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) vertices[3 * i + static_cast<std::size_t>(k)] = mesh.vertices[i][k];
  }
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int index = mesh.triangles[i][k];
      if (index < 0 || static_cast<std::size_t>(index) >= mesh.vertices.size()) {
        rtcReleaseGeometry(geometry);
        throw std::invalid_argument("World::add_mesh: triangle index out of range");
      }
      indices[3 * i + static_cast<std::size_t>(k)] = static_cast<unsigned>(index);
    }
  }
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  if (material_of_geometry_.size() <= id) material_of_geometry_.resize(id + 1, 0);
  material_of_geometry_[id] = material;
  all_.append(mesh);
}

void World::add_mesh_file(const std::filesystem::path& file, const Rigid3d& pose, double scale,
                          std::uint32_t material) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  if (!scene || scene->mNumMeshes == 0) {
    throw std::runtime_error(fmt::format("mesh '{}': {}", file.string(), importer.GetErrorString()));
  }
  TriangleMesh merged;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    TriangleMesh part;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      part.vertices.emplace_back(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines after triangulation
      part.triangles.emplace_back(static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                                  static_cast<int>(face.mIndices[2]));
    }
    merged.append(part);
  }
  if (merged.triangles.empty()) throw std::runtime_error(fmt::format("mesh '{}' has no triangles", file.string()));
  merged.transform(pose, scale);
  add_mesh(merged, material);
}

void World::commit() {
  rtcCommitScene(impl_->scene);
  impl_->committed = true;
}

std::size_t World::triangle_count() const { return all_.triangles.size(); }

std::optional<RayHit> World::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_m,
                                  double min_m) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = static_cast<float>(min_m);
  rh.ray.tfar = static_cast<float>(max_m);
  rh.ray.mask = 0xFFFFFFFFU;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.distance_m = rh.ray.tfar;
  Eigen::Vector3d n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const double norm = n.norm();
  n = norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d(-direction);
  if (n.dot(direction) > 0.0) n = -n;
  hit.normal = n;
  hit.material = rh.hit.geomID < material_of_geometry_.size() ? material_of_geometry_[rh.hit.geomID] : 0;
  return hit;
}

World::FogPath World::fog_path(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double length_m,
                               double t_s) const {
  FogPath path;
  bool first = true;
  for (const FogRegion& fog : fog_) {
    const double density = fog.density_at(t_s);
    if (density <= 0.0) continue;
    double t0 = 0.0;
    double t1 = length_m;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(direction[k]) < 1e-12) {
        if (origin[k] < fog.min_m[k] || origin[k] > fog.max_m[k]) t1 = -1.0;
        continue;
      }
      double a = (fog.min_m[k] - origin[k]) / direction[k];
      double b = (fog.max_m[k] - origin[k]) / direction[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    if (t1 <= t0) continue;
    path.optical_depth += density * (t1 - t0);
    if (first || t0 < path.first_entry_m) {
      path.first_entry_m = t0;
      path.first_exit_m = t1;
      first = false;
    }
  }
  return path;
}

void World::write_obj(const std::filesystem::path& file) const {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(fmt::format("cannot write '{}'", file.string()));
  out << "# cairn-sim world mesh\n";
  for (const Eigen::Vector3f& v : all_.vertices) out << fmt::format("v {:.5f} {:.5f} {:.5f}\n", v.x(), v.y(), v.z());
  for (const Eigen::Vector3i& t : all_.triangles) out << fmt::format("f {} {} {}\n", t.x() + 1, t.y() + 1, t.z() + 1);
}

}  // namespace cairn::sim
