#include "cairn/mapping/evaluation/triangle_mesh.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace cairn::mapping {
namespace {

// The error message of parse_obj(text), or "" if it did not throw.
std::string obj_error(const std::string& text) {
  try {
    parse_obj(text, "world.obj");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(TriangleMeshObj, ReadsVerticesAndFanTriangulatesPolygons) {
  const TriangleMesh mesh = parse_obj(
      "# a unit square and a triangle\n"
      "o square\n"
      "v 0 0 0\n"
      "v 1 0 0\r\n"
      "v 1 1 0\n"
      "\tv 0 1 0.5e0\n"
      "vn 0 0 1\n"
      "vt 0 0\n"
      "\n"
      "f 1/1/1 2//1 3 4/1\n"
      "v 5 5 5\n"
      "f -1 -2 -3\n",
      "square.obj");
  ASSERT_EQ(mesh.vertices.size(), 5U);
  EXPECT_EQ(mesh.vertices[3], Eigen::Vector3d(0, 1, 0.5));
  ASSERT_EQ(mesh.triangles.size(), 3U);
  EXPECT_EQ(mesh.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(mesh.triangles[2], (std::array<std::uint32_t, 3>{4, 3, 2}));
  EXPECT_DOUBLE_EQ(triangle_area(mesh, 0), 0.5);
}

TEST(TriangleMeshObj, ReportsTheFileAndLineOfABadStatement) {
  EXPECT_EQ(obj_error("v 0 0 0\n# fine\nv 1 2\n"), "world.obj:3: vertex needs exactly 3 coordinates: 'v X Y Z'");
  EXPECT_NE(obj_error("v 0 0 0\nv 1 x 0\n").find("world.obj:2: bad vertex coordinate 'x'"), std::string::npos);
  EXPECT_NE(obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n").find("world.obj:5: face vertex 4 out of range"),
            std::string::npos);
  EXPECT_NE(obj_error("v 0 0 0\nv 1 0 0\nf 1 2\n").find("world.obj:3: face needs at least 3 vertices"),
            std::string::npos);
  EXPECT_NE(obj_error("v 0 0 0\nv 1 0 0\nl 1 2\n").find("world.obj:3: unsupported OBJ statement 'l'"),
            std::string::npos);
  EXPECT_NE(obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n").find("world.obj:4:"), std::string::npos);
  EXPECT_NE(obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n").find("world.obj:4: bad face vertex '3x'"),
            std::string::npos);
  EXPECT_EQ(obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "");
}

TEST(TriangleMeshObj, ReadsAFileAndNamesAMissingOne) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("cairn_obj_" + std::to_string(::getpid()) + ".obj");
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\nbogus\n";
  }
  try {
    read_obj(path);
    ADD_FAILURE() << "bad line 5 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ":5: unsupported OBJ statement 'bogus' (expected v or f)");
  }
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n";
  }
  EXPECT_EQ(read_obj(path).triangles.size(), 1U);
  std::filesystem::remove(path);
  EXPECT_THROW(read_obj(path), std::runtime_error);
}

}  // namespace
}  // namespace cairn::mapping
