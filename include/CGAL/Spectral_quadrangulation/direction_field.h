// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The automatic direction field (ALGORITHMS.md §7.1–§7.2, H08 §4): a smooth 4-RoSy (cross)
// field that follows the principal curvature directions where the surface is anisotropic, is
// tangent to the border and to feature lines, and is smooth elsewhere.
//
// Per vertex the field is a complex number z_i = r e^{4iψ} in the scaled polar map of vertex i
// (the frames of discrete_operators.h), so the four directions ψ + kπ/2 are one value. Guidance:
// the curvature 2-RoSy Σ_edges θ_e |e| e^{2iφ_e} (θ_e the dihedral angle; its argument gives a
// principal direction, its size relative to Σ |θ_e||e| the anisotropy ω ∈ [0, 1]), squared.
// Smoothing: the screened Dirichlet energy of the vertex connection Laplacian (Knöppel et al.
// 2013's connection, raised to the 4th power)
//   Σ_edges w_ij |z_i − ρ_ij z_j|² + τ Σ_i A_i |z_i − ω_i q_i|²,  ρ_ij = e^{4i(φ_ij − φ_ji)},
// with τ = 1/ℓ² for a smoothing length ℓ of a tenth of √area, border and feature vertices held at
// their tangent (|z| = 1). One real SPD solve of size 2·(free vertices).
#ifndef CGAL_SPECTRAL_QUADRANGULATION_DIRECTION_FIELD_H
#define CGAL_SPECTRAL_QUADRANGULATION_DIRECTION_FIELD_H

#include <CGAL/Spectral_quadrangulation/Solver_traits.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>

#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/number_type_config.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <cmath>
#include <complex>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// A cross field on the vertices, in the scaled polar maps of `Discrete_operators`.
struct Direction_field
{
  Eigen::VectorXd angle;        ///< ψ_i ∈ [0, π/2): polar angle of one of the four directions
  Eigen::VectorXd anisotropy;   ///< ω_i ∈ [0, 1] of the curvature guidance (0: umbilic or flat)
  /// 4 × the index of the field around each face (face index map order): ±1 at the
  /// singularities of a cross field (index ±1/4), 0 elsewhere.
  std::vector<int> face_index_quarters;
  std::size_t number_of_singularities = 0;
  int total_index_quarters = 0;            ///< 4 χ on a closed surface (Poincaré–Hopf)
  std::size_t constrained_vertices = 0;    ///< border and feature vertices held tangent
};

namespace internal {

inline double wrap_quarter(double a)   // into (−π/4, π/4]
{
  const double q = 0.5 * CGAL_PI;
  return a - q * std::ceil((a - 0.25 * CGAL_PI) / q);
}

inline Eigen::Vector3d to_eigen(const std::array<double, 3>& p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

} // namespace internal

/// The field's angles as the frames of `ops` (its Taylor operators turned by the exact rotation
/// identities, no refit): orientation control then follows the field.
inline void orient_frames(Discrete_operators& ops, const Eigen::VectorXd& angle)
{
  if(angle.size() != ops.frame_angle.size())
    throw Invalid_input("orient_frames: " + std::to_string(angle.size()) + " angles for " +
                        std::to_string(ops.frame_angle.size()) + " vertices");
  ops.taylor = rotate_frames(ops.taylor, angle - ops.frame_angle);
  ops.orientation_hessian = rotate_frames(ops.orientation_hessian, angle - ops.frame_angle);
  ops.frame_angle = angle;
}

/// Computes the automatic cross field of the triangle mesh `tm`.
/// \param tm a triangle mesh, model of `FaceListGraph`
/// \param np optional named parameters:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
///   \cgalParamNBegin{edge_is_constrained_map} edge → bool: feature edges, the field is held
///     tangent to them (the border always is); default: none.\cgalParamNEnd
///   \cgalParamNBegin{sparse_linear_solver} a model of `SparseLinearAlgebraWithFactorTraits_d`;
///     default `Default_sparse_linear_solver`.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_input for a mesh the operators refuse.
template <class TriangleMesh, class NamedParameters = parameters::Default_named_parameters>
Direction_field compute_direction_field(const TriangleMesh& tm, const NamedParameters& np = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point),
                                    CGAL::get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  const internal::Point_geometry<TriangleMesh, std::decay_t<decltype(vpm)>> geometry(tm, vpm);
  internal::check_triangle_mesh(tm, vpm, vim, fim, geometry);
  const internal::Vertex_umbrellas U = internal::make_vertex_umbrellas(tm, vim, geometry);
  const std::size_t n = U.size();
  const double pi = CGAL_PI;

  std::vector<Eigen::Vector3d> P(n);
  for(auto v : vertices(tm)) P[get(vim, v)] = internal::to_eigen(geometry.point(v));

  // feature edges (and the border) as vertex pairs
  constexpr bool has_features = !parameters::is_default_parameter<NamedParameters, internal_np::edge_is_constrained_t>::value;
  std::vector<std::vector<std::size_t>> feature_slots(n);   // slots of feature edges per vertex
  if constexpr(has_features)
  {
    const auto ecm = get_parameter(np, internal_np::edge_is_constrained);
    for(auto e : edges(tm))
    {
      if(!get(ecm, e)) continue;
      const std::size_t a = get(vim, source(halfedge(e, tm), tm)), b = get(vim, target(halfedge(e, tm), tm));
      feature_slots[a].push_back(U.slot(a, b));
      feature_slots[b].push_back(U.slot(b, a));
    }
  }
  for(std::size_t i = 0; i < n; ++i)
    if(U.is_border(i))   // the border edges are the first and last slots
    {
      feature_slots[i].push_back(U.begin(i));
      feature_slots[i].push_back(U.end(i) - 1);
    }

  Direction_field F;
  F.anisotropy = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  // guidance: the curvature 2-RoSy, squared
  std::vector<std::complex<double>> q(n, 0.), fixed(n, 0.);
  std::vector<char> is_fixed(n, 0);
  for(std::size_t i = 0; i < n; ++i)
  {
    std::complex<double> z2 = 0.;
    double total = 0.;
    const std::size_t b = U.begin(i), m = U.valence(i);
    for(std::size_t k = 0; k < m; ++k)
    {
      const std::size_t s = b + k;
      // the two wedges at edge (i, j_k): k−1 and k; none across the border
      const bool has_prev = U.is_border(i) ? k > 0 : true, has_next = U.is_border(i) ? k + 1 < m : true;
      if(!has_prev || !has_next) continue;
      const Eigen::Vector3d e = P[U.neighbor[s]] - P[i];
      const Eigen::Vector3d a = P[U.neighbor[b + (k + 1) % m]] - P[i], c = P[U.neighbor[b + (k + m - 1) % m]] - P[i];
      const Eigen::Vector3d n1 = e.cross(a), n2 = c.cross(e);   // normals of wedges k and k−1
      if(!(n1.norm() > 0) || !(n2.norm() > 0) || !(e.norm() > 0)) continue;
      const double theta = std::atan2(n2.cross(n1).dot(e.normalized()), n2.dot(n1) / 1.) ;
      const double phi = U.polar_angle[s];
      z2 += theta * e.norm() * std::polar(1., 2. * phi);
      total += std::abs(theta) * e.norm();
    }
    if(total > 0 && std::abs(z2) > 0)
    {
      F.anisotropy[static_cast<Eigen::Index>(i)] = std::abs(z2) / total;
      const std::complex<double> unit = z2 / std::abs(z2);
      q[i] = F.anisotropy[static_cast<Eigen::Index>(i)] * unit * unit;
    }
    // tangent to the feature edges (their 4th powers averaged: ±the tangent and its normal agree)
    if(!feature_slots[i].empty())
    {
      std::complex<double> t = 0.;
      for(std::size_t s : feature_slots[i]) t += std::polar(1., 4. * U.polar_angle[s]);
      if(std::abs(t) > 1e-6 * double(feature_slots[i].size()))
      {
        fixed[i] = t / std::abs(t);
        is_fixed[i] = 1;
        ++F.constrained_vertices;
      }
    }
  }

  // the screened connection Laplacian over the free vertices, in real form [Re; Im]
  std::vector<Eigen::Index> free_index(n, -1);
  Eigen::Index nf = 0;
  for(std::size_t i = 0; i < n; ++i)
    if(!is_fixed[i]) free_index[i] = nf++;
  double area = 0, mean_w = 0;
  std::vector<double> vertex_area(n, 0.);
  for(std::size_t i = 0; i < n; ++i)
    for(std::size_t s = U.begin(i); s < U.end(i); ++s)
    {
      vertex_area[i] += U.wedge_area[s] / 3.;
      mean_w += std::abs(U.cot_weight[s]) / double(U.neighbor.size());
    }
  for(double a : vertex_area) area += a;
  const double ell = 0.1 * std::sqrt(area), tau = 1. / (ell * ell);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * nf);
  std::vector<Eigen::Triplet<double>> T;
  for(std::size_t i = 0; i < n; ++i)
  {
    const Eigen::Index fi = free_index[i];
    if(fi < 0) continue;
    double diagonal = tau * vertex_area[i];
    rhs[fi] += tau * vertex_area[i] * q[i].real();
    rhs[nf + fi] += tau * vertex_area[i] * q[i].imag();
    for(std::size_t s = U.begin(i); s < U.end(i); ++s)
    {
      const std::size_t j = U.neighbor[s];
      const std::size_t back = U.slot(j, i);
      const double w = (std::max)(U.cot_weight[s], 0.) + 1e-6 * mean_w;
      diagonal += w;
      const std::complex<double> rho = std::polar(1., 4. * (U.polar_angle[s] - U.polar_angle[back]));
      // the term −w ρ z_j in row i: −w(ρ_r a_j − ρ_i b_j) + i·(−w)(ρ_i a_j + ρ_r b_j)
      if(free_index[j] >= 0)
      {
        const Eigen::Index fj = free_index[j];
        T.emplace_back(fi, fj, -w * rho.real());
        T.emplace_back(fi, nf + fj, w * rho.imag());
        T.emplace_back(nf + fi, fj, -w * rho.imag());
        T.emplace_back(nf + fi, nf + fj, -w * rho.real());
      }
      else
      {
        const std::complex<double> c = w * rho * fixed[j];
        rhs[fi] += c.real();
        rhs[nf + fi] += c.imag();
      }
    }
    T.emplace_back(fi, fi, diagonal);
    T.emplace_back(nf + fi, nf + fi, diagonal);
  }
  std::vector<std::complex<double>> z(fixed);
  if(nf > 0)
  {
    Eigen::SparseMatrix<double> A(2 * nf, 2 * nf);
    A.setFromTriplets(T.begin(), T.end());
    auto solver = internal::make_spd_solver(np);
    solver.factor(A, "direction field system");
    const Eigen::VectorXd x = solver.solve(rhs);
    for(std::size_t i = 0; i < n; ++i)
      if(free_index[i] >= 0) z[i] = std::complex<double>(x[free_index[i]], x[nf + free_index[i]]);
  }
  F.angle.resize(static_cast<Eigen::Index>(n));
  for(std::size_t i = 0; i < n; ++i)
  {
    double psi = std::abs(z[i]) > 0 ? std::arg(z[i]) / 4. : 0.;
    if(psi < 0) psi += 0.5 * pi;
    F.angle[static_cast<Eigen::Index>(i)] = psi;
  }

  // index around each face: the field's turning along its edges (after transport) plus the
  // holonomy of the scaled polar maps, Σ_corners (s − 1)·θ
  F.face_index_quarters.assign(num_faces(tm), 0);
  for(auto f : faces(tm))
  {
    double turn = 0;
    for(auto h : CGAL::halfedges_around_face(halfedge(f, tm), tm))
    {
      const std::size_t i = get(vim, source(h, tm)), j = get(vim, target(h, tm));
      const std::size_t sij = U.slot(i, j), sji = U.slot(j, i);
      turn += internal::wrap_quarter(F.angle[Eigen::Index(j)] -
                                     (F.angle[Eigen::Index(i)] - U.polar_angle[sij] + U.polar_angle[sji] + pi));
      turn += (U.scale[i] - 1.) * U.wedge_angle[sij];
    }
    const int index = static_cast<int>(std::lround(turn / (0.5 * pi)));
    F.face_index_quarters[get(fim, f)] = index;
    F.total_index_quarters += index;
    F.number_of_singularities += index != 0;
  }
  return F;
}

/// The 3D unit vector of the field's direction ψ_i at each vertex (in the plane of the wedge it
/// falls in), written to `vector_map` (vertex → a `Vector_3` of the mesh's kernel).
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class TriangleMesh, class VectorMap, class NamedParameters = parameters::Default_named_parameters>
void direction_field_vectors(const TriangleMesh& tm, const Direction_field& F, VectorMap vector_map,
                             const NamedParameters& np = parameters::default_values())
{
  typedef typename boost::property_traits<VectorMap>::value_type Vector_3;
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  std::vector<Eigen::Vector3d> P;
  const internal::Vertex_umbrellas U = internal::point_umbrellas(tm, np, &P);
  if(static_cast<std::size_t>(F.angle.size()) != U.size())
    throw Invalid_input("direction_field_vectors: the field does not belong to this mesh");
  for(auto v : vertices(tm))
  {
    const std::size_t i = get(vim, v), b = U.begin(i), m = U.valence(i);
    const double psi = F.angle[Eigen::Index(i)];
    std::size_t k = 0;   // the wedge holding ψ (the last one past a border's gap)
    while(k + 1 < m && U.polar_angle[b + k + 1] <= psi && !(U.is_border(i) && k + 2 == m)) ++k;
    const Eigen::Vector3d e = P[U.neighbor[b + k]] - P[i], a = P[U.neighbor[b + (k + 1) % m]] - P[i];
    Eigen::Vector3d normal = e.cross(a);
    Eigen::Vector3d d = e.normalized();
    if(normal.norm() > 0)
    {
      normal.normalize();
      const double t = (psi - U.polar_angle[b + k]) / U.scale[i];
      d = std::cos(t) * e.normalized() + std::sin(t) * normal.cross(e.normalized());
    }
    put(vector_map, v, Vector_3(d.x(), d.y(), d.z()));
  }
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
