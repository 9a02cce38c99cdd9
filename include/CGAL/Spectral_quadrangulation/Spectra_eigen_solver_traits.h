// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The default model of the concept SpectralEigenSolverTraits: Spectra's shift-invert Lanczos
// for A x = λ B x (A symmetric, B SPD) over a sparse factorization of A − σB. The factorization
// is LDLᵀ by default (A − σB is indefinite for a shift inside the spectrum, so never a
// Cholesky LLᵀ); when it breaks down or the result fails its residual check, an LU
// factorization (UMFPACK when found, else Eigen's SparseLU) takes over.
//
// Only this header includes Spectra: it costs ~14 s of compile time per translation unit.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_SPECTRA_EIGEN_SOLVER_TRAITS_H
#define CGAL_SPECTRAL_QUADRANGULATION_SPECTRA_EIGEN_SOLVER_TRAITS_H

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#ifdef CGAL_SQ_USE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif
#ifdef CGAL_SQ_USE_UMFPACK
#include <Eigen/UmfPackSupport>
#endif

#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <stdexcept>

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

/// y = (A − σB)⁻¹ x through any Eigen-API sparse factorization.
template <class Factorization>
class Shift_invert_operator
{
public:
  typedef double Scalar;
  typedef Eigen::SparseMatrix<double> Matrix;

  Shift_invert_operator(const Matrix& A, const Matrix& B) : A_(A), B_(B) {}
  Eigen::Index rows() const { return A_.rows(); }
  Eigen::Index cols() const { return A_.cols(); }

  void set_shift(double sigma)
  {
    S_ = A_ - sigma * B_;
    S_.makeCompressed();
    factorization_.compute(S_);       // S_ is a member: UMFPACK re-reads it at every solve
    if(factorization_.info() != Eigen::Success)
      throw std::runtime_error("factorization of A - sigma B failed");
  }

  void perform_op(const double* x, double* y) const
  {
    Eigen::Map<Eigen::VectorXd>(y, rows()) =
      factorization_.solve(Eigen::Map<const Eigen::VectorXd>(x, rows()));
  }

private:
  const Matrix& A_;
  const Matrix& B_;
  Matrix S_;
  mutable Factorization factorization_;
};

/// Relative residual max_i ‖A x_i − λ_i B x_i‖ / (‖A‖ + |λ_i| ‖B‖) ‖x_i‖ (∞-norms).
inline double max_relative_residual(const Eigen::SparseMatrix<double>& A, const Eigen::SparseMatrix<double>& B,
                                    const Eigen::VectorXd& values, const Eigen::MatrixXd& vectors)
{
  auto inf_norm = [](const Eigen::SparseMatrix<double>& M) {
    Eigen::VectorXd rowsum = Eigen::VectorXd::Zero(M.rows());
    for(Eigen::Index k = 0; k < M.outerSize(); ++k)
      for(Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it) rowsum[it.row()] += std::abs(it.value());
    return rowsum.size() ? rowsum.maxCoeff() : 0.;
  };
  const double nA = inf_norm(A), nB = inf_norm(B);
  double worst = 0;
  for(Eigen::Index c = 0; c < vectors.cols(); ++c)
  {
    const Eigen::VectorXd r = A * vectors.col(c) - values[c] * (B * vectors.col(c));
    const double scale = (nA + std::abs(values[c]) * nB) * vectors.col(c).lpNorm<Eigen::Infinity>();
    worst = (std::max)(worst, scale > 0 ? r.lpNorm<Eigen::Infinity>() / scale : 0.);
  }
  return worst;
}

} // namespace internal

/// Model of `SpectralEigenSolverTraits` over Spectra's `SymGEigsShiftSolver` (shift-invert mode).
/// \tparam Factorization an Eigen-API sparse factorization of a symmetric indefinite matrix;
///   default `Eigen::SimplicialLDLT` (or CHOLMOD's simplicial LDLᵀ when the package found it).
template <class Factorization =
#ifdef CGAL_SQ_USE_CHOLMOD
            Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>>
#else
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>
#endif
          >
class Spectra_eigen_solver_traits
{
public:
  typedef Eigen::SparseMatrix<double> Matrix;
  typedef Eigen::VectorXd Vector;
  typedef Eigen::MatrixXd Dense_matrix;
#ifdef CGAL_SQ_USE_UMFPACK
  typedef Eigen::UmfPackLU<Matrix> LU_factorization;
#else
  typedef Eigen::SparseLU<Matrix, Eigen::COLAMDOrdering<int>> LU_factorization;
#endif

  /// Convergence tolerance of the Lanczos iteration and the residual accepted on its result.
  explicit Spectra_eigen_solver_traits(double tolerance = 1e-10, double residual_tolerance = 1e-8,
                                       int max_iterations = 1000)
    : tolerance_(tolerance), residual_tolerance_(residual_tolerance), max_iterations_(max_iterations)
  {}

  /// The `k` eigenpairs of A x = λ B x nearest `sigma`: values ascending, vectors B-orthonormal.
  /// Returns false when no factorization gave a converged, accurate band.
  bool eigenpairs_near(const Matrix& A, const Matrix& B, std::size_t k, double sigma,
                       Vector& values, Dense_matrix& vectors)
  {
    used_lu_ = false;
    if(solve<Factorization>(A, B, k, sigma, values, vectors)) return true;
    used_lu_ = true;
    return solve<LU_factorization>(A, B, k, sigma, values, vectors);
  }

  /// Number of eigenvalues below `sigma`, from the inertia of an LDLᵀ factorization of
  /// A − σB (Sylvester's law). Returns false when `sigma` is too close to an eigenvalue.
  bool count_eigenvalues_below(const Matrix& A, const Matrix& B, double sigma, std::size_t& count) const
  {
    Matrix S = A - sigma * B;
    S.makeCompressed();
    Eigen::SimplicialLDLT<Matrix> ldlt(S);
    if(ldlt.info() != Eigen::Success) return false;
    const Eigen::VectorXd& d = ldlt.vectorD();
    const double dmax = d.cwiseAbs().maxCoeff();
    if(!(dmax > 0) || !d.allFinite() || d.cwiseAbs().minCoeff() <= 1e-13 * dmax) return false;
    count = static_cast<std::size_t>((d.array() < 0).count());
    return true;
  }

  /// True if the last `eigenpairs_near` needed the LU fallback.
  bool used_lu_fallback() const { return used_lu_; }

private:
  template <class Fac>
  bool solve(const Matrix& A, const Matrix& B, std::size_t k, double sigma, Vector& values, Dense_matrix& vectors)
  {
    const Eigen::Index n = A.rows();
    if(k == 0 || static_cast<Eigen::Index>(k) >= n) return false;
    const Eigen::Index nev = static_cast<Eigen::Index>(k);
    const Eigen::Index ncv = (std::min)(n, (std::max)(2 * nev + 1, nev + 20));
    try
    {
      internal::Shift_invert_operator<Fac> op(A, B);
      Spectra::SparseSymMatProd<double> Bop(B);
      Spectra::SymGEigsShiftSolver<internal::Shift_invert_operator<Fac>, Spectra::SparseSymMatProd<double>,
                                   Spectra::GEigsMode::ShiftInvert> geigs(op, Bop, nev, ncv, sigma);
      geigs.init();
      geigs.compute(Spectra::SortRule::LargestMagn, max_iterations_, tolerance_);
      if(geigs.info() != Spectra::CompInfo::Successful) return false;
      const Vector ev = geigs.eigenvalues();
      const Dense_matrix V = geigs.eigenvectors();
      if(!ev.allFinite() || !V.allFinite()) return false;
      std::vector<Eigen::Index> order(static_cast<std::size_t>(ev.size()));
      std::iota(order.begin(), order.end(), Eigen::Index(0));
      std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return ev[a] < ev[b]; });
      values.resize(ev.size());
      vectors.resize(V.rows(), V.cols());
      for(std::size_t c = 0; c < order.size(); ++c)
      {
        values[static_cast<Eigen::Index>(c)] = ev[order[c]];
        vectors.col(static_cast<Eigen::Index>(c)) = V.col(order[c]);
      }
      return internal::max_relative_residual(A, B, values, vectors) <= residual_tolerance_;
    }
    catch(const std::exception&)
    {
      return false;
    }
  }

  double tolerance_, residual_tolerance_;
  int max_iterations_;
  bool used_lu_ = false;
};

/// The package's default generalized eigen-solver traits.
typedef Spectra_eigen_solver_traits<> Default_eigen_solver_traits;

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
