// Views merged into one model: a view whose pose is off by a few
// millimetres is pulled back onto the others, a view of something else and
// an empty view are refused, and what happened to each view is reported.

#include "nde5d/recon/multi_view.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "fixtures/shapes.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/depth/deproject.hpp"
#include "nde5d/depth/virtual_camera.hpp"

namespace nde5d::recon {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Mesh merged(const std::vector<Mesh>& parts) {
  Mesh out;
  for (const Mesh& m : parts) {
    const int offset = static_cast<int>(out.vertices.size());
    out.vertices.insert(out.vertices.end(), m.vertices.begin(), m.vertices.end());
    for (const Eigen::Vector3i& t : m.triangles)
      out.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  }
  return out;
}

// A plate with a post in one corner and a dome off centre: no symmetry maps
// it onto itself, so ICP has one answer.
Mesh part() {
  return merged({fixtures::box({-0.15, -0.1, 0.0}, {0.15, 0.1, 0.03}),
                 fixtures::box({0.07, 0.03, 0.03}, {0.12, 0.08, 0.1}),
                 fixtures::icosphere(0.04, 3, {-0.06, -0.02, 0.03})});
}

// What the virtual D435 sees of `mesh` from `T_world_camera`, deprojected
// with the pose the robot reported, `T_reported`.
PointCloud view_of(const Mesh& mesh, const Pose& T_world_camera, const Pose& T_reported,
                   unsigned seed) {
  const raycast::Scene scene(mesh);
  depth::CameraModel camera = depth::d435_848x480();
  camera.is_noisy = false;  // the loop is under test here, not ICP's noise tolerance
  return depth::deproject(depth::render_depth(scene, mesh, camera, T_world_camera, seed),
                          camera.intrinsics, T_reported);
}

Pose displacement(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

struct Capture {
  // Three cameras 30 deg apart, 40 deg above the table (the first three of
  // twelve): low enough to see the walls that fix the part's heading.
  std::vector<Pose> poses = depth::ellipsoid_views({0, 0, 0.02}, {0.45, 0.45, 0.6}, 12, 0.7);
  // View 1's reported pose is off by 2 deg and 8 mm.
  Pose error = displacement(2 * kDeg, {0.3, -1.0, 0.5}, {0.006, -0.004, 0.003});
  std::vector<CapturedView> views;
};

// Views 0-2 of the part (view 1 with a wrong pose), 3 of a ball hanging
// 25 cm above it, 4 empty.
const Capture& capture() {
  static const Capture c = [] {
    Capture c;
    const Mesh p = part();
    c.poses.resize(3);
    for (size_t i = 0; i < 3; ++i) {
      const Pose reported = i == 1 ? c.error * c.poses[i] : c.poses[i];
      // Depth quantisation (1 mm steps), as measure_scale finds it.
      c.views.push_back(
          {view_of(p, c.poses[i], reported, static_cast<unsigned>(i + 1)), reported, true, 0.0003});
    }
    const Mesh ball = fixtures::icosphere(0.08, 3, {0.0, 0.0, 0.3});
    c.views.push_back({view_of(ball, c.poses[0], c.poses[0], 9), c.poses[0], true});
    c.views.push_back({PointCloud{}, c.poses[2], true});
    return c;
  }();
  return c;
}

TEST(RegisterViews, WrongPoseIsCorrectedAndStrangersAreRefused) {
  const Capture& c = capture();
  ASSERT_GT(c.views[3].cloud.points.size(), 1000u);
  const RegisteredViews r = register_views(c.views, RegisterViewsOptions{});
  ASSERT_EQ(r.reports.size(), 5u);
  for (size_t i = 0; i < r.reports.size(); ++i) EXPECT_EQ(r.reports[i].index, i);

  // All views have poses: registered at once, none privileged. The views
  // come to agree: the wrong pose's correction, relative to the first
  // view's, undoes its error within 1 mm and 0.2 deg, and the right pose
  // stays within 1 mm of the first.
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(r.reports[i].method, ViewMethod::joint) << i;
  const Pose first = r.reports[0].T_model_view;
  const ViewRegistration& wrong = r.reports[1];
  ASSERT_TRUE(wrong.is_accepted());
  const Pose residual = first.inverse() * wrong.T_model_view * c.error;
  EXPECT_LT(residual.translation().norm(), 0.001);
  EXPECT_LT(Eigen::AngleAxisd(residual.linear()).angle(), 0.2 * kDeg);
  EXPECT_GT(wrong.fitness, 0.9);
  EXPECT_LT((first.inverse() * r.views[1].camera_position - c.poses[1].translation()).norm(),
            0.002);
  const ViewRegistration& right = r.reports[2];
  ASSERT_TRUE(right.is_accepted());
  EXPECT_LT((first.inverse() * right.T_model_view).translation().norm(), 0.001);

  EXPECT_EQ(r.reports[3].refusal, ViewRefusal::low_fitness);
  EXPECT_LT(r.reports[3].fitness, RegisterViewsOptions{}.min_fitness);
  EXPECT_EQ(r.reports[4].method, ViewMethod::none);
  EXPECT_EQ(r.reports[4].refusal, ViewRefusal::no_points);

  // The model is the three accepted views, point for point.
  ASSERT_EQ(r.views.size(), 3u);
  size_t points = 0;
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.views[i].cloud.points.size(), c.views[i].cloud.points.size());
    points += c.views[i].cloud.points.size();
  }
  EXPECT_EQ(r.merged.points.size(), points);
  EXPECT_EQ(r.merged.points[points - 1], r.views[2].cloud.points.back());
  EXPECT_EQ(r.colors, MergedColors::none);
}

TEST(RegisterViews, WithoutRefinementKnownPosesAreTakenAsGiven) {
  const Capture& c = capture();
  RegisterViewsOptions o;
  o.refine = false;
  const std::vector<CapturedView> views(c.views.begin(), c.views.begin() + 4);
  const RegisteredViews r = register_views(views, o);
  ASSERT_EQ(r.views.size(), 4u);  // the ball too: nothing checks it
  for (const ViewRegistration& v : r.reports) {
    EXPECT_EQ(v.method, ViewMethod::as_given);
    EXPECT_TRUE(v.is_accepted());
    EXPECT_DOUBLE_EQ(v.fitness, 0.0);
  }
  EXPECT_EQ(r.views[1].cloud.points, c.views[1].cloud.points);
}

TEST(RegisterViews, FirstViewWithoutAPoseDefinesTheFrame) {
  const Capture& c = capture();
  // The part as the first camera saw it, in that camera's frame.
  std::vector<CapturedView> views = {
      {view_of(part(), c.poses[0], Pose::Identity(), 1), Pose::Identity(), false}};
  const RegisteredViews r = register_views(views, RegisterViewsOptions{});
  ASSERT_EQ(r.reports.size(), 1u);
  EXPECT_EQ(r.reports[0].method, ViewMethod::defines_frame);
  EXPECT_FALSE(r.reports[0].has_pose);
  EXPECT_TRUE(r.reports[0].is_accepted());
  EXPECT_EQ(r.views[0].camera_position, Eigen::Vector3d::Zero());
}

TEST(RegisterViews, BadOptionsNameTheirField) {
  RegisterViewsOptions o;
  o.icp.max_correspondence_m.clear();
  try {
    (void)register_views({}, o);
    FAIL() << "no ICP distance accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("icp.max_correspondence", 0), 0u) << e.what();
  }
  o = RegisterViewsOptions{};
  o.min_fitness = 1.5;
  EXPECT_THROW((void)register_views({}, o), OptionError);
}

}  // namespace
}  // namespace nde5d::recon
