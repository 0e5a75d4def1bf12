#include "nde5d/recon/joint_registration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <numbers>
#include <random>

#include "nde5d/core/error.hpp"

namespace nde5d::recon {
namespace {

// The half of an ellipsoid dome (semi-axes 10, 7 and 5 cm: no symmetry a
// view could slide along) that `camera` sees, about 5 mm apart, with
// Gaussian noise along the normal: exact points where the camera was. A
// box would not do: the views that see its +x face never see its -x face,
// so the surfaces alone cannot say how far apart those two groups of
// views sit along x.
JointView dome_view(const Eigen::Vector3d& camera, double noise, unsigned seed) {
  const Eigen::Vector3d axes(0.10, 0.07, 0.05);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  JointView v;
  v.noise_m = noise;
  for (double lat = 0.05; lat < 1.5; lat += 0.06)
    for (double lon = 0; lon < 2 * std::numbers::pi; lon += 0.06 / std::cos(lat)) {
      const Eigen::Vector3d u(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
                              std::sin(lat));
      const Eigen::Vector3d p = axes.cwiseProduct(u);
      const Eigen::Vector3d n = u.cwiseQuotient(axes).normalized();
      if (n.dot((camera - p).normalized()) < 0.2) continue;
      v.cloud.points.push_back(p + gauss(rng) * n);
      v.cloud.normals.push_back(n);
    }
  return v;
}

// A hand-eye error: a turn about the camera's centre, then a shift.
Pose hand_eye_error(const Eigen::Vector3d& camera, const Eigen::Vector3d& axis, double angle,
                    const Eigen::Vector3d& shift) {
  Pose E = Pose::Identity();
  E.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  E.translation() = camera - E.linear() * camera + shift;
  return E;
}

JointView moved(JointView v, const Pose& E) {
  for (auto& p : v.cloud.points) p = E * p;
  for (auto& n : v.cloud.normals) n = E.linear() * n;
  return v;
}

std::vector<Eigen::Vector3d> cameras() {
  return {{0.5, 0.3, 0.5}, {-0.5, 0.3, 0.5}, {-0.4, -0.4, 0.5}, {0.4, -0.4, 0.6}};
}

// How far two corrections disagree on the dome's bounding box corners.
double disagreement(const Pose& a, const Pose& b) {
  double worst = 0;
  for (double x : {-0.1, 0.1})
    for (double y : {-0.07, 0.07})
      for (double z : {0.0, 0.05}) {
        const Eigen::Vector3d p(x, y, z);
        worst = std::max(worst, (a * p - b * p).norm());
      }
  return worst;
}

// With exact poses the views agree already: the noise moves them by less
// than twice itself at the dome's extremes. (A Jacobian that let all views move together drifted
// noiseless views of the family's box by 4 mm.)
TEST(JointRegistration, ExactPosesStayWithinTheNoise) {
  for (double noise : {0.0001, 0.0005}) {
    std::vector<JointView> views;
    unsigned seed = 1;
    for (const auto& c : cameras()) views.push_back(dome_view(c, noise, seed++));
    const JointResult r = register_jointly(views, JointOptions{});
    for (size_t i = 0; i < views.size(); ++i)
      EXPECT_LT(disagreement(r.corrections[i], Pose::Identity()), 2 * noise)
          << "view " << i << ", noise " << noise;
  }
}

// Errors of 0.2-0.5 degrees and 1-2 mm about the cameras (3-7 mm at the
// dome): the views come to agree to under a third of that (the dome's
// gentle curvature holds its slides weakly, and they move only part of the
// way; a fresh family box moved 95 % of its way), and the model
// stays where the poses put it, within what one view's error moves it.
TEST(JointRegistration, HandEyeErrorsAreCorrectedAndTheModelStaysPut) {
  const std::vector<Eigen::Vector3d> c = cameras();
  const std::vector<Eigen::Vector3d> axes = {{1, 2, 0}, {0, 1, 1}, {1, 0, -1}, {2, -1, 1}};
  const std::vector<Eigen::Vector3d> shifts = {
      {0.002, 0, 0}, {0, -0.0015, 0.001}, {-0.001, 0.001, 0}, {0, 0, -0.002}};
  const std::vector<double> angles = {0.4, -0.5, 0.3, -0.2};
  std::vector<JointView> given;
  std::vector<Pose> error;
  for (size_t i = 0; i < c.size(); ++i) {
    error.push_back(hand_eye_error(c[i], axes[i], angles[i] * std::numbers::pi / 180, shifts[i]));
    given.push_back(moved(dome_view(c[i], 0.0005, static_cast<unsigned>(i + 1)), error[i]));
  }
  const JointResult r = register_jointly(given, JointOptions{});
  double before = 0, after = 0, largest_error = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    largest_error = std::max(largest_error, disagreement(error[i], Pose::Identity()));
    for (size_t j = 0; j < i; ++j) {
      before = std::max(before, disagreement(error[i], error[j]));
      // Each correction composed with its error maps the truth onto the model.
      after =
          std::max(after, disagreement(r.corrections[i] * error[i], r.corrections[j] * error[j]));
    }
  }
  std::printf("views disagree by %.2f mm before, %.2f mm after\n", before * 1e3, after * 1e3);
  EXPECT_LT(after, before / 3);
  EXPECT_LT(disagreement(r.corrections[0] * error[0], Pose::Identity()), largest_error);
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_GT(r.fitness[i], r.initial_fitness[i] - 0.01) << i;
    EXPECT_LT(r.rmse_m[i], r.initial_rmse_m[i]) << i;
  }
}

TEST(JointRegistration, BadOptionsAreRefusedAndNoViewsAreNoWork) {
  const std::vector<JointView> views = {dome_view(cameras()[0], 0.0005, 1)};
  JointOptions o;
  o.max_correspondence_m = {};
  EXPECT_THROW(register_jointly(views, o), OptionError);
  o = JointOptions{};
  o.half_correction_noise_m = 0;
  EXPECT_THROW(register_jointly(views, o), OptionError);
  JointView no_normals = views[0];
  no_normals.cloud.normals.clear();
  EXPECT_THROW(register_jointly({no_normals}, JointOptions{}), InputError);
  EXPECT_TRUE(register_jointly({}, JointOptions{}).corrections.empty());
  // A lone view has nothing to fit and stays as given.
  const JointResult lone = register_jointly(views, JointOptions{});
  EXPECT_TRUE(lone.corrections[0].isApprox(Pose::Identity()));
  EXPECT_EQ(lone.fitness[0], 0.0);
}

}  // namespace
}  // namespace nde5d::recon
