#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "mstep/nnls.h"

// Counts heap allocations so the no-allocation test can read the counter
// before and after Solve(). Eigen allocates through malloc (not operator new)
// and libstdc++'s operator new calls malloc too, so malloc itself is wrapped;
// glibc exports __libc_malloc, which makes forwarding trivial. Elsewhere (or
// under a sanitizer, which owns malloc: the build defines MSTEP_SANITIZED)
// the test is skipped.
#if defined(__GLIBC__) && !defined(MSTEP_SANITIZED)
#define MSTEP_NNLS_COUNT_MALLOC 1
#endif

namespace {
std::atomic<std::int64_t> g_malloc_count{0};
}  // namespace

#if defined(MSTEP_NNLS_COUNT_MALLOC)
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) noexcept {
  g_malloc_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace mstep {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  MatrixXd H;
  VectorXd g;
};

// Returns 0.5 x'Hx + g'x.
double Objective(const Problem& p, const VectorXd& x) { return 0.5 * x.dot(p.H * x) + p.g.dot(x); }

// Returns the magnitude of the terms in w = Hx + g, the yardstick for
// rounding errors in the gradient.
double GradientScale(const Problem& p, const VectorXd& x) {
  return p.g.lpNorm<Eigen::Infinity>() + p.H.cwiseAbs().maxCoeff() * x.lpNorm<Eigen::Infinity>();
}

// Returns a matrix of independent standard normal entries.
MatrixXd RandomNormal(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal;
  MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = normal(rng);
  }
  return m;
}

// Returns 10^u with u uniform in [lo, hi].
double LogUniform(std::mt19937& rng, double lo, double hi) {
  return std::pow(10.0, std::uniform_real_distribution<double>(lo, hi)(rng));
}

enum class Kind { kWellConditioned, kContactLike, kIllConditioned, kLowRank };

// Builds a random SPD problem of the given kind and size.
Problem RandomProblem(std::mt19937& rng, int n, Kind kind) {
  Problem p;
  const double scale = LogUniform(rng, -3.0, 3.0);
  switch (kind) {
    case Kind::kWellConditioned: {
      const MatrixXd a = RandomNormal(rng, n + 3, n);
      p.H = a.transpose() * a / (n + 3) + 0.1 * MatrixXd::Identity(n, n);
      p.g = RandomNormal(rng, n, 1);
      break;
    }
    case Kind::kContactLike: {
      // H = Phi' W^2 Phi + eps I with Phi 6 x n, weights spread over 1e3 and
      // a ridge between 1e-4 and 1e-8 of the largest diagonal entry.
      const MatrixXd phi = RandomNormal(rng, 6, n);
      VectorXd w2(6);
      for (int i = 0; i < 6; ++i) w2(i) = std::pow(LogUniform(rng, 0, 3), 2);
      const MatrixXd gram = phi.transpose() * w2.asDiagonal() * phi;
      const double eps = LogUniform(rng, -8.0, -4.0) * gram.diagonal().maxCoeff();
      p.H = gram + eps * MatrixXd::Identity(n, n);
      const VectorXd b = 100.0 * RandomNormal(rng, 6, 1);
      p.g = -phi.transpose() * w2.asDiagonal() * b;
      break;
    }
    case Kind::kIllConditioned: {
      // Random eigenvectors, eigenvalues log-spaced from 1 down to 1e-8.
      const MatrixXd q = Eigen::HouseholderQR<MatrixXd>(RandomNormal(rng, n, n)).householderQ();
      VectorXd lambda(n);
      for (int i = 0; i < n; ++i) {
        lambda(i) = n == 1 ? 1.0 : std::pow(10.0, -8.0 * i / (n - 1));
      }
      p.H = q * lambda.asDiagonal() * q.transpose();
      p.H = 0.5 * (p.H + p.H.transpose()).eval();
      p.g = RandomNormal(rng, n, 1);
      break;
    }
    case Kind::kLowRank: {
      // Rank 1..3 Gram matrix plus a 1e-8 ridge, and a g with components
      // outside its range, so the solution is large along the null space.
      const int rank = std::uniform_int_distribution<int>(1, 3)(rng);
      const MatrixXd phi = RandomNormal(rng, rank, n);
      const MatrixXd gram = phi.transpose() * phi;
      p.H = gram + 1e-8 * gram.diagonal().maxCoeff() * MatrixXd::Identity(n, n);
      p.g = RandomNormal(rng, n, 1);
      break;
    }
  }
  p.H *= scale;
  p.g *= scale * LogUniform(rng, -2.0, 2.0);
  return p;
}

// Checks the KKT conditions of min 0.5x'Hx + g'x, x >= 0 at x:
// x >= 0, w = Hx + g >= -tol, |x_i w_i| <= tol * |x|_inf.
//
// Tolerance: tol = rel_tol * (|g|_inf + max|H_ij| * |x|_inf). On the active
// set the solver stops once max(-w_i) <= 1e-10 of (nearly) this scale; on the
// passive set w_i is the residual of a Cholesky solve, which is backward
// stable, so |w_i| ~ n * eps * |H| |x| independently of the condition number
// of H. rel_tol = 1e-9 is thus 10x the stopping tolerance and ~1e4 x the
// rounding level at n = 32, while a wrong active set or a wrong step gives
// violations of order one in these units.
testing::AssertionResult SatisfiesKkt(const Problem& p, const VectorXd& x, double rel_tol = 1e-9) {
  if (!x.allFinite()) return testing::AssertionFailure() << "non-finite x";
  const VectorXd w = p.H * x + p.g;
  const double tol = rel_tol * GradientScale(p, x);
  const double x_max = x.lpNorm<Eigen::Infinity>();
  for (int i = 0; i < x.size(); ++i) {
    if (x(i) < 0.0) {
      return testing::AssertionFailure() << "x(" << i << ") = " << x(i);
    }
    if (w(i) < -tol) {
      return testing::AssertionFailure() << "w(" << i << ") = " << w(i) << " < -" << tol;
    }
    if (std::abs(x(i) * w(i)) > tol * x_max) {
      return testing::AssertionFailure() << "x(" << i << ") * w(" << i << ") = " << x(i) * w(i);
    }
  }
  return testing::AssertionSuccess();
}

// Returns the least objective over all feasible stationary points
// (x_S = -H_SS^{-1} g_S >= 0, x = 0 elsewhere) by enumerating supports S.
double BruteForceOptimum(const Problem& p) {
  const int n = static_cast<int>(p.g.size());
  double best = 0.0;  // S = {} gives x = 0.
  for (int mask = 1; mask < (1 << n); ++mask) {
    std::vector<int> s;
    for (int i = 0; i < n; ++i) {
      if (mask & (1 << i)) s.push_back(i);
    }
    const int k = static_cast<int>(s.size());
    MatrixXd hs(k, k);
    VectorXd gs(k);
    for (int a = 0; a < k; ++a) {
      gs(a) = p.g(s[a]);
      for (int b = 0; b < k; ++b) hs(a, b) = p.H(s[a], s[b]);
    }
    const Eigen::LLT<MatrixXd> llt(hs);
    if (llt.info() != Eigen::Success) continue;
    const VectorXd xs = llt.solve(-gs);
    if (xs.minCoeff() < 0.0) continue;
    VectorXd x = VectorXd::Zero(n);
    for (int a = 0; a < k; ++a) x(s[a]) = xs(a);
    best = std::min(best, Objective(p, x));
  }
  return best;
}

TEST(NnlsTest, RandomProblemsSatisfyKkt) {
  std::mt19937 rng(12345);
  NnlsSolver solver(32);
  int solved = 0;
  for (int n = 1; n <= 32; ++n) {
    for (Kind kind :
         {Kind::kWellConditioned, Kind::kContactLike, Kind::kIllConditioned, Kind::kLowRank}) {
      for (int trial = 0; trial < 10; ++trial) {
        const Problem p = RandomProblem(rng, n, kind);
        VectorXd x(n);
        const NnlsStatus status = solver.Solve(p.H, p.g, x);
        SCOPED_TRACE(testing::Message()
                     << "n=" << n << " kind=" << static_cast<int>(kind) << " trial=" << trial);
        EXPECT_TRUE(status.converged);
        EXPECT_TRUE(SatisfiesKkt(p, x));
        ++solved;
      }
    }
  }
  EXPECT_EQ(solved, 32 * 4 * 10);
}

TEST(NnlsTest, MatchesBruteForceOnSmallProblems) {
  std::mt19937 rng(777);
  NnlsSolver solver(8);
  for (int n = 1; n <= 8; ++n) {
    for (Kind kind :
         {Kind::kWellConditioned, Kind::kContactLike, Kind::kIllConditioned, Kind::kLowRank}) {
      for (int trial = 0; trial < 10; ++trial) {
        const Problem p = RandomProblem(rng, n, kind);
        VectorXd x(n);
        ASSERT_TRUE(solver.Solve(p.H, p.g, x).converged);
        const double best = BruteForceOptimum(p);
        // |f| is bounded by the sizes of its terms; rounding in either
        // evaluation is ~eps times that, and a wrong active set costs a
        // relative amount of order one.
        const double f_scale = std::abs(p.g.dot(x)) + p.H.cwiseAbs().maxCoeff() * x.squaredNorm() +
                               std::numeric_limits<double>::min();
        EXPECT_NEAR(Objective(p, x), best, 1e-9 * f_scale)
            << "n=" << n << " kind=" << static_cast<int>(kind) << " trial=" << trial;
      }
    }
  }
}

TEST(NnlsTest, NonNegativeLinearTermGivesZero) {
  std::mt19937 rng(1);
  NnlsSolver solver(10);
  Problem p = RandomProblem(rng, 10, Kind::kWellConditioned);
  p.g = p.g.cwiseAbs();
  p.g(3) = 0.0;
  VectorXd x = VectorXd::Constant(10, 5.0);
  const NnlsStatus status = solver.Solve(p.H, p.g, x);
  EXPECT_TRUE(status.converged);
  EXPECT_EQ(status.iterations, 0);
  EXPECT_TRUE(x.isZero(0.0));
}

TEST(NnlsTest, PositiveUnconstrainedMinimiserIsReturned) {
  std::mt19937 rng(2);
  NnlsSolver solver(20);
  for (int n : {1, 5, 20}) {
    Problem p = RandomProblem(rng, n, Kind::kWellConditioned);
    const VectorXd x_star = VectorXd::Random(n).array() + 1.5;
    p.g = -p.H * x_star;
    VectorXd x(n);
    EXPECT_TRUE(solver.Solve(p.H, p.g, x).converged);
    EXPECT_TRUE(x.isApprox(p.H.llt().solve(-p.g), 1e-10)) << "n=" << n;
    EXPECT_TRUE(x.isApprox(x_star, 1e-8)) << "n=" << n;
  }
}

// Returns a 6 x 8 matrix whose column 5 duplicates column 2.
MatrixXd PhiWithDuplicateColumn(std::mt19937& rng) {
  MatrixXd phi = RandomNormal(rng, 6, 8);
  phi.col(5) = phi.col(2);
  return phi;
}

TEST(NnlsTest, DuplicateColumnsShareTheLoad) {
  std::mt19937 rng(3);
  NnlsSolver solver(8);
  const MatrixXd phi = PhiWithDuplicateColumn(rng);
  const VectorXd b = phi * (VectorXd::Random(8).array() + 2.0).matrix();
  Problem p;
  p.H = phi.transpose() * phi + 1e-6 * MatrixXd::Identity(8, 8);
  p.g = -phi.transpose() * b;
  VectorXd x(8);
  EXPECT_TRUE(solver.Solve(p.H, p.g, x).converged);
  EXPECT_TRUE(SatisfiesKkt(p, x));
  // The strictly convex problem is symmetric in the two copies.
  EXPECT_GT(x(2), 0.0);
  EXPECT_NEAR(x(2), x(5), 1e-8 * x.lpNorm<Eigen::Infinity>());
}

TEST(NnlsTest, ZeroRidgeRankDeficientStaysFinite) {
  std::mt19937 rng(4);
  NnlsSolver solver(10);
  // Consistent right-hand side: the problem is bounded and the solver must
  // find a zero-residual point although H is singular.
  {
    const MatrixXd phi = PhiWithDuplicateColumn(rng);
    const VectorXd b = phi * (VectorXd::Random(8).array() + 2.0).matrix();
    Problem p{phi.transpose() * phi, -phi.transpose() * b};
    VectorXd x(8);
    EXPECT_TRUE(solver.Solve(p.H, p.g, x).converged);
    EXPECT_TRUE(SatisfiesKkt(p, x));
    EXPECT_LE((phi * x - b).norm(), 1e-8 * b.norm());
  }
  // Arbitrary g with a rank-3 H: may be unbounded below, so only a finite,
  // feasible answer is required.
  for (int trial = 0; trial < 20; ++trial) {
    const MatrixXd phi = RandomNormal(rng, 3, 10);
    Problem p{phi.transpose() * phi, RandomNormal(rng, 10, 1)};
    VectorXd x(10);
    solver.Solve(p.H, p.g, x);
    EXPECT_TRUE(x.allFinite()) << "trial=" << trial;
    EXPECT_GE(x.minCoeff(), 0.0) << "trial=" << trial;
  }
}

TEST(NnlsTest, SingleVariable) {
  NnlsSolver solver(1);
  MatrixXd h(1, 1);
  h << 2.0;
  VectorXd g(1), x(1);
  g << -4.0;
  EXPECT_TRUE(solver.Solve(h, g, x).converged);
  EXPECT_DOUBLE_EQ(x(0), 2.0);
  g << 3.0;
  EXPECT_TRUE(solver.Solve(h, g, x).converged);
  EXPECT_EQ(x(0), 0.0);
}

TEST(NnlsTest, NonFiniteInputGivesZero) {
  std::mt19937 rng(5);
  NnlsSolver solver(6);
  const Problem good = RandomProblem(rng, 6, Kind::kWellConditioned);
  for (double bad : {kNaN, kInf, -kInf}) {
    Problem p = good;
    p.H(1, 2) = bad;
    VectorXd x = VectorXd::Constant(6, 7.0);
    EXPECT_FALSE(solver.Solve(p.H, p.g, x, true).converged);
    EXPECT_TRUE(x.isZero(0.0));

    p = good;
    p.g(4) = bad;
    x.setConstant(7.0);
    EXPECT_FALSE(solver.Solve(p.H, p.g, x).converged);
    EXPECT_TRUE(x.isZero(0.0));
  }
}

TEST(NnlsTest, NonFiniteWarmStartIsIgnored) {
  std::mt19937 rng(6);
  NnlsSolver solver(6);
  const Problem p = RandomProblem(rng, 6, Kind::kWellConditioned);
  VectorXd cold(6);
  ASSERT_TRUE(solver.Solve(p.H, p.g, cold).converged);
  VectorXd x = VectorXd::Constant(6, 1.0);
  x(2) = kNaN;
  EXPECT_TRUE(solver.Solve(p.H, p.g, x, true).converged);
  EXPECT_TRUE(x.isApprox(cold, 1e-12));
}

TEST(NnlsTest, IndefiniteBlockFailsWithFeasiblePoint) {
  // H is not positive definite: the first step is fine (x = [1, 0]), adding
  // the second variable hits a negative pivot.
  NnlsSolver solver(2);
  MatrixXd h(2, 2);
  h << 1.0, 0.0, 0.0, -1.0;
  VectorXd g(2), x(2);
  g << -1.0, -1.0;
  const NnlsStatus status = solver.Solve(h, g, x);
  EXPECT_FALSE(status.converged);
  EXPECT_TRUE(x.allFinite());
  EXPECT_DOUBLE_EQ(x(0), 1.0);
  EXPECT_EQ(x(1), 0.0);
}

TEST(NnlsTest, IterationLimitAndBadSizesFail) {
  std::mt19937 rng(7);
  NnlsSolver solver(8, NnlsOptions{1, 1e-10});
  const Problem p = RandomProblem(rng, 8, Kind::kContactLike);
  VectorXd x(8);
  const NnlsStatus status = solver.Solve(p.H, p.g, x);
  EXPECT_FALSE(status.converged);
  EXPECT_EQ(status.iterations, 1);
  EXPECT_GE(x.minCoeff(), 0.0);
  EXPECT_EQ((x.array() > 0.0).count(), 1);

  NnlsSolver small(4);
  EXPECT_FALSE(small.Solve(p.H, p.g, x).converged);
  EXPECT_TRUE(x.isZero(0.0));
  VectorXd short_x(7);
  EXPECT_FALSE(solver.Solve(p.H, p.g, short_x).converged);
}

TEST(NnlsTest, WarmStartGivesSameSolution) {
  std::mt19937 rng(8);
  NnlsSolver solver(32);
  for (int n : {3, 12, 24, 32}) {
    for (Kind kind : {Kind::kWellConditioned, Kind::kContactLike}) {
      for (int trial = 0; trial < 5; ++trial) {
        SCOPED_TRACE(testing::Message()
                     << "n=" << n << " kind=" << static_cast<int>(kind) << " trial=" << trial);
        const Problem p = RandomProblem(rng, n, kind);
        VectorXd cold(n);
        const NnlsStatus cold_status = solver.Solve(p.H, p.g, cold);
        ASSERT_TRUE(cold_status.converged);

        // From the solution itself: nothing left to do. The warm factor
        // orders the passive set differently, so x moves by rounding times
        // cond(H_PP), which reaches 1e8 for the contact-like problems.
        const double same_tol = kind == Kind::kWellConditioned ? 1e-12 : 1e-6;
        VectorXd x = cold;
        const NnlsStatus warm_status = solver.Solve(p.H, p.g, x, true);
        EXPECT_TRUE(warm_status.converged);
        EXPECT_EQ(warm_status.iterations, 0);
        EXPECT_TRUE(x.isApprox(cold, same_tol));

        // From an arbitrary point with mixed signs.
        x = VectorXd::Random(n) * cold.lpNorm<Eigen::Infinity>();
        EXPECT_TRUE(solver.Solve(p.H, p.g, x, true).converged);
        EXPECT_TRUE(SatisfiesKkt(p, x));
        EXPECT_NEAR(Objective(p, x), Objective(p, cold), 1e-9 * std::abs(Objective(p, cold)));
        if (kind == Kind::kWellConditioned) {
          EXPECT_TRUE(x.isApprox(cold, 1e-8));
        }

        // Next control tick: slightly changed g, warm started from the old
        // solution, must match a cold solve of the new problem.
        Problem next = p;
        next.g += 1e-2 * p.g.norm() / std::sqrt(n) * RandomNormal(rng, n, 1);
        VectorXd next_cold(n);
        ASSERT_TRUE(solver.Solve(next.H, next.g, next_cold).converged);
        x = cold;
        EXPECT_TRUE(solver.Solve(next.H, next.g, x, true).converged);
        EXPECT_TRUE(SatisfiesKkt(next, x));
        EXPECT_NEAR(Objective(next, x), Objective(next, next_cold),
                    1e-9 * std::abs(Objective(next, next_cold)));
      }
    }
  }
}

// Returns the 6 x 16 map from friction-pyramid edge magnitudes to the wrench
// [force; moment] about a point 0.9 m above the centre of a 0.22 x 0.09 m
// foot, with 4 edges (mu = 0.8) at each corner.
MatrixXd FootWrenchMap() {
  constexpr double kMu = 0.8;
  constexpr double kHalfLength = 0.11;
  constexpr double kHalfWidth = 0.045;
  constexpr double kHeight = 0.9;
  MatrixXd phi(6, 16);
  int column = 0;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const Eigen::Vector3d r(sx * kHalfLength, sy * kHalfWidth, -kHeight);
      for (const Eigen::Vector3d& edge :
           {Eigen::Vector3d(kMu, 0, 1), Eigen::Vector3d(-kMu, 0, 1), Eigen::Vector3d(0, kMu, 1),
            Eigen::Vector3d(0, -kMu, 1)}) {
        const Eigen::Vector3d f = edge.normalized();
        phi.col(column).head<3>() = f;
        phi.col(column).tail<3>() = r.cross(f);
        ++column;
      }
    }
  }
  return phi;
}

// Builds H = Phi' W^2 Phi + eps I, g = -Phi' W^2 b with eps relative to the
// largest diagonal entry of the Gram part.
Problem WrenchProblem(const MatrixXd& phi, const VectorXd& w2, const VectorXd& b,
                      double ridge_ratio) {
  const MatrixXd gram = phi.transpose() * w2.asDiagonal() * phi;
  const int n = static_cast<int>(phi.cols());
  return Problem{gram + ridge_ratio * gram.diagonal().maxCoeff() * MatrixXd::Identity(n, n),
                 -phi.transpose() * w2.asDiagonal() * b};
}

TEST(NnlsTest, ContactForcesSupportBodyWeight) {
  const MatrixXd phi = FootWrenchMap();
  VectorXd b(6);
  b << 0.0, 0.0, 549.4, 0.0, 0.0, 0.0;
  NnlsSolver solver(32);
  // The ridge biases the wrench by about ridge_ratio * |b| (the vertical
  // direction is among the strongest of Phi Phi'), so 1e-6 and 1e-8 both
  // leave room for the 1e-6 requirement.
  for (double ridge_ratio : {1e-6, 1e-8}) {
    const Problem p = WrenchProblem(phi, VectorXd::Ones(6), b, ridge_ratio);
    VectorXd x(16);
    const NnlsStatus status = solver.Solve(p.H, p.g, x);
    EXPECT_TRUE(status.converged);
    EXPECT_LE(status.iterations, 32);
    EXPECT_TRUE(SatisfiesKkt(p, x));
    EXPECT_LE((phi * x - b).norm(), 1e-6 * b.norm()) << "ridge_ratio=" << ridge_ratio;

    VectorXd warm = x;
    const NnlsStatus warm_status = solver.Solve(p.H, p.g, warm, true);
    EXPECT_TRUE(warm_status.converged);
    EXPECT_EQ(warm_status.iterations, 0);
    EXPECT_TRUE(warm.isApprox(x, 1e-6));
  }
}

TEST(NnlsTest, ContactForcesWithUnevenWeights) {
  // Moment weights 1e3 above (or below) the force weights and a 1e-8 ridge:
  // H_PP has condition ~1e8. The optimum is interior (all 16 edges carry
  // load), so it must equal the unconstrained minimiser -H^{-1} g.
  const MatrixXd phi = FootWrenchMap();
  VectorXd b(6);
  b << 0.0, 0.0, 549.4, 0.0, 0.0, 0.0;
  NnlsSolver solver(16);
  for (double moment_weight : {1e3, 1e-3}) {
    VectorXd w2(6);
    w2 << 1.0, 1.0, 1.0, VectorXd::Constant(3, moment_weight * moment_weight);
    const Problem p = WrenchProblem(phi, w2, b, 1e-8);
    VectorXd x(16);
    EXPECT_TRUE(solver.Solve(p.H, p.g, x).converged);
    EXPECT_TRUE(SatisfiesKkt(p, x));
    const VectorXd reference = p.H.ldlt().solve(-p.g);
    ASSERT_GT(reference.minCoeff(), 0.0);
    EXPECT_TRUE(x.isApprox(reference, 1e-6)) << "weight=" << moment_weight;
  }
}

TEST(NnlsTest, SolveDoesNotAllocate) {
#if !defined(MSTEP_NNLS_COUNT_MALLOC)
  GTEST_SKIP() << "malloc counting needs glibc without sanitizers";
#else
  // The counter must see an ordinary Eigen allocation, or the check below
  // would pass vacuously.
  std::int64_t before = g_malloc_count.load();
  {
    VectorXd probe = VectorXd::LinSpaced(64, 0.0, 1.0);
    volatile double sink = probe.sum();
    (void)sink;
  }
  ASSERT_GT(g_malloc_count.load(), before);

  std::mt19937 rng(9);
  NnlsSolver solver(32);
  std::vector<Problem> problems;
  for (Kind kind :
       {Kind::kWellConditioned, Kind::kContactLike, Kind::kIllConditioned, Kind::kLowRank}) {
    problems.push_back(RandomProblem(rng, 32, kind));
    problems.push_back(RandomProblem(rng, 17, kind));
  }
  problems.push_back(
      WrenchProblem(FootWrenchMap(), VectorXd::Ones(6), VectorXd::Unit(6, 2) * 549.4, 1e-8));
  Problem nan_problem = problems.front();
  nan_problem.H(0, 0) = kNaN;
  problems.push_back(nan_problem);
  MatrixXd indefinite = MatrixXd::Identity(3, 3);
  indefinite(2, 2) = -1.0;
  problems.push_back(Problem{indefinite, -VectorXd::Ones(3)});

  for (const Problem& p : problems) {
    VectorXd x(p.g.size());
    before = g_malloc_count.load();
    solver.Solve(p.H, p.g, x);
    solver.Solve(p.H, p.g, x, true);
    EXPECT_EQ(g_malloc_count.load(), before) << "n=" << p.g.size();
  }
  // Blocks of a larger matrix bind to the Ref arguments without a copy.
  MatrixXd big = MatrixXd::Zero(40, 40);
  big.topLeftCorner(32, 32) = problems.front().H;
  VectorXd g_big = VectorXd::Zero(40);
  g_big.head(32) = problems.front().g;
  VectorXd x_big(40);
  before = g_malloc_count.load();
  solver.Solve(big.topLeftCorner(32, 32), g_big.head(32), x_big.head(32));
  EXPECT_EQ(g_malloc_count.load(), before);
#endif
}

}  // namespace
}  // namespace mstep
