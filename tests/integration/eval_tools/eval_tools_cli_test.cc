// `cairn eval map-accuracy` and `cairn eval plot` on what cairn-sim writes for the ramps course (3 s):
// its world mesh, and its ground truth. There is no map from the simulator alone, so the test makes
// one: area-uniform samples of the world mesh with Gaussian noise of known sigma plus a block of
// points far above the course (outliers), and checks the command's JSON against what that noise gives.
// The plot command gets the ground truth and a drifting copy of it and must write two PNGs that
// decode, have the stated size, and show coloured estimate dots.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cairo.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cairn/mapping/evaluation/map_accuracy.h"
#include "cairn/mapping/evaluation/triangle_mesh.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "cairn/mapping/point_cloud_ply.h"

namespace cairn {
namespace {

namespace fs = std::filesystem;

constexpr double kNoiseSigmaM = 0.02;
constexpr std::size_t kSurfacePoints = 300000;
constexpr std::size_t kOutlierPoints = 1000;

// "'BINARY_DIR/tools/cli/cairn' ", ready for arguments (built with += : GCC 12's -Wrestrict misfires on
// "'" + std::string temporaries).
std::string cairn_command() {
  std::string command = "'";
  command += CAIRN_BINARY_DIR;
  command += "/tools/cli/cairn' ";
  return command;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Exit status of a shell command (-1 if it did not exit normally).
int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class EvalTools : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("cairn_eval_tools_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const std::string command = std::string("'") + CAIRN_SIM_BINARY + "' '" + CAIRN_SOURCE_DIR +
                                "/tools/sim/scenarios/ramps.yaml' --seed 1 --duration 3 --record '" +
                                (dir_ / "ramps.mcap").string() + "' --ground-truth '" + (dir_ / "ramps.tum").string() +
                                "' --world-mesh '" + (dir_ / "world.obj").string() + "' > '" +
                                (dir_ / "sim.log").string() + "' 2>&1";
    sim_status_ = run(command);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override { ASSERT_EQ(sim_status_, 0) << read_text(dir_ / "sim.log"); }

  static fs::path dir_;
  static int sim_status_;
};

fs::path EvalTools::dir_;
int EvalTools::sim_status_ = -1;

TEST_F(EvalTools, MapAccuracyOfANoisyMeshSampleMatchesItsNoise) {
  const mapping::TriangleMesh world = mapping::read_obj(dir_ / "world.obj");
  ASSERT_GT(world.triangles.size(), 10U);
  double top_z = -1e9;
  for (const Eigen::Vector3d& v : world.vertices) top_z = std::max(top_z, v.z());

  std::mt19937_64 random(42);
  std::normal_distribution<double> noise(0.0, kNoiseSigmaM);
  std::vector<mapping::VoxelPoint> cloud;
  for (const Eigen::Vector3d& s : mapping::sample_mesh_surface(world, kSurfacePoints, 42)) {
    mapping::VoxelPoint p;
    p.position_in_map = (s + Eigen::Vector3d(noise(random), noise(random), noise(random))).cast<float>();
    p.count = 1;
    cloud.push_back(p);
  }
  // Outliers: 3 m above the highest vertex, so farther than --max-distance 0.5 from every triangle.
  const std::vector<Eigen::Vector3d> above = mapping::sample_mesh_surface(world, kOutlierPoints, 43);
  for (const Eigen::Vector3d& s : above) {
    mapping::VoxelPoint p;
    p.position_in_map = Eigen::Vector3f(static_cast<float>(s.x()), static_cast<float>(s.y()), static_cast<float>(top_z + 3.0));
    cloud.push_back(p);
  }
  mapping::write_ply_binary(dir_ / "map.ply", cloud);

  const fs::path json_file = dir_ / "accuracy.json";
  const std::string command = cairn_command() + "eval map-accuracy '" + (dir_ / "map.ply").string() + "' '" +
                              (dir_ / "world.obj").string() + "' --max-distance 0.5 --json > '" + json_file.string() +
                              "' 2> '" + (dir_ / "accuracy.err").string() + "'";
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run(command), 0) << read_text(dir_ / "accuracy.err");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json j = nlohmann::json::parse(read_text(json_file));
  std::printf("cairn eval map-accuracy: %zu points against %zu triangles in %.2f s wall: %s\n", cloud.size(),
              world.triangles.size(), wall_s, j.dump().c_str());

  EXPECT_EQ(j.at("map_points").get<std::size_t>(), kSurfacePoints + kOutlierPoints);
  EXPECT_EQ(j.at("outliers").get<std::size_t>(), kOutlierPoints);
  EXPECT_EQ(j.at("max_distance_m").get<double>(), 0.5);
  const nlohmann::json& a = j.at("accuracy_m");
  EXPECT_EQ(a.at("count").get<std::size_t>(), kSurfacePoints);
  // Away from edges the distance is |normal component of the noise|: half-normal with sigma 2 cm, i.e.
  // RMSE sigma, mean sigma sqrt(2/pi) = 1.60 cm, median 0.674 sigma = 1.35 cm, p95 1.96 sigma = 3.92 cm.
  // Near edges and corners a point can be closer to another face, so the figures may only be a bit lower.
  EXPECT_GT(a.at("rmse").get<double>(), 0.9 * kNoiseSigmaM);
  EXPECT_LT(a.at("rmse").get<double>(), 1.02 * kNoiseSigmaM);
  EXPECT_GT(a.at("mean").get<double>(), 0.9 * 0.798 * kNoiseSigmaM);
  EXPECT_LT(a.at("mean").get<double>(), 1.02 * 0.798 * kNoiseSigmaM);
  EXPECT_GT(a.at("median").get<double>(), 0.9 * 0.674 * kNoiseSigmaM);
  EXPECT_LT(a.at("median").get<double>(), 1.03 * 0.674 * kNoiseSigmaM);
  EXPECT_GT(a.at("p95").get<double>(), 0.9 * 1.96 * kNoiseSigmaM);
  EXPECT_LT(a.at("p95").get<double>(), 1.03 * 1.96 * kNoiseSigmaM);
  EXPECT_LT(a.at("max").get<double>(), 0.5);
  // Fractions are of all map points, outliers included: of the surface points at least P(|n| < 2.5 sigma)
  // = 0.9876 (more near edges), none of the outliers.
  const double surface_share = static_cast<double>(kSurfacePoints) / (kSurfacePoints + kOutlierPoints);
  EXPECT_GT(j.at("fraction_within_m").at("0.05").get<double>(), 0.985 * surface_share);
  EXPECT_LT(j.at("fraction_within_m").at("0.05").get<double>(), surface_share);
  EXPECT_NEAR(j.at("fraction_within_m").at("0.20").get<double>(), surface_share, 1e-6);
  const nlohmann::json& c = j.at("completeness");
  EXPECT_EQ(c.at("radius_m").get<double>(), 0.10);
  EXPECT_GT(c.at("fraction").get<double>(), 0.95);
  EXPECT_LE(c.at("fraction").get<double>(), 1.0);
  EXPECT_EQ(j.at("mesh").at("triangles").get<std::size_t>(), world.triangles.size());

  // The text form says which number is which.
  const fs::path text_file = dir_ / "accuracy.txt";
  ASSERT_EQ(run(cairn_command() + "eval map-accuracy '" + (dir_ / "map.ply").string() + "' '" +
                (dir_ / "world.obj").string() + "' > '" + text_file.string() + "'"),
            0);
  const std::string text = read_text(text_file);
  EXPECT_NE(text.find("accuracy (map point -> nearest mesh triangle"), std::string::npos) << text;
  EXPECT_NE(text.find("completeness (mesh surface samples with a map point within 0.1 m)"), std::string::npos) << text;
}

// A map in the odometry frame (the robot's start pose as origin) is moved into the world frame through
// its trajectory and the ground truth before it is compared with the mesh.
TEST_F(EvalTools, MapAccuracyMovesAnOdometryFrameMapIntoTheWorldThroughItsTrajectory) {
  const mapping::TriangleMesh world = mapping::read_obj(dir_ / "world.obj");
  const Result<mapping::Trajectory3d> truth = mapping::read_tum_trajectory_file((dir_ / "ramps.tum").string());
  ASSERT_TRUE(truth.ok()) << truth.error().message;
  ASSERT_GT(truth->size(), 100U);
  // The odometry frame: the ground truth's pose at 0.5 s is its origin.
  const Rigid3d T_world_odom = (*truth)[100].T_world_sensor;
  const Rigid3d T_odom_world = T_world_odom.inverse();
  std::vector<mapping::VoxelPoint> cloud;
  for (const Eigen::Vector3d& s : mapping::sample_mesh_surface(world, 20000, 7)) {
    mapping::VoxelPoint p;
    p.position_in_map = (T_odom_world * s).cast<float>();
    cloud.push_back(p);
  }
  mapping::write_ply_binary(dir_ / "odom_map.ply", cloud);
  mapping::Trajectory3d in_odom;
  for (std::size_t i = 100; i < truth->size(); i += 20) in_odom.push_back({(*truth)[i].stamp, T_odom_world * (*truth)[i].T_world_sensor});
  ASSERT_TRUE(mapping::write_tum_trajectory_file((dir_ / "odom.tum").string(), in_odom).ok());

  const auto rmse = [this](const std::string& extra) {
    const fs::path out = dir_ / "moved.json";
    EXPECT_EQ(run(cairn_command() + "eval map-accuracy '" + (dir_ / "odom_map.ply").string() + "' '" +
                  (dir_ / "world.obj").string() + "' --surface-samples 1000 --json " + extra + " > '" + out.string() + "'"),
              0);
    return nlohmann::json::parse(read_text(out)).at("accuracy_m").at("rmse").get<double>();
  };
  const std::string with = "--trajectory '" + (dir_ / "odom.tum").string() + "' --ground-truth '" +
                           (dir_ / "ramps.tum").string() + "'";
  EXPECT_GT(rmse(""), 0.2);  // left in the odometry frame it misses the walls
  EXPECT_LT(rmse(with + " --align first"), 1e-3);
  EXPECT_LT(rmse(with + " --align se3"), 1e-3);
}

TEST_F(EvalTools, MapAccuracyNamesTheLineOfABadWorldMesh) {
  std::string obj = read_text(dir_ / "world.obj");
  std::size_t lines_before = 0;
  for (const char ch : obj) lines_before += ch == '\n' ? 1 : 0;
  obj += "f 1 2 999999\n";
  const fs::path bad = dir_ / "bad.obj";
  std::ofstream(bad) << obj;
  std::vector<mapping::VoxelPoint> cloud(3);
  mapping::write_ply_binary(dir_ / "small.ply", cloud);
  const fs::path err = dir_ / "bad.err";
  EXPECT_EQ(run(cairn_command() + "eval map-accuracy '" + (dir_ / "small.ply").string() + "' '" + bad.string() +
                "' 2> '" + err.string() + "'"),
            1);
  const std::string message = read_text(err);
  EXPECT_NE(message.find(bad.string() + ":" + std::to_string(lines_before + 1) + ": face vertex 999999 out of range"),
            std::string::npos)
      << message;
}

struct PngImage {
  int width = 0;
  int height = 0;
  std::size_t coloured_pixels = 0;  // pixels whose channels differ by more than 60 (neither white, grey nor black)
};

// Checks the PNG signature and the IHDR chunk by hand, then decodes the file with cairo.
PngImage inspect_png(const fs::path& path) {
  const std::string bytes = read_text(path);
  PngImage image;
  static constexpr std::array<unsigned char, 8> kSignature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  EXPECT_GE(bytes.size(), 33U) << path;
  if (bytes.size() < 33) return image;
  for (std::size_t i = 0; i < kSignature.size(); ++i) EXPECT_EQ(static_cast<unsigned char>(bytes[i]), kSignature[i]) << i;
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  EXPECT_EQ(be32(8), 13U);  // IHDR length
  image.width = static_cast<int>(be32(16));
  image.height = static_cast<int>(be32(20));
  cairo_surface_t* surface = cairo_image_surface_create_from_png(path.string().c_str());
  EXPECT_EQ(cairo_surface_status(surface), CAIRO_STATUS_SUCCESS) << path;
  if (cairo_surface_status(surface) == CAIRO_STATUS_SUCCESS) {
    EXPECT_EQ(cairo_image_surface_get_width(surface), image.width);
    EXPECT_EQ(cairo_image_surface_get_height(surface), image.height);
    const unsigned char* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const unsigned char* px = data + y * stride + 4 * x;  // B G R (A) in native-endian 32-bit words
        const int lo = std::min({px[0], px[1], px[2]});
        const int hi = std::max({px[0], px[1], px[2]});
        if (hi - lo > 60) ++image.coloured_pixels;
      }
    }
  }
  cairo_surface_destroy(surface);
  return image;
}

TEST_F(EvalTools, PlotWritesATopViewAndAnErrorFigure) {
  const Result<mapping::Trajectory3d> truth = mapping::read_tum_trajectory_file((dir_ / "ramps.tum").string());
  ASSERT_TRUE(truth.ok()) << truth.error().message;
  ASSERT_GT(truth->size(), 100U);
  // Estimate: every second ground-truth pose, drifting sideways by 5 cm per second.
  mapping::Trajectory3d estimate;
  const Time start = truth->front().stamp;
  for (std::size_t i = 0; i < truth->size(); i += 2) {
    mapping::StampedPose3d p = (*truth)[i];
    const double t = (p.stamp - start).to_seconds();
    p.T_world_sensor = Rigid3d(p.T_world_sensor.translation() + Eigen::Vector3d(0, 0.05 * t, 0), p.T_world_sensor.rotation());
    estimate.push_back(p);
  }
  ASSERT_TRUE(mapping::write_tum_trajectory_file((dir_ / "estimate.tum").string(), estimate).ok());
  const std::string prefix = (dir_ / "figure").string();
  const fs::path log = dir_ / "plot.log";
  ASSERT_EQ(run(cairn_command() + "eval plot '" + (dir_ / "estimate.tum").string() + "' '" +
                (dir_ / "ramps.tum").string() + "' --output '" + prefix + "' --alignment none > '" + log.string() +
                "' 2>&1"),
            0)
      << read_text(log);
  const std::string printed = read_text(log);
  EXPECT_NE(printed.find("RPE 0.5 s over"), std::string::npos) << printed;
  for (const char* suffix : {"-top.png", "-error.png"}) {
    const PngImage png = inspect_png(prefix + suffix);
    EXPECT_GT(png.width, 0) << suffix;
    EXPECT_GT(png.height, 0) << suffix;
    // Coloured dots, colour bar or coloured lines: far more than stray anti-aliasing.
    EXPECT_GT(png.coloured_pixels, 2000U) << suffix;
  }
  // A missing reference file is a usage error of the command line (CLI11's exit status).
  EXPECT_NE(run(cairn_command() + "eval plot '" + (dir_ / "estimate.tum").string() + "' '" +
                (dir_ / "missing.tum").string() + "' --output '" + prefix + "' 2> /dev/null"),
            0);
}

}  // namespace
}  // namespace cairn
