// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 2b, first part: the eigenvalue for a requested size (ALGORITHMS.md §2.1) and the
// squareness of a field's complex (Huang et al. 2008 §3.2, eq. 7). Locally an eigenfunction is
// A cos(αx + φ) cos(βy + ψ) with λ = α² + β²; its Morse–Smale cells are squares iff α = β, and
// E_square = α²/β² + β²/α² ≥ 2 reads that off the Hessian at the extrema:
// E_square = (c_uu + c_vv)² / (c_uu c_vv − c_uv²) − 2.
//
// Size (FEM normalisation, K f = λ D f): a field with P quasi-dual quads has λ ≈ 2π²P/A, where
// A is the area of the metric D (Σ D_i: the sizing-weighted area when a sizing map is given);
// the quasi-dual edge length is then π√2/√λ.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_EIGENFUNCTION_SELECTION_H
#define CGAL_SPECTRAL_QUADRANGULATION_EIGENFUNCTION_SELECTION_H

#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>

#include <CGAL/number_type_config.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// The eigenvalue whose eigenfunctions have about `patches` quasi-dual quads on a surface whose
/// metric has area `area` (Σ D_i of Discrete_operators).
/// \throws Invalid_input unless both are positive and finite.
inline double eigenvalue_for_patches(double area, double patches)
{
  if(!(area > 0) || !std::isfinite(area) || !(patches > 0) || !std::isfinite(patches))
    throw Invalid_input("eigenvalue_for_patches: the area and the number of patches must be positive");
  return 2. * CGAL_PI * CGAL_PI * patches / area;
}

/// The number of patches for `faces` output quads with a d × d grid per patch.
inline double patches_for_faces(double faces, int subdivision)
{
  if(!(faces > 0) || !std::isfinite(faces) || subdivision < 1)
    throw Invalid_input("patches_for_faces: the number of faces must be positive and the subdivision at least 1");
  return faces / (double(subdivision) * subdivision);
}

/// The number of patches for output quads of edge length `h` with a d × d grid per patch (the
/// quasi-dual edge is d·h, a patch covers (d·h)²).
inline double patches_for_edge_length(double area, double h, int subdivision)
{
  if(!(area > 0) || !(h > 0) || !std::isfinite(h) || subdivision < 1)
    throw Invalid_input("patches_for_edge_length: the area and the edge length must be positive and the subdivision at least 1");
  const double edge = h * subdivision;
  return area / (edge * edge);
}

/// E_square over a set of extrema.
struct Square_score
{
  double mean = 0, p90 = 0;          ///< over the extrema with a definite Hessian
  std::size_t extrema = 0;           ///< where it was evaluated
  std::size_t indefinite = 0;        ///< "extrema" with c_uu c_vv − c_uv² ≤ 0, skipped
};

/// E_square of `f` at `vertices` (extrema of f), from the fitted Hessians of `ops`.
/// \throws Invalid_input if `f` does not have one value per vertex.
inline Square_score square_score(const Discrete_operators& ops, const Eigen::VectorXd& f,
                                 const std::vector<std::size_t>& vertices)
{
  if(static_cast<std::size_t>(f.size()) != ops.number_of_vertices())
    throw Invalid_input("square_score: the field has " + std::to_string(f.size()) + " values for " +
                        std::to_string(ops.number_of_vertices()) + " vertices");
  Square_score S;
  std::vector<double> E;
  const Eigen::VectorXd c_uu = ops.taylor.Q_uu * f, c_uv = ops.taylor.Q_uv * f, c_vv = ops.taylor.Q_vv * f;
  for(std::size_t v : vertices)
  {
    if(v >= ops.number_of_vertices()) throw Invalid_input("square_score: vertex " + std::to_string(v) + " does not exist");
    const Eigen::Index i = static_cast<Eigen::Index>(v);
    const double uu = c_uu[i], uv = c_uv[i], vv = c_vv[i];
    const double det = uu * vv - uv * uv;
    if(!(det > 0)) { ++S.indefinite; continue; }
    E.push_back((uu + vv) * (uu + vv) / det - 2.);
  }
  S.extrema = E.size();
  if(E.empty()) return S;
  for(double e : E) S.mean += e / static_cast<double>(E.size());
  std::sort(E.begin(), E.end());
  S.p90 = E[static_cast<std::size_t>(std::floor(0.9 * static_cast<double>(E.size() - 1)))];
  return S;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
