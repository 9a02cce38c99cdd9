// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Sparse SPD solves of the package (the constrained eigenproblem's A, the Dirichlet systems of
// the parameterization) go through a model of CGAL's `SparseLinearAlgebraWithFactorTraits_d`,
// as in Heat_method_3 and PMP's fair(). The default is CHOLMOD's supernodal LLᵀ when the build
// found SuiteSparse (macro CGAL_SQ_USE_CHOLMOD), else Eigen's SimplicialLDLT. The supernodal
// factors go through the system BLAS, and the outputs depend on it (elephant: 2907 quads with
// Debian's reference BLAS, 2502 with OpenBLAS); CHOLMOD's simplicial LLᵀ
// (Cholmod_simplicial_sparse_linear_solver) calls no BLAS, and with it the outputs were the same
// files under both (elephant, mech-holes-shark, rocker-arm with field and features). It is not
// the default: its outputs are other ones again (mech-holes-shark 45 inverted quads instead of
// 41), and it is slower on large meshes (fandisk subdivided to 414k vertices: parameterization
// 46.5 → 58.9 s), though a little faster up to 45k vertices with the reference BLAS.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_SOLVER_TRAITS_H
#define CGAL_SPECTRAL_QUADRANGULATION_SOLVER_TRAITS_H

#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>

#include <CGAL/Eigen_solver_traits.h>
#include <CGAL/Eigen_sparse_matrix.h>
#include <CGAL/Eigen_vector.h>
#include <Eigen/Sparse>
#ifdef CGAL_SQ_USE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

#include <memory>
#include <string>
#include <type_traits>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Always available: Eigen's simplicial LDLᵀ behind CGAL's solver interface.
typedef CGAL::Eigen_solver_traits<Eigen::SimplicialLDLT<CGAL::Eigen_sparse_matrix<double>::EigenType>>
  Eigen_sparse_linear_solver;

#ifdef CGAL_SQ_USE_CHOLMOD
/// CHOLMOD's supernodal LLᵀ behind CGAL's solver interface (SPD matrices only); its dense blocks
/// go through the system BLAS.
typedef CGAL::Eigen_solver_traits<Eigen::CholmodSupernodalLLT<CGAL::Eigen_sparse_matrix<double>::EigenType>>
  Cholmod_sparse_linear_solver;
/// CHOLMOD's simplicial LLᵀ behind CGAL's solver interface (SPD matrices only): no BLAS, so the
/// outputs do not depend on the system's.
typedef CGAL::Eigen_solver_traits<Eigen::CholmodSimplicialLLT<CGAL::Eigen_sparse_matrix<double>::EigenType>>
  Cholmod_simplicial_sparse_linear_solver;
typedef Cholmod_sparse_linear_solver Default_sparse_linear_solver;
#else
typedef Eigen_sparse_linear_solver Default_sparse_linear_solver;
#endif

namespace internal {

// A X = B solved for every column of B: one at a time through the concept's API, or all at
// once through the Eigen solver inside CGAL's Eigen_solver_traits (CHOLMOD's triangular solves
// with a block of right-hand sides take about the time of two single ones).
template <class LinearAlgebraTraits>
struct Block_solve
{
  template <class SolveOne>
  static bool run(LinearAlgebraTraits&, const Eigen::MatrixXd& B, Eigen::MatrixXd& X, const SolveOne& solve_one)
  {
    X.resize(B.rows(), B.cols());
    for(Eigen::Index c = 0; c < B.cols(); ++c) X.col(c) = solve_one(Eigen::VectorXd(B.col(c)));
    return true;
  }
};
template <class EigenSolver>
struct Block_solve<CGAL::Eigen_solver_traits<EigenSolver>>
{
  template <class SolveOne>
  static bool run(CGAL::Eigen_solver_traits<EigenSolver>& la, const Eigen::MatrixXd& B, Eigen::MatrixXd& X, const SolveOne&)
  {
    X = la.solver().solve(B);
    return la.solver().info() == Eigen::Success;
  }
};

/// Whether the solver reads only the lower triangle of the matrix it factors (Eigen's solvers
/// with `UpLo == Lower` behind CGAL's traits: CHOLMOD's, SimplicialLDLT): a symmetric matrix is
/// then formed on and below its diagonal alone.
template <class LinearAlgebraTraits, class = void>
struct Reads_lower_triangle : std::false_type {};
template <class EigenSolver>
struct Reads_lower_triangle<CGAL::Eigen_solver_traits<EigenSolver>, std::void_t<decltype(EigenSolver::UpLo)>>
  : std::integral_constant<bool, int(EigenSolver::UpLo) == int(Eigen::Lower)> {};

/// Factor once, solve many times, through any model of `SparseLinearAlgebraWithFactorTraits_d`,
/// using only the concept's API (so a user's model works as well as CGAL's).
template <class LinearAlgebraTraits>
class SPD_solver
{
  typedef typename LinearAlgebraTraits::Matrix LA_matrix;
  typedef typename LinearAlgebraTraits::Vector LA_vector;

public:
  explicit SPD_solver(const LinearAlgebraTraits& la = LinearAlgebraTraits()) : la_(la) {}

  /// Factors the symmetric positive definite `A`; throws Quadrangulation_failure on failure.
  void factor(const Eigen::SparseMatrix<double>& A, const std::string& what = "SPD system")
  {
    n_ = static_cast<std::size_t>(A.rows());
    if constexpr(std::is_same<LA_matrix, CGAL::Eigen_sparse_matrix<double>>::value)
      matrix_ = std::make_unique<LA_matrix>(A);   // CGAL's Eigen matrix wraps a copy (entry by entry took a tenth of the constrained solve)
    else
    {
      matrix_ = std::make_unique<LA_matrix>(n_);
      for(Eigen::Index k = 0; k < A.outerSize(); ++k)
        for(Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
          matrix_->set_coef(static_cast<std::size_t>(it.row()), static_cast<std::size_t>(it.col()), it.value(), true);
    }
    typename LinearAlgebraTraits::NT d;
    if(!la_.factor(*matrix_, d))
      throw Quadrangulation_failure("Spectral_quadrangulation: factorization of the " + what + " failed");
  }

  /// Solves A x = b with the last factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& b)
  {
    LA_vector B(n_), X(n_);
    for(std::size_t i = 0; i < n_; ++i) B[i] = b[static_cast<Eigen::Index>(i)];
    if(!la_.linear_solver(B, X))
      throw Quadrangulation_failure("Spectral_quadrangulation: sparse solve failed");
    Eigen::VectorXd x(static_cast<Eigen::Index>(n_));
    for(std::size_t i = 0; i < n_; ++i) x[static_cast<Eigen::Index>(i)] = X[i];
    return x;
  }

  /// Solves A X = B (every column of B) with the last factorization.
  Eigen::MatrixXd solve_block(const Eigen::MatrixXd& B)
  {
    Eigen::MatrixXd X;
    if(!Block_solve<LinearAlgebraTraits>::run(la_, B, X, [this](const Eigen::VectorXd& b) { return solve(b); }))
      throw Quadrangulation_failure("Spectral_quadrangulation: sparse solve failed");
    return X;
  }

private:
  LinearAlgebraTraits la_;
  std::unique_ptr<LA_matrix> matrix_;   // must outlive the factorization (CGAL's traits keep a pointer)
  std::size_t n_ = 0;
};

/// The SPD solver a stage uses: the named parameter `sparse_linear_solver` (a model of
/// `SparseLinearAlgebraWithFactorTraits_d`), else `Default_sparse_linear_solver`.
template <class NamedParameters>
struct Get_sparse_linear_solver
{
  typedef typename internal_np::Lookup_named_param_def<internal_np::sparse_linear_solver_t, NamedParameters,
                                                       Default_sparse_linear_solver>::type type;
};

template <class NamedParameters>
SPD_solver<typename Get_sparse_linear_solver<NamedParameters>::type> make_spd_solver(const NamedParameters& np)
{
  typedef typename Get_sparse_linear_solver<NamedParameters>::type LA;
  return SPD_solver<LA>(parameters::choose_parameter<LA>(parameters::get_parameter(np, internal_np::sparse_linear_solver)));
}

} // namespace internal
/// The SPD solver of the amplitude smoothing (a scalar system on the vertices, one factorization
/// and a few solves): that of the named parameter `sparse_linear_solver`, but CHOLMOD's
/// simplicial LLᵀ instead of its supernodal one (the default): on that system the simplicial
/// factorization is twice as fast with Debian's reference BLAS (bunny00's 37.7k vertices: 0.13 →
/// 0.07 s), and the smoothing needs no more precision.
template <class NamedParameters>
auto make_smoothing_solver(const NamedParameters& np)
{
#ifdef CGAL_SQ_USE_CHOLMOD
  if constexpr(std::is_same<typename internal::Get_sparse_linear_solver<NamedParameters>::type,
                            Cholmod_sparse_linear_solver>::value)
    return internal::SPD_solver<Cholmod_simplicial_sparse_linear_solver>();
  else
#endif
    return internal::make_spd_solver(np);
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
