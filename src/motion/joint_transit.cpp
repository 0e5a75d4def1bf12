#include "nde5d/motion/joint_transit.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <mutex>

#include "nde5d/motion/arm_check.hpp"

namespace nde5d::motion {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

kin::Joints joints_of(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  kin::Joints q;
  for (int k = 0; k < 6; ++k) q[k] = v->values[k];
  return q;
}

// A leg is valid when the straight joint move along it is clear: the same
// test the whole-path choice uses, sampled at the arm's bound.
class ClearMove : public ob::MotionValidator {
 public:
  ClearMove(const ob::SpaceInformationPtr& si,
            std::function<bool(const kin::Joints&, const kin::Joints&)> clear)
      : ob::MotionValidator(si), clear_(std::move(clear)) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok = clear_(joints_of(a), joints_of(b));
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b,
                   std::pair<ob::State*, double>& last_valid) const override {
    // No partial legs: the planner takes the leg or leaves it.
    const bool ok = checkMotion(a, b);
    if (!ok) {
      si_->copyState(last_valid.first, a);
      last_valid.second = 0.0;
    }
    return ok;
  }

 private:
  std::function<bool(const kin::Joints&, const kin::Joints&)> clear_;
};

}  // namespace

std::optional<std::vector<kin::Joints>> plan_joint_transit(
    const ArmModel& arm, const kin::RobotModel& robot, const Cell& cell,
    const SafetyOptions& safety, const kin::Joints& a, const kin::Joints& b, double spacing_m,
    const JointTransitOptions& options) {
  const auto clear = [&](const kin::Joints& x, const kin::Joints& y) {
    return is_joint_move_clear(arm, cell, safety, x, y, spacing_m);
  };
  if (clear(a, b)) return std::vector<kin::Joints>{};
  // OMPL draws every instance's seed from one global seed, set once.
  static std::once_flag seeded;
  std::call_once(seeded, [&] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(options.seed);
  });
  auto space = std::make_shared<ob::RealVectorStateSpace>(6);
  ob::RealVectorBounds bounds(6);
  for (int k = 0; k < 6; ++k) {
    bounds.setLow(k, robot.lower_rad[k]);
    bounds.setHigh(k, robot.upper_rad[k]);
  }
  space->setBounds(bounds);
  og::SimpleSetup setup(space);
  const ob::SpaceInformationPtr& si = setup.getSpaceInformation();
  const ArmChecker checker(arm, cell, safety, spacing_m, true);
  setup.setStateValidityChecker(
      [&](const ob::State* s) { return checker.is_clear(joints_of(s), safety.clearance_m); });
  si->setMotionValidator(std::make_shared<ClearMove>(si, clear));
  si->setup();
  ob::ScopedState<> start(space), goal(space);
  for (int k = 0; k < 6; ++k) {
    start[k] = a[k];
    goal[k] = b[k];
  }
  setup.setStartAndGoalStates(start, goal);
  setup.setPlanner(std::make_shared<og::RRTConnect>(si));
  ob::IterationTerminationCondition iterations(static_cast<unsigned>(options.max_iterations));
  if (setup.solve(ob::PlannerTerminationCondition(iterations)) != ob::PlannerStatus::EXACT_SOLUTION)
    return std::nullopt;
  og::PathGeometric path = setup.getSolutionPath();
  og::PathSimplifier simplifier(si);
  simplifier.reduceVertices(path);
  simplifier.shortcutPath(path);
  std::vector<kin::Joints> via;
  for (size_t k = 1; k + 1 < path.getStateCount(); ++k) via.push_back(joints_of(path.getState(k)));
  return via;
}

}  // namespace nde5d::motion
