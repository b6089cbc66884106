#ifndef MSTEP_NNLS_H_
#define MSTEP_NNLS_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace mstep {

// Tuning knobs of NnlsSolver.
struct NnlsOptions {
  int max_iterations = 200;  // Outer active-set iterations.
  double tolerance = 1e-10;  // Dual-feasibility tolerance on the gradient.
};

// Outcome of one NnlsSolver::Solve() call.
struct NnlsStatus {
  bool converged = false;
  int iterations = 0;
};

// Solves  min_x 0.5 x'Hx + g'x  subject to x >= 0, H symmetric positive
// definite, by the Lawson-Hanson active-set method in Gram (normal-equations)
// form. All work memory is sized in the constructor; Solve() never allocates.
//
// The dual-feasibility test is max_{i in Z} w_i <= tolerance * scale with
// w = -(Hx + g) and scale = max(|g|_inf, max_ij |H_ij| * |x|_inf).
//
// Failure behaviour (converged = false):
//  - non-finite H or g, or mismatched sizes: x = 0;
//  - a passive sub-block of H is not numerically positive definite, or
//    max_iterations is reached: x is the best feasible iterate so far.
// A non-finite warm start is ignored (the solve starts from x = 0).
//
// To keep the call allocation-free, pass H as a column-major double matrix
// (or block of one) and g, x as contiguous double vectors, so that the
// Eigen::Ref arguments bind without a temporary copy.
class NnlsSolver {
 public:
  explicit NnlsSolver(int max_size, NnlsOptions options = {});

  // Solves the problem; H: n x n, g: n, x: n (output; also the warm start if
  // warm_start is true). Requires n <= max_size.
  NnlsStatus Solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                   const Eigen::Ref<const Eigen::VectorXd>& g, Eigen::Ref<Eigen::VectorXd> x,
                   bool warm_start = false);

  // Returns the largest problem size Solve() accepts.
  int max_size() const { return max_size_; }

 private:
  enum class InnerResult { kOk, kRejected, kFactorFailed };

  // Runs the inner (step-back) loop until x is stationary on the passive set.
  InnerResult InnerLoop(const Eigen::Ref<const Eigen::MatrixXd>& H,
                        const Eigen::Ref<const Eigen::VectorXd>& g, Eigen::Ref<Eigen::VectorXd> x,
                        bool check_added);

  // Extends the Cholesky factor of H_PP to the whole passive set.
  bool ExtendFactor(const Eigen::Ref<const Eigen::MatrixXd>& H);

  // Solves H_PP z = -g_P with the current factor into z_.
  void SolvePassive(const Eigen::Ref<const Eigen::VectorXd>& g);

  // Drops passive entries whose x is not positive, zeroing them in x.
  void DropNonPositive(Eigen::Ref<Eigen::VectorXd> x);

  // Empties the passive set.
  void ClearPassive(int n);

  int max_size_;
  NnlsOptions options_;
  // Upper Cholesky factor R (H_PP = R'R) in passive order; column j holds
  // row j of the lower factor, so every inner product runs down a column.
  Eigen::MatrixXd factor_;
  Eigen::VectorXd z_;         // Subproblem solution, in passive order.
  Eigen::VectorXd w_;         // Negative gradient -(Hx + g).
  std::vector<int> passive_;  // Passive indices, in factor order.
  std::vector<std::uint8_t> is_passive_;
  std::vector<std::uint8_t> is_excluded_;  // Rejected for this outer step.
  int num_passive_ = 0;
  int num_factored_ = 0;  // Leading passive entries with a valid factor.
};

}  // namespace mstep

#endif  // MSTEP_NNLS_H_
