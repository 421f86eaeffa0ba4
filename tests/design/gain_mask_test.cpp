// Tests for gain masks and the automatic main-state rule (lib/stabilis/design/gain_mask.hpp).
#include "stabilis/design/gain_mask.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "common/paper_plants.hpp"

#include "stabilis/design/internal/min_cost_assignment.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::design {
namespace {


using testing_data::FuelCell;
using testing_data::Manipulator;

TEST(GainMaskTest, FullMaskFreesEveryEntry) {
  const GainMask mask = FullMask(2, 3);
  EXPECT_EQ(mask.rows(), 2);
  EXPECT_EQ(mask.cols(), 3);
  EXPECT_EQ(FreeEntryCount(mask), 6);
  EXPECT_THROW(FullMask(0, 3), InputError);
}

TEST(GainMaskTest, MaskFromListsAndValidation) {
  const GainMask mask = MaskFromLists(3, 6, {{0, 1}, {2, 3}, {4, 5}});
  EXPECT_EQ(FreeEntryCount(mask), 6);
  EXPECT_TRUE(mask(0, 1));
  EXPECT_FALSE(mask(0, 2));
  EXPECT_EQ(MaskToString(mask), "u1 <- x1,x2; u2 <- x3,x4; u3 <- x5,x6");
  EXPECT_EQ(MaskToString(MaskFromLists(2, 2, {{1}, {}})), "u1 <- x2; u2 <- (none)");
  EXPECT_THROW(MaskFromLists(2, 2, {{0}}), InputError);          // one list missing
  EXPECT_THROW(MaskFromLists(2, 2, {{0}, {2}}), InputError);     // out of range
  EXPECT_THROW(MaskFromLists(2, 2, {{0, 0}, {1}}), InputError);  // repeated
  try {
    MaskFromLists(1, 2, {{5}});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("MaskFromLists"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("5"), std::string::npos);
  }
}

TEST(GainMaskTest, PackUnpackRoundTripAndMaskRespect) {
  const GainMask mask = MaskFromLists(2, 3, {{0, 2}, {1}});
  Eigen::MatrixXd K(2, 3);
  K << 1, 0, 3, 0, 5, 0;
  const Eigen::VectorXd x = PackFree(K, mask);
  ASSERT_EQ(x.size(), 3);
  EXPECT_EQ(x(0), 1);
  EXPECT_EQ(x(1), 3);
  EXPECT_EQ(x(2), 5);
  EXPECT_EQ(UnpackFree(x, mask), K);
  EXPECT_TRUE(RespectsMask(K, mask));
  K(1, 2) = 1e-300;
  EXPECT_FALSE(RespectsMask(K, mask));
  EXPECT_FALSE(RespectsMask(Eigen::MatrixXd::Zero(3, 2), mask));
}

TEST(AutoMaskTest, FuelCellGivesThePapersDiagonalMask) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  std::string why;
  const GainMask mask = AutoMask(A, B, &why);
  EXPECT_EQ(MaskToString(mask), "u1 <- x1; u2 <- x2; u3 <- x3") << why;
  const AutoMaskResult details = DeriveAutoMask(A, B);
  EXPECT_EQ(details.matched_state, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(details.ambiguous) << details.explanation;
  EXPECT_TRUE(details.unassigned.empty());
  EXPECT_NE(why.find("matching"), std::string::npos);
}

TEST(AutoMaskTest, ManipulatorGivesThePapersChainMask) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  const AutoMaskResult details = DeriveAutoMask(A, B);
  EXPECT_EQ(MaskToString(details.mask), "u1 <- x1,x2; u2 <- x3,x4; u3 <- x5,x6") << details.explanation;
  EXPECT_EQ(details.matched_state, (std::vector<int>{1, 3, 5}));
  EXPECT_FALSE(details.ambiguous);
}

TEST(AutoMaskTest, LongerIntegratorChainIsFollowed) {
  // ẋ1 = x2, ẋ2 = x3, ẋ3 = u: the input feeds back the whole chain.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A(0, 1) = A(1, 2) = 1;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 1);
  B(2, 0) = 2;
  const AutoMaskResult details = DeriveAutoMask(A, B);
  EXPECT_EQ(MaskToString(details.mask), "u1 <- x1,x2,x3");
  EXPECT_FALSE(details.ambiguous);
}

TEST(AutoMaskTest, SharedChainStateIsAmbiguousAndGivenToBoth) {
  // ẋ1 = u1, ẋ2 = u2, ẋ3 = x1 + x2: x3 is one step behind both inputs.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A(2, 0) = A(2, 1) = 1;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 2);
  B(0, 0) = B(1, 1) = 1;
  const AutoMaskResult details = DeriveAutoMask(A, B);
  EXPECT_TRUE(details.ambiguous);
  EXPECT_EQ(MaskToString(details.mask), "u1 <- x1,x3; u2 <- x2,x3");
  EXPECT_NE(details.explanation.find("Ambiguous"), std::string::npos);
  EXPECT_NE(details.explanation.find("x3"), std::string::npos);
}

// The explanation a user reads (design.json's controller.mask_rule) speaks the spec's names.
TEST(AutoMaskTest, TheExplanationUsesTheSpecsNames) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A(2, 0) = A(2, 1) = 1;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 2);
  B(0, 0) = B(1, 1) = 1;
  const AutoMaskResult details = DeriveAutoMask(A, B, 1e-12, {"flow", "heat", "level"}, {"valve", "burner"});
  EXPECT_NE(details.explanation.find("valve with flow, burner with heat"), std::string::npos) << details.explanation;
  EXPECT_NE(details.explanation.find("valve feeds back flow and level; burner feeds back heat and level"),
            std::string::npos)
      << details.explanation;
  EXPECT_NE(details.explanation.find("fed back by each: level"), std::string::npos) << details.explanation;
  for (const char* index : {"x1", "x2", "x3", "u1", "u2", "<-"}) {
    EXPECT_EQ(details.explanation.find(index), std::string::npos) << index << " in " << details.explanation;
  }
  // Without names, the 1-based indices a user would write.
  EXPECT_EQ(MaskToText(details.mask, {}, {}), "u1 feeds back x1 and x3; u2 feeds back x2 and x3");
}

TEST(AutoMaskTest, InterchangeablePairingIsAmbiguous) {
  // Both inputs drive both states: two maximum matchings.
  const Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2, 2);
  Eigen::MatrixXd B(2, 2);
  B << 1, 1, 1, 1;
  const AutoMaskResult details = DeriveAutoMask(A, B);
  EXPECT_TRUE(details.ambiguous);
  EXPECT_EQ(FreeEntryCount(details.mask), 2);
  EXPECT_NE(details.explanation.find("another pairing"), std::string::npos);
}

TEST(AutoMaskTest, UnreachedStatesAreReportedAndTinyEntriesIgnored) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3, 1);
  B(0, 0) = 1;
  B(1, 0) = 1e-15;  // below the structural tolerance: not an actuated state
  const AutoMaskResult details = DeriveAutoMask(A, B);
  EXPECT_EQ(MaskToString(details.mask), "u1 <- x1");
  EXPECT_EQ(details.unassigned, (std::vector<int>{1, 2}));
  EXPECT_NE(details.explanation.find("Not reached"), std::string::npos);
  EXPECT_THROW(DeriveAutoMask(Eigen::MatrixXd::Zero(2, 3), B), InputError);
  EXPECT_THROW(DeriveAutoMask(A, Eigen::MatrixXd::Zero(2, 1)), InputError);
}

TEST(MinCostAssignmentTest, MatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 10.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXd cost(4, 5);
    for (Eigen::Index i = 0; i < cost.size(); ++i) cost(i) = unit(rng);
    const auto sigma = internal::MinCostAssignment(cost);
    ASSERT_EQ(sigma.size(), 4u);
    double got = 0;
    for (int i = 0; i < 4; ++i) got += cost(i, sigma[i]);
    std::vector<int> cols(5);
    std::iota(cols.begin(), cols.end(), 0);
    double best = 1e300;
    do {
      double c = 0;
      for (int i = 0; i < 4; ++i) c += cost(i, cols[i]);
      best = std::min(best, c);
    } while (std::next_permutation(cols.begin(), cols.end()));
    EXPECT_NEAR(got, best, 1e-12 * best);
    std::vector<int> sorted = sigma;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());  // injective
  }
  Eigen::MatrixXd forbidden = Eigen::MatrixXd::Constant(2, 2, std::numeric_limits<double>::infinity());
  forbidden(0, 0) = 1;
  EXPECT_TRUE(internal::MinCostAssignment(forbidden).empty());
}

}  // namespace
}  // namespace stabilis::design
