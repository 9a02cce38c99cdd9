// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 2b (Huang et al. 2008 §3.4–§3.7, eq. 10–16): twist an eigenfunction towards a direction
// field (orientation), make it symmetric about feature lines (alignment) and critical at chosen
// vertices (nodes), staying close to the eigenspace of λ:
//
//   minimise fᵀ A f  subject to  fᵀ D f = 1  and  c_u = c_v = 0 at the node vertices,
//   A = L̂ᵀL̂ + w1 Q_orientᵀQ_orient + w2 Q_alignᵀQ_align,   L̂ᵀL̂ = (K − λD) D⁻¹ (K − λD).
//
// The paper's iteration (eq. 14–15) is inverse iteration on (A, D) (ALGORITHMS.md §3.2):
// f_{k+1} ∝ A⁻¹ D f_k (D-normalised, same sign as f_k), stopped when ‖√D (f_{k+1} − f_k)‖ < 1e−7;
// here as block inverse iteration (a few vectors and a Rayleigh–Ritz step: the same fixed point,
// without the stall of close values). When the first step has not met the rule, Spectra's
// shift-invert Lanczos on (A, D) takes over from that iterate, through the same factorization,
// and one more step checks the paper's rule on its result (pegasus with its automatic field and
// features: 1 step, 28 Lanczos solves without a restart, 1 step). A is factorized once through
// the SPD solver traits, from its lower triangle alone when the solver reads no more (CHOLMOD,
// Eigen's LDLᵀ: half the assembly). Its orientation rows are the 1-ring Hessian rows of
// `Discrete_operators::orientation_hessian`, so that A couples 2-rings only, as L̂ᵀL̂ does
// (pegasus: 3.3 M entries in the factor instead of 5.1 M). Hard node constraints C f = 0 are kept by the
// A-orthogonal projection y ← y − A⁻¹Cᵀ (C A⁻¹ Cᵀ)⁺ C y, whose small dense Schur complement
// drops dependent rows by its pseudo-inverse.
//
// Stripes (an extension, `Constrained_eigenproblem_options::stripes`): a field whose Hessian is
// diagonal in the frames may also be a function of u alone, and the minimiser of fᵀ A f is such
// a one-dimensional wave whenever the mesh's waves near λ do not come in perpendicular pairs of
// equal energy (a plane wave cos(k·x) costs (|k|² − λ)² + w1 (k_u k_v)², so the best single k
// wins; on torus.off with the field turned by 20° the quads then stay 15–22° off it, whatever w1).
// The stripe form solves twice: f_u with the penalty λ c_v² (f varies along u only) and f_v with
// λ c_u², and returns f_u + f_v, two perpendicular waves by construction, each near the eigenspace
// (cos a + cos b: a quasi-dual quad's sides run along the frames' diagonals, hence the π/4
// rotation for the quasi-dual complex, as for the Hessian term).
//
// Alignment (eq. 11) is weighted as a line integral over a strip one quasi-dual edge wide,
// Σ ℓ_i L (c_ûv̂² + λ c_v̂²) with ℓ_i the line's length element and L = π√2/√λ, instead of the
// paper's Σ D_i (c_ûv̂² + c_v̂²): the paper's form fades like the edge length under refinement
// and mixes units (c_v̂ is a gradient, c_ûv̂ a Hessian); on a 48² square grid it barely moved a
// line (E_align 12.8 → 12.8 for w2 = 0 → 1).
//
// Normalisation: the package's K is the FEM stiffness (½ cot), the paper's L is −2K, so the
// paper's residual is 4× ours: the weights are given as in the paper (0.5 and 1.0) and divided by
// 4 here. Energies are reported in the FEM normalisation.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_CONSTRAINED_EIGENPROBLEM_H
#define CGAL_SPECTRAL_QUADRANGULATION_CONSTRAINED_EIGENPROBLEM_H

#include <CGAL/Spectral_quadrangulation/Solver_traits.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Feature vertices and the direction of their feature line, as a polar angle in each vertex's
/// scaled polar map (the convention of `Discrete_operators::frame_angle`).
struct Feature_alignment
{
  std::vector<std::size_t> vertices;
  std::vector<double> tangent_angle;
  /// Length element of the line at each feature vertex (half its feature edges); empty: √area.
  std::vector<double> weight;
  std::size_t size() const { return vertices.size(); }
};

/// Settings of `solve_constrained_eigenproblem`.
struct Constrained_eigenproblem_options
{
  double orientation_weight = 0.5;        ///< w1, paper normalisation (H08: 0.5)
  double alignment_weight = 1.0;          ///< w2, paper normalisation (H08: 1.0)
  /// Added to every frame of the orientation term: π/4 for the quasi-dual complex, whose edges
  /// make 45° with the primal arcs (H08 §3.4), 0 for the primal complex.
  double frame_rotation = 0.;
  Eigen::VectorXd orientation_weights;    ///< per vertex ω ≥ 0 (H08 §4: curvature anisotropy); empty: 1
  Feature_alignment alignment;
  std::vector<std::size_t> node_vertices; ///< vertices that must be critical (eq. 16)
  /// the orientation as two perpendicular stripe fields instead of the paper's Hessian term
  /// (see the header's comment); the alignment and node constraints hold for both
  bool stripes = false;
  std::size_t max_iterations = 100;
  double tolerance = 1e-7;                ///< on ‖√D (f_{k+1} − f_k)‖
  /// Vectors iterated together, with a Rayleigh–Ritz step: 1 is the paper's iteration, whose
  /// rate μ₁/μ₂ stalls when the smallest values of (A, D) are close; a block of b converges at
  /// μ₁/μ_{b+1}.
  std::size_t block_size = 4;
  /// Iterations after which, still not converged, the Lanczos variant takes over: Spectra's
  /// shift-invert Lanczos on (A, D) at 0 through the same factorization, from the last iterate,
  /// its result then checked by one more step under the paper's rule; 0: never. With 1 (the
  /// default) the first step is the paper's, one vector: the block would be a Krylov space of
  /// the start, which Lanczos builds again. The block starts as that Krylov space, so each step
  /// adds one power of A⁻¹D to it, and where the two smallest values are close the chosen
  /// vector settles slowly (pegasus: 0.4474 and 0.4521 ×10⁻²: 16 steps even with the previous
  /// block kept in the Rayleigh–Ritz step, as in LOBPCG); Lanczos builds the whole Krylov space.
  /// Real meshes all reach Lanczos (bunny00, fandisk, pegasus: 1 step, 28 solves, 1 step:
  /// pegasus's iteration 0.23 s; with 3 block steps first 0.32 s).
  std::size_t lanczos_after = 1;
};

/// The result: the field and what it costs in each energy (FEM normalisation).
struct Constrained_eigenfunction
{
  Eigen::VectorXd f;                       ///< ‖f‖_D = 1
  double mu = 0;                           ///< fᵀ A f (the constrained objective)
  double residual_energy = 0;              ///< ‖L̂ f‖² = fᵀ (K − λD) D⁻¹ (K − λD) f
  double orientation_energy = 0;           ///< Σ ω_i D_i c_uv,i² in the rotated frames
  double alignment_energy = 0;             ///< Σ_feature ℓ_i L (c_ûv̂,i² + λ c_v̂,i²), L = π√2/√λ
  /// with stripes: the two fields (D-normalised, f ∝ stripe_u + stripe_v); empty otherwise
  Eigen::VectorXd stripe_u, stripe_v;
  std::size_t iterations = 0;              ///< of the block iteration, plus the Lanczos restarts if it took over (both fields' for stripes)
  bool converged = false;
  bool lanczos = false;                    ///< the Lanczos variant gave the result
  std::size_t node_constraints = 0;        ///< rows c_u = c_v = 0 imposed
  std::size_t dependent_node_constraints = 0; ///< of them, dropped as linearly dependent
  double seconds_factorization = 0, seconds_iteration = 0;   ///< A formed and factorized; the iteration
  double seconds_assembly = 0;             ///< the part of seconds_factorization that forms A
};

namespace internal {

// Rows i of M scaled by s_i (s as a vector over the rows).
inline Eigen::SparseMatrix<double, Eigen::RowMajor> scale_rows(const Eigen::VectorXd& s,
                                                               const Eigen::SparseMatrix<double, Eigen::RowMajor>& M)
{
  Eigen::SparseMatrix<double, Eigen::RowMajor> R = M;
  for(Eigen::Index i = 0; i < R.outerSize(); ++i)
    for(Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(R, i); it; ++it) it.valueRef() *= s[i];
  return R;
}

// The rows of the orientation and alignment penalties, weights included (√ of the energy's).
struct Penalty_rows
{
  Eigen::SparseMatrix<double, Eigen::RowMajor> orient, align;
};

// A = L·R + Σ w_t·(G_tᵀ G_t) for column-major L, R and row-major G_t, each product summed in the
// order of Eigen's (column j of L·R: L's columns k of R's column j, k ascending), each sum
// as Eigen's (x + w·y, a term alone as it is): the matrix Eigen's expression gives, bit for bit,
// in half its time (bunny00: 0.28 → 0.14 s; Eigen's products sort their columns by transposing
// twice, and each Gram matrix took a transpose of its own). With `lower_only`, the entries on
// and below the diagonal alone (the same values; half the work for a symmetric sum).
inline Eigen::SparseMatrix<double> product_plus_grams(const Eigen::SparseMatrix<double>& L, const Eigen::SparseMatrix<double>& R,
                                                      const std::vector<std::pair<double, const Eigen::SparseMatrix<double, Eigen::RowMajor>*>>& grams,
                                                      bool lower_only = false)
{
  typedef Eigen::SparseMatrix<double> M;
  const Eigen::Index n = L.rows(), m = R.cols();
  struct Factor { const M* left; const M* right; double weight; };
  std::vector<Factor> terms{{&L, &R, 1.}};
  std::vector<M> owned;   // per Gram matrix Gᵀ (G's row-major storage as it is) and G, column-major
  owned.reserve(2 * grams.size());
  for(const auto& [w, G] : grams)
  {
    owned.emplace_back(G->transpose());
    owned.emplace_back(*G);
    terms.push_back({&owned[owned.size() - 2], &owned.back(), w});
  }
  const std::size_t T = terms.size();
  // per term: the entries of column j (dense accumulators; the column each row was last met in)
  std::vector<std::vector<double>> value(T, std::vector<double>(static_cast<std::size_t>(n), 0.));
  std::vector<std::vector<Eigen::Index>> mark(T, std::vector<Eigen::Index>(static_cast<std::size_t>(n), -1));
  std::vector<Eigen::Index> seen(static_cast<std::size_t>(n), -1);
  std::vector<M::StorageIndex> merged;
  // written straight into A, reserved for the most entries the products can have (pages never
  // written cost nothing; growing and copying the arrays took as long as the products)
  Eigen::Index bound = 0;
  for(std::size_t t = 0; t < T; ++t)
  {
    const M& left = *terms[t].left;
    const M& right = *terms[t].right;
    for(Eigen::Index j = 0; j < m; ++j)
      for(M::InnerIterator r(right, j); r; ++r)
        bound += left.outerIndexPtr()[r.index() + 1] - left.outerIndexPtr()[r.index()];
  }
  M A(n, m);
  A.resizeNonZeros((std::min)(bound, n * m));
  M::StorageIndex* const outer = A.outerIndexPtr();
  M::StorageIndex* const inner = A.innerIndexPtr();
  double* const values = A.valuePtr();
  M::StorageIndex count = 0;
  outer[0] = 0;
  for(Eigen::Index j = 0; j < m; ++j)
  {
    merged.clear();
    for(std::size_t t = 0; t < T; ++t)
    {
      const M& left = *terms[t].left;
      const M& right = *terms[t].right;
      std::vector<double>& v = value[t];
      std::vector<Eigen::Index>& mk = mark[t];
      for(M::InnerIterator r(right, j); r; ++r)
        for(M::InnerIterator l(left, r.index()); l; ++l)
        {
          if(lower_only && l.index() < j) continue;
          const std::size_t i = static_cast<std::size_t>(l.index());
          if(mk[i] != j)
          {
            mk[i] = j;
            v[i] = l.value() * r.value();
            if(seen[i] != j)
            {
              seen[i] = j;
              merged.push_back(static_cast<M::StorageIndex>(i));
            }
          }
          else
            v[i] += l.value() * r.value();
        }
    }
    std::sort(merged.begin(), merged.end());
    for(M::StorageIndex i : merged)
    {
      const std::size_t k = static_cast<std::size_t>(i);
      bool has = mark[0][k] == j;
      double x = has ? value[0][k] : 0.;
      for(std::size_t t = 1; t < T; ++t)
      {
        if(mark[t][k] != j) continue;
        const double y = terms[t].weight * value[t][k];
        x = has ? x + y : y;
        has = true;
      }
      inner[count] = i;
      values[count] = x;
      ++count;
    }
    outer[j + 1] = count;
  }
  A.resizeNonZeros(count);
  return A;
}

// Which orientation rows: the paper's c_uv, or for a stripe field λ c_v² (along u) or λ c_u².
enum class Orientation_rows { hessian, along_u, along_v };

// Row i of the rotated c_uv and c_v (the identities of rotate_frames(), for one row at the
// angle psi) as (column, value) pairs, columns ascending.
inline std::pair<std::vector<std::pair<Eigen::Index, double>>, std::vector<std::pair<Eigen::Index, double>>>
rotated_row(const Taylor_operators& T, Eigen::Index i, double psi)
{
  typedef Taylor_operators::Matrix M;
  const double c = std::cos(psi), s = std::sin(psi), cs = c * s, c2 = c * c - s * s;
  std::map<Eigen::Index, std::array<double, 5>> at;   // uu, uv, vv, u, v
  auto read = [&](const M& Q, int slot) {
    for(M::InnerIterator it(Q, i); it; ++it) at[it.col()][static_cast<std::size_t>(slot)] = it.value();
  };
  read(T.Q_uu, 0), read(T.Q_uv, 1), read(T.Q_vv, 2), read(T.Q_u, 3), read(T.Q_v, 4);
  std::pair<std::vector<std::pair<Eigen::Index, double>>, std::vector<std::pair<Eigen::Index, double>>> r;
  for(const auto& [col, x] : at)
  {
    r.first.emplace_back(col, cs * (x[2] - x[0]) + c2 * x[1]);
    r.second.emplace_back(col, -s * x[3] + c * x[4]);
  }
  return r;
}

inline Penalty_rows penalty_rows(const Discrete_operators& ops, double lambda, const Constrained_eigenproblem_options& o,
                                 Orientation_rows rows = Orientation_rows::hessian)
{
  const Eigen::Index n = static_cast<Eigen::Index>(ops.number_of_vertices());
  const Taylor_operators& T = ops.taylor;
  Penalty_rows P;
  // orientation: c_uv in the frames of the direction field, rotated by frame_rotation (one angle
  // for all: only the operator the rows use is rotated)
  Eigen::VectorXd s = ops.D.cwiseSqrt();
  if(o.orientation_weights.size() != 0) s = s.cwiseProduct(o.orientation_weights.cwiseMax(0.).cwiseSqrt());
  const double c = std::cos(o.frame_rotation), sn = std::sin(o.frame_rotation);
  if(rows == Orientation_rows::hessian && !ops.orientation_hessian.empty())
  {
    const Hessian_operators& H = ops.orientation_hessian;
    P.orient = scale_rows(s, Taylor_operators::Matrix((c * sn) * (H.Q_vv - H.Q_uu) + (c * c - sn * sn) * H.Q_uv));
  }
  else if(rows == Orientation_rows::hessian)
    P.orient = scale_rows(s, Taylor_operators::Matrix((c * sn) * (T.Q_vv - T.Q_uu) + (c * c - sn * sn) * T.Q_uv));
  else if(rows == Orientation_rows::along_u)   // λ c_v², in Hessian units
    P.orient = scale_rows(std::sqrt(lambda) * s, Taylor_operators::Matrix(-sn * T.Q_u + c * T.Q_v));
  else
    P.orient = scale_rows(std::sqrt(lambda) * s, Taylor_operators::Matrix(c * T.Q_u + sn * T.Q_v));
  // alignment: c_ûv̂ and c_v̂ in the frame of the feature line at each feature vertex (the rows of
  // the feature vertices alone rotated)
  Eigen::SparseMatrix<double, Eigen::RowMajor> align(2 * n, n);
  std::vector<Eigen::Triplet<double>> entries;
  // a vertex listed more than once (where feature lines meet) takes its last angle and weight,
  // and its rows once per listing
  std::map<std::size_t, std::size_t> last;
  for(std::size_t k = 0; k < o.alignment.size(); ++k) last[o.alignment.vertices[k]] = k;
  for(std::size_t k0 = 0; k0 < o.alignment.size(); ++k0)
  {
    const std::size_t k = last[o.alignment.vertices[k0]];
    const Eigen::Index i = static_cast<Eigen::Index>(o.alignment.vertices[k]);
    // a line integral over a strip one patch wide: the length element times the quasi-dual
    // edge length π√2/√λ (the paper's D_i would make the term vanish like h under refinement)
    const double element = o.alignment.weight.empty() ? std::sqrt(ops.area[i]) : o.alignment.weight[k];
    const double sw = std::sqrt(element * CGAL_PI * std::sqrt(2. / lambda));
    const auto row = rotated_row(T, i, o.alignment.tangent_angle[k] - ops.frame_angle[i]);
    for(const auto& [col, value] : row.first) entries.emplace_back(2 * i, col, sw * value);
    for(const auto& [col, value] : row.second) entries.emplace_back(2 * i + 1, col, sw * std::sqrt(lambda) * value);   // c_v̂ in Hessian units
  }
  align.setFromTriplets(entries.begin(), entries.end());
  P.align = align;
  return P;
}

// y = P A⁻¹ x for Spectra's shift-invert mode at σ = 0 (the factorization is A's; P the
// A-orthogonal projection of the node constraints, which keeps P A⁻¹ symmetric).
template <class Solver, class Project>
class Constrained_inverse
{
public:
  typedef double Scalar;
  Constrained_inverse(Solver& solver, const Project& project, Eigen::Index n) : solver_(solver), project_(project), n_(n) {}
  Eigen::Index rows() const { return n_; }
  Eigen::Index cols() const { return n_; }
  void set_shift(double) {}
  void perform_op(const double* x, double* y) const
  {
    Eigen::VectorXd v = solver_.solve(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(x, n_)));
    project_(v);
    Eigen::Map<Eigen::VectorXd>(y, n_) = v;
  }

private:
  Solver& solver_;
  const Project& project_;
  Eigen::Index n_;
};

// y = D x (the B of the generalized problem).
class Diagonal_product
{
public:
  typedef double Scalar;
  explicit Diagonal_product(const Eigen::VectorXd& d) : d_(d) {}
  Eigen::Index rows() const { return d_.size(); }
  Eigen::Index cols() const { return d_.size(); }
  void perform_op(const double* x, double* y) const
  { Eigen::Map<Eigen::VectorXd>(y, d_.size()) = d_.cwiseProduct(Eigen::Map<const Eigen::VectorXd>(x, d_.size())); }

private:
  const Eigen::VectorXd& d_;
};

inline void check_constrained_input(const Discrete_operators& ops, double lambda, const Eigen::VectorXd& start,
                                    const Constrained_eigenproblem_options& o)
{
  const std::size_t n = ops.number_of_vertices();
  auto fail = [](const std::string& what) { throw Invalid_input("solve_constrained_eigenproblem: " + what); };
  if(!(lambda >= 0) || !std::isfinite(lambda)) fail("the eigenvalue must be finite and non-negative");
  if(static_cast<std::size_t>(start.size()) != n) fail("the start field has " + std::to_string(start.size()) +
                                                      " values for " + std::to_string(n) + " vertices");
  if(!start.allFinite()) fail("the start field has a non-finite value");
  if(!(o.orientation_weight >= 0) || !(o.alignment_weight >= 0) || !std::isfinite(o.orientation_weight) ||
     !std::isfinite(o.alignment_weight))
    fail("the orientation and alignment weights must be finite and non-negative");
  if(o.orientation_weights.size() != 0 &&
     (static_cast<std::size_t>(o.orientation_weights.size()) != n || !o.orientation_weights.allFinite() ||
      o.orientation_weights.minCoeff() < 0))
    fail("the per-vertex orientation weights must be one finite non-negative value per vertex");
  if(o.alignment.tangent_angle.size() != o.alignment.vertices.size() ||
     (!o.alignment.weight.empty() && o.alignment.weight.size() != o.alignment.vertices.size()))
    fail("the feature alignment needs one tangent angle (and weight, if any) per feature vertex");
  for(std::size_t k = 0; k < o.alignment.size(); ++k)
    if(o.alignment.vertices[k] >= n || !std::isfinite(o.alignment.tangent_angle[k]) ||
       (!o.alignment.weight.empty() && !(o.alignment.weight[k] >= 0)))
      fail("feature vertex " + std::to_string(o.alignment.vertices[k]) + " is out of range or has a bad angle or weight");
  for(std::size_t v : o.node_vertices)
    if(v >= n) fail("node vertex " + std::to_string(v) + " does not exist");
  if(o.max_iterations < 1 || !(o.tolerance > 0)) fail("at least one iteration and a positive tolerance are needed");
}

} // namespace internal

/// ‖L̂ f‖² = fᵀ (K − λD) D⁻¹ (K − λD) f (FEM normalisation): zero iff f is an eigenfunction of λ.
inline double spectral_residual(const Discrete_operators& ops, double lambda, const Eigen::VectorXd& f)
{
  const Eigen::VectorXd r = ops.K * f - lambda * ops.D.cwiseProduct(f);
  return r.cwiseProduct(ops.D.cwiseInverse()).dot(r);
}

namespace internal {

// One solve with the given orientation rows (the public function's body).
template <class NamedParameters>
Constrained_eigenfunction solve_constrained_once(const Discrete_operators& ops, double lambda, const Eigen::VectorXd& start,
                                                 const Constrained_eigenproblem_options& o, Orientation_rows rows,
                                                 const NamedParameters& np)
{
  typedef std::chrono::steady_clock Clock;
  const auto t0 = Clock::now();
  const Eigen::Index n = static_cast<Eigen::Index>(ops.number_of_vertices());
  const Eigen::VectorXd& D = ops.D;
  const Eigen::VectorXd sqrtD = D.cwiseSqrt();

  // A = (K − λD) D⁻¹ (K − λD) + w1 QoᵀQo + w2 QaᵀQa, w in the FEM normalisation
  // (K and D are symmetric, so Sᵀ D⁻¹ is S with its columns scaled: Eigen's product of a
  // transpose by a diagonal took a third of the assembly; products of column-major factors)
  const Eigen::SparseMatrix<double> S = ops.K - lambda * ops.mass_matrix();
  Eigen::SparseMatrix<double> SD = S;
  for(Eigen::Index k = 0; k < SD.outerSize(); ++k)
    for(Eigen::SparseMatrix<double>::InnerIterator it(SD, k); it; ++it) it.valueRef() /= D[k];
  const Penalty_rows P = internal::penalty_rows(ops, (std::max)(lambda, 1e-300), o, rows);
  const double w1 = 0.25 * o.orientation_weight, w2 = 0.25 * o.alignment_weight;
  std::vector<std::pair<double, const Eigen::SparseMatrix<double, Eigen::RowMajor>*>> grams;
  if(w1 > 0) grams.push_back({w1, &P.orient});
  if(w2 > 0 && o.alignment.size() > 0) grams.push_back({w2, &P.align});
  // only the lower triangle when the solver reads no more (CHOLMOD's, by default)
  constexpr bool lower = Reads_lower_triangle<typename Get_sparse_linear_solver<NamedParameters>::type>::value;
  Eigen::SparseMatrix<double> A = product_plus_grams(SD, S, grams, lower);
  auto times_A = [&](const auto& X) -> Eigen::MatrixXd {
    if constexpr(lower) return A.selfadjointView<Eigen::Lower>() * X;
    else return A * X;
  };
  // guards exact singularity (λ an eigenvalue and no penalty), far below the iteration's scale
  const double eps = 1e-10 * A.diagonal().sum() / D.sum();
  {
    // in place (the mass matrix's entries are among A's): a new matrix cost its pages again
    const Eigen::SparseMatrix<double> M = ops.mass_matrix();
    for(Eigen::Index k = 0; k < M.outerSize(); ++k)
      for(Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it) A.coeffRef(it.row(), k) += eps * it.value();
  }
  A.makeCompressed();
  const double seconds_assembly = std::chrono::duration<double>(Clock::now() - t0).count();

  auto solver = make_spd_solver(np);
  solver.factor(A, "constrained eigenproblem matrix");

  Constrained_eigenfunction R;
  // node constraints: C f = 0, Z = A⁻¹Cᵀ, Schur complement C Z and its pseudo-inverse
  const std::size_t m = 2 * o.node_vertices.size();
  Eigen::MatrixXd Z, Schur_pinv;
  Eigen::SparseMatrix<double, Eigen::RowMajor> C(static_cast<Eigen::Index>(m), n);
  if(m > 0)
  {
    std::vector<Eigen::Triplet<double>> entries;
    for(std::size_t k = 0; k < o.node_vertices.size(); ++k)
    {
      const Eigen::Index i = static_cast<Eigen::Index>(o.node_vertices[k]);
      // rows scaled to unit norm so that the rank test is relative
      const double nu = ops.taylor.Q_u.row(i).norm(), nv = ops.taylor.Q_v.row(i).norm();
      for(Taylor_operators::Matrix::InnerIterator it(ops.taylor.Q_u, i); it; ++it)
        entries.emplace_back(static_cast<Eigen::Index>(2 * k), it.col(), it.value() / nu);
      for(Taylor_operators::Matrix::InnerIterator it(ops.taylor.Q_v, i); it; ++it)
        entries.emplace_back(static_cast<Eigen::Index>(2 * k + 1), it.col(), it.value() / nv);
    }
    C.setFromTriplets(entries.begin(), entries.end());
    Z.resize(n, static_cast<Eigen::Index>(m));
    const Eigen::SparseMatrix<double> Ct = C.transpose();
    for(Eigen::Index r = 0; r < static_cast<Eigen::Index>(m); ++r) Z.col(r) = solver.solve(Eigen::VectorXd(Ct.col(r)));
    const Eigen::MatrixXd Schur = C * Z;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Schur + Schur.transpose()));
    const double top = es.eigenvalues().cwiseAbs().maxCoeff();
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m));
    for(Eigen::Index r = 0; r < static_cast<Eigen::Index>(m); ++r)
    {
      if(es.eigenvalues()[r] > 1e-10 * top) inv[r] = 1. / es.eigenvalues()[r];
      else ++R.dependent_node_constraints;
    }
    Schur_pinv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    R.node_constraints = m;
  }
  auto project = [&](Eigen::VectorXd& y) {   // A-orthogonal projection onto C y = 0
    if(m > 0) y -= Z * (Schur_pinv * (C * y));
  };
  R.seconds_factorization = std::chrono::duration<double>(Clock::now() - t0).count();
  R.seconds_assembly = seconds_assembly;

  const auto t1 = Clock::now();
  Eigen::VectorXd f = start;
  project(f);
  double norm = std::sqrt(f.cwiseProduct(D).dot(f));
  if(!(norm > 1e-12 * std::sqrt(start.cwiseProduct(D).dot(start))))
    throw Quadrangulation_failure("solve_constrained_eigenproblem: the start field vanishes under the node constraints");
  f /= norm;
  const Eigen::VectorXd f0 = f;
  const Eigen::Index b = static_cast<Eigen::Index>((std::max)(std::size_t(1), o.block_size));
  // the block as the Krylov space of f: deterministic, and holds f's own direction
  Eigen::MatrixXd X;
  auto krylov_block = [&]() {
    X.resize(n, b);
    X.col(0) = f;
    for(Eigen::Index c = 1; c < b; ++c)
    {
      Eigen::VectorXd y = solver.solve(D.cwiseProduct(X.col(c - 1)));
      project(y);
      X.col(c) = y / std::sqrt(y.cwiseProduct(D).dot(y));
    }
  };
  // when Lanczos takes over after the first step, that step is the paper's (one vector): the
  // block's Krylov space is the one Lanczos builds again (pegasus: 7 solves saved)
  const std::size_t lanczos_after = o.lanczos_after;
  if(lanczos_after == 1 && o.max_iterations > 1) X = f;
  else krylov_block();
  // among Ritz vectors V (D-orthonormal, values mu ascending) whose value ties the smallest,
  // the one nearest the start (a degenerate minimum keeps the warm start's choice)
  auto nearest_start = [&](const Eigen::VectorXd& mu, const Eigen::MatrixXd& V) {
    const Eigen::Index k = mu.size();
    Eigen::Index tie = 1;
    while(tie < k && mu[tie] - mu[0] <= 1e-7 * (std::max)(std::abs(mu[k - 1]), eps)) ++tie;
    Eigen::VectorXd y = V.leftCols(tie) * (V.leftCols(tie).transpose() * D.cwiseProduct(f0));
    if(!(y.cwiseProduct(D).dot(y) > 1e-24 * f0.cwiseProduct(D).dot(f0))) y = V.col(0);
    return y;
  };
  // eq. 15 scales y by 1/(f_kᵀ D y); the D-norm and the sign of that are kept, since the
  // scaling alone makes the norms alternate a, 1/a and the paper's test never passes
  auto normalized_like_f = [&](Eigen::VectorXd y) {
    const double along = f.cwiseProduct(D).dot(y), norm_y = std::sqrt(y.cwiseProduct(D).dot(y));
    if(!(std::abs(along) > 0) || !(norm_y > 0))
      throw Quadrangulation_failure("solve_constrained_eigenproblem: the iteration broke down");
    return Eigen::VectorXd(y / (along > 0 ? norm_y : -norm_y));
  };
  // the Lanczos variant: the smallest values of (A, D) by Spectra's shift-invert Lanczos at 0
  // through the same factorization, from the last iterate; false if it does not converge
  typedef Constrained_inverse<decltype(solver), decltype(project)> Op;
  Op op(solver, project, n);
  Diagonal_product Bop(D);
  auto lanczos = [&]() {
    // two values (the pair the block could not tell apart) in a space of 28 vectors: bunny00,
    // fandisk and pegasus converge without a restart (29 solves; pegasus in 24 vectors: 46
    // solves, one restart; with the block's four values in 16: 39 solves and three). When all
    // the values found tie the smallest, the minimum's eigenspace may be larger than what it
    // resolved (its restarts bring in other copies, and the copy nearest the start would be
    // lost): twice as many values, up to 8, then the block iteration decides (the flat torus:
    // four degenerate waves at λ = 50)
    for(Eigen::Index nev = (std::min)(b, Eigen::Index(2)); nev <= 8; nev *= 2)
    {
      const Eigen::Index ncv = (std::min)(n, nev + 26);
      if(nev < 1 || nev >= n || ncv <= nev) return false;
      try
      {
        Spectra::SymGEigsShiftSolver<Op, Diagonal_product, Spectra::GEigsMode::ShiftInvert> geigs(op, Bop, nev, ncv, 0.);
        geigs.init(f.data());
        // the paper's tolerance: Spectra's test on the Ritz residual relative to the value is
        // the move of one more inverse-iteration step, the check below (1e-10: pegasus 54
        // solves, not 29)
        geigs.compute(Spectra::SortRule::LargestMagn, static_cast<Eigen::Index>(o.max_iterations), o.tolerance);
        if(geigs.info() != Spectra::CompInfo::Successful) return false;
        R.iterations += static_cast<std::size_t>(geigs.num_iterations());
        const Eigen::VectorXd values = geigs.eigenvalues();
        const Eigen::MatrixXd vectors = geigs.eigenvectors();
        if(!values.allFinite() || !vectors.allFinite()) return false;
        std::vector<Eigen::Index> order(static_cast<std::size_t>(values.size()));
        std::iota(order.begin(), order.end(), Eigen::Index(0));
        std::stable_sort(order.begin(), order.end(), [&](Eigen::Index x, Eigen::Index y) { return values[x] < values[y]; });
        const Eigen::Index k = values.size();
        Eigen::VectorXd mu(k);
        Eigen::MatrixXd V(n, k);
        for(Eigen::Index c = 0; c < k; ++c)
        {
          mu[c] = values[order[static_cast<std::size_t>(c)]];
          V.col(c) = vectors.col(order[static_cast<std::size_t>(c)]);
        }
        if(k > 1 && mu[k - 1] - mu[0] <= 1e-7 * (std::max)(std::abs(mu[k - 1]), eps)) continue;
        f = normalized_like_f(nearest_start(mu, V));
        return true;
      }
      catch(const std::exception&)
      {
        return false;
      }
    }
    return false;
  };
  for(R.iterations = 1; R.iterations <= o.max_iterations; ++R.iterations)
  {
    // the block's solves at once (through CGAL's Eigen traits: 1.7 times as fast as one by one)
    const Eigen::Index w = X.cols();
    Eigen::MatrixXd Y = solver.solve_block(D.asDiagonal() * X);
    for(Eigen::Index c = 0; c < w; ++c)
    {
      Eigen::VectorXd y = Y.col(c);
      project(y);
      Y.col(c) = y;
    }
    if(!Y.allFinite()) throw Quadrangulation_failure("solve_constrained_eigenproblem: the iteration broke down");
    Eigen::VectorXd y;
    if(w == 1)
      y = Y.col(0);
    else
    {
      // Rayleigh–Ritz on span(Y)
      const Eigen::MatrixXd DY = D.asDiagonal() * Y;
      const Eigen::MatrixXd G = Y.transpose() * DY, H = Y.transpose() * times_A(Y);
      Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (H + H.transpose()), 0.5 * (G + G.transpose()));
      if(es.info() != Eigen::Success)
        throw Quadrangulation_failure("solve_constrained_eigenproblem: the block lost its rank");
      const Eigen::MatrixXd V = Y * es.eigenvectors();   // D-orthonormal Ritz vectors
      // (the block itself iterates on as a subspace: the choice never feeds back into it)
      y = nearest_start(es.eigenvalues(), V);
      X = V;
    }
    y = normalized_like_f(y);
    const double change = (y - f).cwiseProduct(sqrtD).norm();
    f = y;
    if(w == 1) X.col(0) = f;
    if(change < o.tolerance) { R.converged = true; break; }
    // converging slowly: the Lanczos variant (on failure the block iteration goes on)
    if(lanczos_after > 0 && R.iterations == lanczos_after && R.iterations < o.max_iterations)
    {
      if(lanczos())
      {
        // the paper's rule on its result: one more inverse-iteration step (if the step moves
        // it, the block iteration goes on from there)
        ++R.iterations;
        Eigen::VectorXd z = solver.solve(D.cwiseProduct(f));
        project(z);
        if(!z.allFinite()) throw Quadrangulation_failure("solve_constrained_eigenproblem: the iteration broke down");
        z = normalized_like_f(z);
        const double step = (z - f).cwiseProduct(sqrtD).norm();
        f = z;
        R.lanczos = true;
        if(step < o.tolerance) { R.converged = true; break; }
      }
      if(X.cols() < b) krylov_block();   // the block iteration goes on with the whole block
      else if(X.cols() == 1) X.col(0) = f;
    }
  }
  if(!R.converged) R.iterations = o.max_iterations;
  f /= std::sqrt(f.cwiseProduct(D).dot(f));
  R.seconds_iteration = std::chrono::duration<double>(Clock::now() - t1).count();

  R.residual_energy = spectral_residual(ops, lambda, f);
  R.orientation_energy = (P.orient * f).squaredNorm();
  R.alignment_energy = o.alignment.size() > 0 ? (P.align * f).squaredNorm() : 0.;
  R.mu = f.dot(times_A(f).col(0)) - eps;
  R.f = std::move(f);
  return R;
}

} // namespace internal

/// The field closest to the eigenspace of `lambda` whose Hessian follows the direction field of
/// `ops` (its frames), symmetric about the feature lines and critical at the node vertices
/// (Huang et al. 2008 eq. 13–16), from `start` (usually the selected eigenfunction); with
/// `o.stripes` the sum of two perpendicular stripe fields (see the header's comment).
/// \param ops the operators, their frames along the direction field
/// \param lambda the eigenvalue whose eigenspace the field stays close to
/// \param start the first iterate
/// \param o the weights, feature lines, node vertices and stopping rule
/// \param np optional named parameters:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{sparse_linear_solver} a model of `SparseLinearAlgebraWithFactorTraits_d`;
///     default `Default_sparse_linear_solver`.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_input for a bad eigenvalue, start field, weight or vertex index;
///   Quadrangulation_failure when the factorization fails or the start field lies in the
///   span the node constraints remove.
template <class NamedParameters = parameters::Default_named_parameters>
Constrained_eigenfunction solve_constrained_eigenproblem(const Discrete_operators& ops, double lambda,
                                                         const Eigen::VectorXd& start,
                                                         const Constrained_eigenproblem_options& o,
                                                         const NamedParameters& np = parameters::default_values())
{
  internal::check_constrained_input(ops, lambda, start, o);
  if(!o.stripes || !(o.orientation_weight > 0))
    return internal::solve_constrained_once(ops, lambda, start, o, internal::Orientation_rows::hessian, np);
  const Constrained_eigenfunction U = internal::solve_constrained_once(ops, lambda, start, o, internal::Orientation_rows::along_u, np);
  const Constrained_eigenfunction V = internal::solve_constrained_once(ops, lambda, start, o, internal::Orientation_rows::along_v, np);
  // both D-normalised: the waves of equal amplitude (the sign of each only shifts the pattern)
  Constrained_eigenfunction R;
  R.f = U.f + V.f;
  const double norm = std::sqrt(R.f.cwiseProduct(ops.D).dot(R.f));
  if(!(norm > 1e-8)) throw Quadrangulation_failure("solve_constrained_eigenproblem: the two stripe fields cancel");
  R.f /= norm;
  R.stripe_u = U.f;
  R.stripe_v = V.f;
  R.mu = 0.5 * (U.mu + V.mu);
  R.residual_energy = spectral_residual(ops, lambda, R.f);
  R.orientation_energy = U.orientation_energy + V.orientation_energy;   // each in its own rows
  R.alignment_energy =
    o.alignment.size() > 0 ? (internal::penalty_rows(ops, (std::max)(lambda, 1e-300), o).align * R.f).squaredNorm() : 0.;
  R.iterations = U.iterations + V.iterations;
  R.converged = U.converged && V.converged;
  R.lanczos = U.lanczos || V.lanczos;
  R.node_constraints = U.node_constraints;
  R.dependent_node_constraints = U.dependent_node_constraints;
  R.seconds_factorization = U.seconds_factorization + V.seconds_factorization;
  R.seconds_assembly = U.seconds_assembly + V.seconds_assembly;
  R.seconds_iteration = U.seconds_iteration + V.seconds_iteration;
  return R;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
