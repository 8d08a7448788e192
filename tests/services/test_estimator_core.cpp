// EstimatorCore in-process (libs/stack/estimator_core.hpp): which joint samples it uses,
// its cold start and its updates, against inverse kinematics of known points.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core_fixtures.hpp"
#include "estimator_core.hpp"
#include "pkm/singularity/measures.hpp"

namespace pkm::svc {
namespace {

class EstimatorCoreTest : public ::testing::Test {
 protected:
  EstimatorCoreTest() : g(test::rigGeometry()), core(g, ctl::EstimatorConfig{}) {}

  EstimatorStatus feed(const Eigen::Vector2d& X, std::uint64_t cycle) {
    const kin::ActuatorVector qa = test::encodersAt(g, X);
    positions.assign(qa.data(), qa.data() + qa.size());
    return core.update({cycle, joints, positions});
  }

  kin::Geometry g;
  EstimatorCore core;
  std::vector<int> joints{0, 1, 2};
  std::vector<double> positions;
};

TEST_F(EstimatorCoreTest, ColdStartsOnTheConfiguredBranchAndTracksAMovingPoint) {
  const Eigen::Vector2d X0(0.30, 0.0);
  ASSERT_EQ(feed(X0, 1), EstimatorStatus::kOk);
  EXPECT_TRUE(core.started());
  const Estimate& e = core.estimate();
  ASSERT_TRUE(e.valid);
  EXPECT_LT((e.state->X - X0).norm(), 1e-9);
  kin::JointVector q;
  ASSERT_EQ(kin::inverseKinematics(g, X0, g.branch, q), kin::Status::kOk);
  EXPECT_LT((e.state->q - q).norm(), 1e-8);
  EXPECT_GT(e.sigma_min, 0.0);
  EXPECT_GE(e.condition, 1.0);
  Eigen::Vector2d X = X0;
  for (std::uint64_t k = 2; k < 200; ++k) {
    X = X0 + 0.02 * Eigen::Vector2d(std::sin(0.01 * k), 1.0 - std::cos(0.01 * k));
    ASSERT_EQ(feed(X, k), EstimatorStatus::kOk);
  }
  EXPECT_LT((core.estimate().state->X - X).norm(), 1e-8);
  EXPECT_LT(core.estimate().state->fk_residual, 1e-8);
  EXPECT_EQ(core.lastCycle(), 199u);
}

TEST_F(EstimatorCoreTest, SamplesForOtherDrivesNonFiniteOrOldAreRejected) {
  ASSERT_EQ(feed(Eigen::Vector2d(0.30, 0.0), 10), EstimatorStatus::kOk);
  EXPECT_EQ(feed(Eigen::Vector2d(0.30, 0.0), 10), EstimatorStatus::kRejected);  // repeated
  EXPECT_EQ(feed(Eigen::Vector2d(0.30, 0.0), 9), EstimatorStatus::kRejected);   // old
  joints = {0, 1, 3};
  EXPECT_EQ(feed(Eigen::Vector2d(0.30, 0.0), 11), EstimatorStatus::kRejected);
  joints = {0, 1};
  EXPECT_EQ(feed(Eigen::Vector2d(0.30, 0.0), 12), EstimatorStatus::kRejected);
  joints = {0, 1, 2};
  positions = {0.0, std::nan(""), 0.0};
  EXPECT_EQ(core.update({13, joints, positions}), EstimatorStatus::kRejected);
  positions = {0.0, 0.0};
  EXPECT_EQ(core.update({14, joints, positions}), EstimatorStatus::kRejected);
  EXPECT_EQ(core.rejectedInputs(), 6u);
  EXPECT_EQ(core.lastCycle(), 10u);
  EXPECT_EQ(feed(Eigen::Vector2d(0.30, 0.001), 15), EstimatorStatus::kOk);
}

TEST_F(EstimatorCoreTest, EncodersWithNoSolutionOnTheBranchGiveAnInvalidEstimate) {
  positions = {0.0, 0.0, 0.0};
  // All three proximal links at angle 0: no closed configuration of the rig (checked below).
  const kin::FkAllResult all = kin::solveForward(g, test::encodersAt(g, {0.30, 0.0}) * 0.0);
  bool on_branch = false;
  for (const auto& s : all.solutions) on_branch = on_branch || s.branch == g.branch;
  ASSERT_FALSE(on_branch);
  EXPECT_EQ(core.update({1, joints, positions}), EstimatorStatus::kColdStartFailed);
  EXPECT_FALSE(core.estimate().valid);
  EXPECT_EQ(core.estimate().sigma_min, 0.0);
  EXPECT_FALSE(core.started());
  EXPECT_EQ(feed(Eigen::Vector2d(0.30, 0.0), 2), EstimatorStatus::kOk);  // the next one starts
}

}  // namespace
}  // namespace pkm::svc
