#include "nde5d/recon/registration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d::recon {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Surfel {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
};

// Area-weighted uniform sampling of a mesh surface, keeping only the samples
// `keep` accepts (used to cut the part of a shape buried in another).
template <class Keep>
void sample(const Mesh& mesh, int count, std::mt19937& rng, const Keep& keep,
            std::vector<Surfel>& out) {
  std::vector<double> areas;
  for (int f = 0; f < static_cast<int>(mesh.triangles.size()); ++f)
    areas.push_back(face_normal_area(mesh, f).norm());
  std::discrete_distribution<int> pick(areas.begin(), areas.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    const int f = pick(rng);
    const Eigen::Vector3i& t = mesh.triangles[static_cast<size_t>(f)];
    double u = unit(rng);
    double v = unit(rng);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<size_t>(t[2])];
    const Eigen::Vector3d p = a + u * (b - a) + v * (c - a);
    if (keep(p)) out.push_back({p, face_normal_area(mesh, f).normalized()});
  }
}

// A 0.4 x 0.3 m plate carrying a tall post in one corner, a low bar along
// one edge and a dome off centre: no symmetry maps it onto itself.
std::vector<Surfel> test_object(int points, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Surfel> out;
  const double top = 0.02;
  const auto all = [](const Eigen::Vector3d&) { return true; };
  const double n = points;
  sample(fixtures::box({-0.2, -0.15, -0.02}, {0.2, 0.15, top}), static_cast<int>(0.55 * n), rng,
         all, out);
  sample(fixtures::box({0.1, 0.06, top}, {0.17, 0.12, 0.17}), static_cast<int>(0.2 * n), rng, all,
         out);
  sample(fixtures::box({-0.18, -0.13, top}, {0.0, -0.08, 0.07}), static_cast<int>(0.13 * n), rng,
         all, out);
  sample(
      fixtures::icosphere(0.06, 3, {-0.07, 0.05, top}), static_cast<int>(0.2 * n), rng,
      [top](const Eigen::Vector3d& p) { return p.z() > top; }, out);
  return out;
}

// The cloud a sensor at pose T_object_sensor^-1 would report: the surfels
// moved into the sensor frame with 1 mm Gaussian noise, keeping only those
// `visible` accepts (in object coordinates).
template <class Visible>
PointCloud observe(const std::vector<Surfel>& object, const Pose& T_sensor_object, unsigned seed,
                   const Visible& visible) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.001);
  PointCloud cloud;
  for (const Surfel& s : object) {
    if (!visible(s)) continue;
    const Eigen::Vector3d jitter(noise(rng), noise(rng), noise(rng));
    cloud.points.push_back(T_sensor_object * (s.point + jitter));
  }
  return cloud;
}

PointCloud observe(const std::vector<Surfel>& object, const Pose& T_sensor_object, unsigned seed) {
  return observe(object, T_sensor_object, seed, [](const Surfel&) { return true; });
}

Pose displacement(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

double rotation_error_rad(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// RMSE between the source points mapped by the estimate and by the truth:
// the registration error itself, free of the sensor noise.
double rmse(const PointCloud& source, const Pose& estimate, const Pose& truth) {
  double sum = 0.0;
  for (const Eigen::Vector3d& p : source.points) sum += (estimate * p - truth * p).squaredNorm();
  return std::sqrt(sum / static_cast<double>(source.points.size()));
}

// Open3D's inlier RMSE is the nearest-neighbour distance between the two
// clouds. Both carry 1 mm of noise per axis, so even the true pose leaves
// about sqrt(2 * 3) * 1 mm = 2.4 mm (measured 2.3 mm here, with the pose
// within 0.2 mm of the truth). The registration error itself is checked
// against ground truth with rmse().
constexpr double kInlierRmseAtTruthM = 0.0025;

class Registration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new std::vector<Surfel>(test_object(30000, 7));
    target_ = new PointCloud(observe(*model_, Pose::Identity(), 11));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete target_;
    model_ = nullptr;
    target_ = nullptr;
  }
  // A second, independent sampling of the same object, so that source and
  // target share no point.
  static const std::vector<Surfel>& source_model() {
    static const std::vector<Surfel> m = test_object(12000, 8);
    return m;
  }
  static std::vector<Surfel>* model_;
  static PointCloud* target_;
};
std::vector<Surfel>* Registration::model_ = nullptr;
PointCloud* Registration::target_ = nullptr;

TEST_F(Registration, IcpRecoversSmallPerturbation) {
  const Pose truth = displacement(20 * kDeg, {0.2, -0.4, 1.0}, {0.05, -0.03, 0.1});
  const PointCloud source = observe(source_model(), truth.inverse(), 21);
  const Pose initial =
      displacement(3 * kDeg, {1.0, 0.5, -0.3}, Eigen::Vector3d(0.012, -0.01, 0.013)) * truth;
  ASSERT_NEAR((initial.translation() - truth.translation()).norm(), 0.02, 0.005);

  const RegistrationResult r = refine_icp(source, *target_, initial, IcpOptions{});
  const double rot_deg = rotation_error_rad(r.T_target_source, truth) / kDeg;
  const double trans_m = (r.T_target_source.translation() - truth.translation()).norm();
  RecordProperty("rotation_error_deg", std::to_string(rot_deg));
  RecordProperty("translation_error_m", std::to_string(trans_m));
  RecordProperty("icp_inlier_rmse_m", std::to_string(r.inlier_rmse_m));
  EXPECT_LT(rot_deg, 0.2);
  EXPECT_LT(trans_m, 0.001);
  EXPECT_LE(r.inlier_rmse_m, kInlierRmseAtTruthM);
  EXPECT_GT(r.fitness, 0.95);
  EXPECT_TRUE(r.T_target_source.linear().isUnitary(1e-12));
}

TEST_F(Registration, IcpEstimatesMissingTargetNormals) {
  // Point-to-plane without target normals silently returns the initial
  // pose; refine_icp must estimate them, so a 1 cm shift gets corrected.
  const Pose truth = displacement(0.0, Eigen::Vector3d::UnitZ(), {0.01, 0.0, 0.0});
  const PointCloud source = observe(source_model(), truth.inverse(), 22);
  const RegistrationResult r = refine_icp(source, *target_, Pose::Identity(), IcpOptions{});
  EXPECT_LT((r.T_target_source.translation() - truth.translation()).norm(), 0.001);
}

// A 7 mm wall seen from both sides: one view sees the inner face and the
// top, another the outer face and the top. Nearest-point ICP pulls the outer
// face onto the inner one, 7 mm away; with the normals each view's camera
// gives, the faces are told apart and the view stays where its pose put it.
TEST(RegistrationThinWall, FacesOfAThinWallAreNotMatchedToEachOther) {
  const Mesh wall = fixtures::box({-0.15, -0.007, 0.0}, {0.15, 0.0, 0.12});
  std::mt19937 rng(5);
  std::vector<Surfel> surfels;
  sample(
      wall, 40000, rng, [](const Eigen::Vector3d&) { return true; }, surfels);
  std::normal_distribution<double> noise(0.0, 0.0005);
  const auto view = [&](double side) {
    PointCloud c;
    for (const Surfel& s : surfels)
      if (s.normal.y() * side > 0.5 || s.normal.z() > 0.5) {
        c.points.push_back(s.point + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
        c.normals.push_back(s.normal);
      }
    return c;
  };
  const PointCloud inner = view(+1.0), outer = view(-1.0);
  const Pose initial = displacement(0.0, Eigen::Vector3d::UnitZ(), {0.001, 0.0, 0.0});
  const RegistrationResult r = refine_icp(outer, inner, initial, IcpOptions{});
  PointCloud unoriented = outer;
  unoriented.normals.clear();
  const RegistrationResult plain = refine_icp(unoriented, inner, initial, IcpOptions{});
  RecordProperty("oriented_shift_y_m", std::to_string(r.T_target_source.translation().y()));
  RecordProperty("unoriented_shift_y_m", std::to_string(plain.T_target_source.translation().y()));
  EXPECT_LT(std::abs(r.T_target_source.translation().y()), 0.001);
  EXPECT_LT(rotation_error_rad(r.T_target_source, Pose::Identity()), 0.5 * kDeg);
}

// A gently curved sheet (radii 1.5 m and 3 m, 0.3 m square) holds a view
// across it and in tilt, but barely along it or about its normal:
// there a view with an exact pose, matched against another noisy view,
// would go where the noise takes it. With max_motion_noise ICP leaves those
// motions as given and still corrects the held ones.
TEST(RegistrationWeakDirections, SlidesTheSurfaceDoesNotHoldStayAsGiven) {
  Mesh sheet = fixtures::plane(0.3, 0.3, 60, 60);
  for (Eigen::Vector3d& v : sheet.vertices)
    v.z() = v.x() * v.x() / (2 * 1.5) + v.y() * v.y() / (2 * 3.0);
  const auto sampled = [&](unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<Surfel> surfels;
    sample(
        sheet, 20000, rng, [](const Eigen::Vector3d&) { return true; }, surfels);
    std::normal_distribution<double> noise(0.0, 0.0015);
    PointCloud c;
    for (const Surfel& s : surfels) {
      c.points.push_back(s.point + s.normal * noise(rng));
      c.normals.push_back(s.normal);
    }
    return c;
  };
  const PointCloud target = sampled(1), source = sampled(2);
  IcpOptions held;
  held.max_motion_noise_m = 0.005;
  held.noise_m = 0.0015;
  const auto moved = [&](const Pose& T, const Pose& truth) {
    double most = 0;
    for (const Eigen::Vector3d& p : source.points)
      most = std::max(most, (T * p - truth * p).norm());
    return most;
  };
  // The exact pose: nothing held is wrong, so nothing moves by more than the
  // noise's share.
  const Pose exact = refine_icp(source, target, Pose::Identity(), held).T_target_source;
  const Pose free = refine_icp(source, target, Pose::Identity(), IcpOptions{}).T_target_source;
  RecordProperty("exact_moved_held_m", std::to_string(moved(exact, Pose::Identity())));
  RecordProperty("exact_moved_free_m", std::to_string(moved(free, Pose::Identity())));
  EXPECT_LT(moved(exact, Pose::Identity()), 0.0003);
  // Off across the sheet and in tilt: corrected.
  const Pose off = displacement(0.4 * kDeg, Eigen::Vector3d::UnitY(), {0.0, 0.0, 0.002});
  const Pose fixed = refine_icp(source, target, off, held).T_target_source;
  EXPECT_LT(moved(fixed, Pose::Identity()), 0.0005);
  EXPECT_GT(moved(off, Pose::Identity()), 0.003);
  // Out of range.
  held.max_motion_noise_m = -1.0;
  EXPECT_THROW((void)refine_icp(source, target, Pose::Identity(), held), OptionError);
  held.max_motion_noise_m = 0.005;
  held.noise_m = -1.0;
  EXPECT_THROW((void)refine_icp(source, target, Pose::Identity(), held), OptionError);
}

TEST_F(Registration, GlobalRecoversLargeDisplacements) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> angle(10 * kDeg, 30 * kDeg);
  std::uniform_real_distribution<double> length(0.05, 0.2);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
    const Eigen::Vector3d dir = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    // The first case sits on the limits the issue names: 30 deg and 0.2 m.
    const double a = k == 0 ? 30 * kDeg : angle(rng);
    const double l = k == 0 ? 0.2 : length(rng);
    const Pose truth = displacement(a, axis, l * dir);
    const PointCloud source =
        observe(source_model(), truth.inverse(), 100 + static_cast<unsigned>(k));

    GlobalOptions g;
    g.seed = static_cast<unsigned>(k + 1);
    const RegistrationResult r = register_global(source, *target_, g, IcpOptions{});
    const double err = rmse(source, r.T_target_source, truth);
    RecordProperty("global_rmse_m_" + std::to_string(k), std::to_string(err));
    RecordProperty("global_inlier_rmse_m_" + std::to_string(k), std::to_string(r.inlier_rmse_m));
    EXPECT_LE(err, 0.002) << "case " << k << ": " << a / kDeg << " deg, " << l << " m";
    EXPECT_LE(r.inlier_rmse_m, kInlierRmseAtTruthM) << "case " << k;
    EXPECT_GT(r.fitness, 0.9) << "case " << k;
  }
}

TEST_F(Registration, PartialViewRegistersOntoFullModel) {
  // What a camera above and to one side sees: only surfaces facing it.
  const Eigen::Vector3d towards_camera = Eigen::Vector3d(0.5, -0.6, 1.0).normalized();
  const auto facing = [&](const Surfel& s) { return s.normal.dot(towards_camera) > 0.2; };
  const Pose truth = displacement(25 * kDeg, {-0.3, 1.0, 0.4}, {-0.08, 0.12, 0.05});
  const PointCloud view = observe(source_model(), truth.inverse(), 31, facing);
  ASSERT_LT(view.points.size(), source_model().size() * 3 / 4);
  ASSERT_GT(view.points.size(), 2000U);

  const RegistrationResult r = register_global(view, *target_, GlobalOptions{}, IcpOptions{});
  const double err = rmse(view, r.T_target_source, truth);
  RecordProperty("partial_rmse_m", std::to_string(err));
  RecordProperty("partial_inlier_rmse_m", std::to_string(r.inlier_rmse_m));
  RecordProperty("partial_fitness", std::to_string(r.fitness));
  EXPECT_LE(err, 0.002);
  EXPECT_LT(rotation_error_rad(r.T_target_source, truth), 0.5 * kDeg);
  // Every point of the view lies on the model.
  EXPECT_GT(r.fitness, 0.95);
  EXPECT_LE(r.inlier_rmse_m, kInlierRmseAtTruthM);
}

TEST_F(Registration, EmptyCloudThrows) {
  const PointCloud empty;
  EXPECT_THROW(refine_icp(empty, *target_, Pose::Identity(), IcpOptions{}), InputError);
  EXPECT_THROW(refine_icp(*target_, empty, Pose::Identity(), IcpOptions{}), InputError);
  EXPECT_THROW(register_global(empty, *target_, GlobalOptions{}, IcpOptions{}), InputError);
  EXPECT_THROW(register_global(*target_, empty, GlobalOptions{}, IcpOptions{}), InputError);
  try {
    refine_icp(empty, *target_, Pose::Identity(), IcpOptions{});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("source"), std::string::npos) << e.what();
  }
}

TEST_F(Registration, BadOptionsThrow) {
  IcpOptions icp;
  icp.max_correspondence_m.clear();
  EXPECT_THROW(refine_icp(*target_, *target_, Pose::Identity(), icp), OptionError);
  GlobalOptions g;
  g.voxel_m = 0.0;
  EXPECT_THROW(register_global(*target_, *target_, g, IcpOptions{}), OptionError);
}

}  // namespace
}  // namespace nde5d::recon
