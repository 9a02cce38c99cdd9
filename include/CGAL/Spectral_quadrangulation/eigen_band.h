// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 2, first half: bands of eigenpairs of K φ = μ D φ (paper §3.2) through a model of
// SpectralEigenSolverTraits. Two entry points: the k pairs nearest a shift, and every pair in
// an interval. The interval driver steps band by band (as Vallet and Lévy 2008 do) but makes
// the bands meet at cut points placed in clear spectral gaps and checks each slice against the
// exact eigenvalue count of Sylvester's inertia, so a multiple eigenvalue is never split,
// lost or duplicated.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_EIGEN_BAND_H
#define CGAL_SPECTRAL_QUADRANGULATION_EIGEN_BAND_H

#include <CGAL/Spectral_quadrangulation/Spectra_eigen_solver_traits.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Eigenpairs of K φ = μ D φ: `values` ascending, `vectors` D-orthonormal columns.
struct Eigen_band
{
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  std::size_t size() const { return static_cast<std::size_t>(values.size()); }
};

namespace internal {

inline double spectral_scale(double a, double b) { return (std::max)({std::abs(a), std::abs(b), 1e-300}); }

/// Count of eigenvalues below `sigma`; nudges `sigma` when it sits on an eigenvalue.
template <class EigenSolverTraits>
std::size_t count_below(EigenSolverTraits& es, const Eigen::SparseMatrix<double>& A,
                        const Eigen::SparseMatrix<double>& B, double& sigma, double nudge)
{
  std::size_t count = 0;
  for(int attempt = 0; attempt < 8; ++attempt)
  {
    if(es.count_eigenvalues_below(A, B, sigma, count)) return count;
    sigma += nudge;
    nudge *= 2.;
  }
  throw Quadrangulation_failure("Spectral_quadrangulation: cannot count the eigenvalues below " +
                                std::to_string(sigma));
}

} // namespace internal

/// The `k` eigenpairs of A x = μ B x nearest `sigma` (A symmetric, B SPD).
/// A shift that makes A − σB singular (σ on an eigenvalue, e.g. 0 for a Laplacian) is moved
/// slightly. \throws Quadrangulation_failure when the solver fails on every attempt.
template <class EigenSolverTraits>
Eigen_band eigenpairs_near(const Eigen::SparseMatrix<double>& A, const Eigen::SparseMatrix<double>& B,
                           std::size_t k, double sigma, EigenSolverTraits& es)
{
  if(A.rows() != A.cols() || B.rows() != A.rows())
    throw Invalid_input("Spectral_quadrangulation: eigenpairs_near: matrix sizes do not match");
  if(k == 0 || static_cast<Eigen::Index>(k) >= A.rows())
    throw Invalid_input("Spectral_quadrangulation: " + std::to_string(k) + " eigenpairs asked of a " +
                        std::to_string(A.rows()) + "-vertex problem (at most n-1)");
  if(!std::isfinite(sigma))
    throw Invalid_input("Spectral_quadrangulation: the shift must be finite");
  Eigen_band band;
  double shift = sigma;
  double nudge = 1e-7 * internal::spectral_scale(sigma, 1.);
  for(int attempt = 0; attempt < 4; ++attempt)
  {
    if(es.eigenpairs_near(A, B, k, shift, band.values, band.vectors)) return band;
    shift = sigma - nudge;      // below: for σ = 0 this makes K − σD positive definite
    nudge *= 10.;
  }
  throw Quadrangulation_failure("Spectral_quadrangulation: no eigenpairs found near " + std::to_string(sigma));
}

/// Every eigenpair of A x = μ B x with `lo <= μ < hi`, each exactly once, found band by band
/// with bands of `band_size` pairs. \throws Quadrangulation_failure if a slice's pairs disagree
/// with its inertia count after the band was enlarged.
template <class EigenSolverTraits>
Eigen_band eigenpairs_in_interval(const Eigen::SparseMatrix<double>& A, const Eigen::SparseMatrix<double>& B,
                                  double lo, double hi, EigenSolverTraits& es, std::size_t band_size = 16)
{
  if(!(std::isfinite(lo) && std::isfinite(hi)) || !(lo < hi))
    throw Invalid_input("Spectral_quadrangulation: eigenpairs_in_interval needs finite lo < hi");
  const std::size_t n = static_cast<std::size_t>(A.rows());
  const double nudge = 1e-9 * internal::spectral_scale(lo, hi);
  double a = lo, b = hi;
  const std::size_t count_lo = internal::count_below(es, A, B, a, -nudge);
  const std::size_t count_hi = internal::count_below(es, A, B, b, nudge);
  const std::size_t total = count_hi - count_lo;

  std::vector<double> values;
  std::vector<Eigen::VectorXd> vectors;
  double t = a;                      // everything below t is done
  std::size_t count_t = count_lo;
  std::size_t previous_band_begin = 0;
  double width = (b - a) * static_cast<double>(band_size) / static_cast<double>((std::max<std::size_t>)(total, 1));
  std::size_t k = (std::min)(band_size, n - 1);
  int failures = 0;
  while(values.size() < total)
  {
    if(failures > 6)
      throw Quadrangulation_failure("Spectral_quadrangulation: the band driver cannot resolve the spectrum near " +
                                    std::to_string(t));
    const double sigma = t + 0.4 * width;
    Eigen_band band = eigenpairs_near(A, B, k, sigma, es);
    double radius = 0;
    for(Eigen::Index c = 0; c < band.values.size(); ++c) radius = (std::max)(radius, std::abs(band.values[c] - sigma));
    // Values at the band's radius may miss partners of a multiple eigenvalue: only those
    // strictly inside it are known to be complete.
    const double complete_below = sigma + radius * (1. - 1e-9);
    std::vector<Eigen::Index> inside;   // ascending, >= t
    for(Eigen::Index c = 0; c < band.values.size(); ++c)
      if(band.values[c] >= t) inside.push_back(c);

    double cut;
    if(complete_below >= b)
      cut = b;
    else
    {
      // the widest clear gap between a complete value and its successor, preferring the upper half
      double best = -1., best_upper = -1., cut_any = t, cut_upper = t;
      for(std::size_t q = 0; q + 1 < inside.size(); ++q)
      {
        const double v0 = band.values[inside[q]], v1 = band.values[inside[q + 1]];
        if(!(v0 < complete_below)) break;
        const double gap = v1 - v0;
        if(gap <= 1e-8 * internal::spectral_scale(v0, v1)) continue;
        if(gap > best) { best = gap; cut_any = 0.5 * (v0 + v1); }
        if(v0 >= sigma && gap > best_upper) { best_upper = gap; cut_upper = 0.5 * (v0 + v1); }
      }
      if(best < 0)                    // one cluster fills the band: enlarge it
      {
        k = (std::min)(2 * k, n - 1);
        ++failures;
        continue;
      }
      cut = best_upper > 0 ? cut_upper : cut_any;
    }
    double cut_checked = cut;
    const std::size_t count_cut = (cut == b) ? count_hi : internal::count_below(es, A, B, cut_checked, 0.);
    std::vector<Eigen::Index> slice;
    for(Eigen::Index c : inside)
      if(band.values[c] < cut) slice.push_back(c);
    if(count_cut - count_t != slice.size())
    {
      // pairs are missing: below the band (centre it lower) or inside it (enlarge it)
      if(sigma - radius > t) width = 1.5 * radius;
      else k = (std::min)(2 * k, n - 1);
      ++failures;
      continue;
    }
    // Vectors of different bands are D-orthogonal only up to (Lanczos tolerance / gap): restore
    // it against the previous band, whose values are the nearest across the cut.
    const std::size_t previous_band_end = values.size();
    for(Eigen::Index c : slice)
    {
      Eigen::VectorXd x = band.vectors.col(c);
      for(std::size_t p = previous_band_begin; p < previous_band_end; ++p)
        x -= (vectors[p].dot(B * x)) * vectors[p];
      x /= std::sqrt(x.dot(B * x));
      values.push_back(band.values[c]);
      vectors.push_back(x);
    }
    previous_band_begin = previous_band_end;
    t = cut;
    count_t = count_cut;
    width = 2. * radius;
    failures = 0;
  }

  Eigen_band result;
  result.values.resize(static_cast<Eigen::Index>(values.size()));
  result.vectors.resize(A.rows(), static_cast<Eigen::Index>(values.size()));
  for(std::size_t c = 0; c < values.size(); ++c)
  {
    result.values[static_cast<Eigen::Index>(c)] = values[c];
    result.vectors.col(static_cast<Eigen::Index>(c)) = vectors[c];
  }
  return result;
}

/// The `k` eigenpairs of the operators' K φ = μ D φ nearest `sigma`.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{eigen_solver_traits} a model of `SpectralEigenSolverTraits`; default
///     `Default_eigen_solver_traits`.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class NamedParameters = parameters::Default_named_parameters>
Eigen_band compute_eigen_band(const Discrete_operators& ops, std::size_t k, double sigma,
                              const NamedParameters& np = parameters::default_values())
{
  typedef typename internal_np::Lookup_named_param_def<internal_np::eigen_solver_traits_t, NamedParameters,
                                                       Default_eigen_solver_traits>::type Traits;
  Traits es = parameters::choose_parameter<Traits>(parameters::get_parameter(np, internal_np::eigen_solver_traits));
  return eigenpairs_near(ops.K, ops.mass_matrix(), k, sigma, es);
}

/// Every eigenpair of the operators' K φ = μ D φ with `lo <= μ < hi`.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{eigen_solver_traits} a model of `SpectralEigenSolverTraits`; default
///     `Default_eigen_solver_traits`.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class NamedParameters = parameters::Default_named_parameters>
Eigen_band compute_eigenpairs_in_interval(const Discrete_operators& ops, double lo, double hi,
                                          const NamedParameters& np = parameters::default_values(),
                                          std::size_t band_size = 16)
{
  typedef typename internal_np::Lookup_named_param_def<internal_np::eigen_solver_traits_t, NamedParameters,
                                                       Default_eigen_solver_traits>::type Traits;
  Traits es = parameters::choose_parameter<Traits>(parameters::get_parameter(np, internal_np::eigen_solver_traits));
  return eigenpairs_in_interval(ops.K, ops.mass_matrix(), lo, hi, es, band_size);
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
