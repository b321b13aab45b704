#pragma once
// The simulated world: triangle geometry (primitives and meshes) with a material per triangle group,
// ray cast with Embree 3, plus fog/smoke regions (axis-aligned boxes with an extinction density) that
// only the lidar models look at. World frame: z up, metres.
//
// Built once at start-up (add_* then commit()); cast() and fog_path() are const and thread-safe
// after commit(). add_mesh() throws std::runtime_error when assimp cannot read the file.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cairn/core/transform.h"

namespace cairn::sim {

struct Material {
  std::string name = "default";
  double reflectivity = 0.5;  // diffuse reflectance, 0..1 (the lidar intensity scales with it)
};

struct FogRegion {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
  double density_per_m = 0.0;  // extinction coefficient at full density (Beer–Lambert)
  double start_s = 0.0;        // fog starts filling at this simulated time
  double fill_s = 0.0;         // ... and reaches full density this much later (0 = at once)

  double density_at(double t_s) const;
};

struct RayHit {
  double distance_m = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, facing the ray origin
  std::uint32_t material = 0;                          // index into World::materials()
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  void append(const TriangleMesh& other);
  void transform(const Rigid3d& pose, double scale = 1.0);
};

// Triangulated primitives, in their own frame unless stated.
TriangleMesh make_box_mesh(const Eigen::Vector3d& size_m);  // centred at the origin
TriangleMesh make_cylinder_mesh(double radius_m, double length_m, int segments);  // axis z, centred
// Eight corners in the order (-x,-y,-z) (+x,-y,-z) (+x,+y,-z) (-x,+y,-z) then the same with +z.
TriangleMesh make_hexahedron_mesh(const std::array<Eigen::Vector3d, 8>& corners);
// Grid of heights, row-major (rows along y, cols along x), origin at the (0,0) sample.
TriangleMesh make_heightfield_mesh(const std::vector<double>& heights_m, int rows, int cols, double cell_m);

class World {
 public:
  World();
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  std::uint32_t add_material(const Material& material);  // returns its index
  std::optional<std::uint32_t> find_material(const std::string& name) const;
  void add_mesh(const TriangleMesh& mesh, std::uint32_t material);
  // Loads OBJ/PLY/STL (anything assimp reads), applies scale then pose.
  void add_mesh_file(const std::filesystem::path& file, const Rigid3d& pose, double scale, std::uint32_t material);
  void add_fog(const FogRegion& fog) { fog_.push_back(fog); }
  void commit();

  // First surface along the unit `direction` within (min_m, max_m].
  std::optional<RayHit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_m,
                             double min_m = 0.0) const;
  // Fog segments crossed by the ray over [0, length_m]: total optical depth (∫ density ds) at time t_s,
  // and the entry distance of the first fog region crossed (for short returns). Returns 0 depth when the
  // ray crosses no fog.
  struct FogPath {
    double optical_depth = 0.0;
    double first_entry_m = 0.0;
    double first_exit_m = 0.0;
  };
  FogPath fog_path(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double length_m,
                   double t_s) const;

  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<FogRegion>& fog() const { return fog_; }
  std::size_t triangle_count() const;
  // Every triangle of the world, e.g. to export it for map accuracy.
  const TriangleMesh& merged_mesh() const { return all_; }
  // Writes the world as a Wavefront OBJ (positions and faces).
  void write_obj(const std::filesystem::path& file) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Material> materials_;
  std::vector<FogRegion> fog_;
  std::vector<std::uint32_t> material_of_geometry_;
  TriangleMesh all_;
};

}  // namespace cairn::sim
