// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 1 of the pipeline (Huang et al. 2008, §3.1, §3.3, §3.6): the cotangent stiffness K,
// the lumped mass D with size control, per-vertex tangent frames from the exponential map of
// the 1-ring, and the Taylor operators Q_* of the weighted quadratic fit (eq. 1).
//
// Normalisation: K is the P1 finite-element stiffness (½ cot weights), so K φ = μ D φ has
// μ ≈ the eigenvalue of −Δ (l(l+1) on the unit sphere). The paper's L is −2K.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_DISCRETE_OPERATORS_H
#define CGAL_SPECTRAL_QUADRANGULATION_DISCRETE_OPERATORS_H

#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/Named_function_parameters.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// The Taylor operators of the local quadratic fit (paper eq. 1): for a field f over the
/// vertices, row i of `Q_uu * f` is the coefficient c_uu of the quadratic
/// q_i(u,v) = c_0 + c_u u + c_v v + ½(c_uu u² + 2 c_uv uv + c_vv v²) fitted around vertex i,
/// in the tangent frame of vertex i.
struct Taylor_operators
{
  typedef Eigen::SparseMatrix<double> Matrix;
  Matrix Q_0, Q_u, Q_v, Q_uu, Q_uv, Q_vv;
};

/// Re-expresses every row in a frame rotated by `psi[i]` (the new u axis makes the angle
/// psi[i] with the old one, counter-clockwise) by the exact rotation identities: no refit.
inline Taylor_operators rotate_frames(const Taylor_operators& T, const Eigen::VectorXd& psi)
{
  const Eigen::ArrayXd c = psi.array().cos(), s = psi.array().sin();
  const Eigen::VectorXd cc = (c * c).matrix(), ss = (s * s).matrix(), cs = (c * s).matrix(),
                        c2 = (c * c - s * s).matrix();
  Taylor_operators R;
  R.Q_0 = T.Q_0;
  R.Q_u = c.matrix().asDiagonal() * T.Q_u + s.matrix().asDiagonal() * T.Q_v;
  R.Q_v = (-s).matrix().asDiagonal() * T.Q_u + c.matrix().asDiagonal() * T.Q_v;
  R.Q_uu = cc.asDiagonal() * T.Q_uu + (2. * cs).asDiagonal() * T.Q_uv + ss.asDiagonal() * T.Q_vv;
  R.Q_vv = ss.asDiagonal() * T.Q_uu - (2. * cs).asDiagonal() * T.Q_uv + cc.asDiagonal() * T.Q_vv;
  R.Q_uv = cs.asDiagonal() * (T.Q_vv - T.Q_uu) + c2.asDiagonal() * T.Q_uv;
  return R;
}

/// Same rotation at every vertex (e.g. π/4 for the quasi-dual complex).
inline Taylor_operators rotate_frames(const Taylor_operators& T, double psi)
{
  return rotate_frames(T, Eigen::VectorXd::Constant(T.Q_0.rows(), psi));
}

/// Everything stage 1 computes, indexed by the vertex index map (0..n-1).
struct Discrete_operators
{
  Eigen::SparseMatrix<double> K;   ///< cotan stiffness (½ cot, Neumann on the border), SPSD, K·1 = 0
  Eigen::VectorXd D;               ///< lumped mass with size control: D_i = area_i / h_i²
  Eigen::VectorXd area;            ///< geometric lumped area (paper eq. 2); weights of the fit
  double total_area = 0;           ///< sum of `area`
  /// Angle of the frame's u axis in the scaled polar map of vertex i, measured from the first
  /// edge of its CCW ring (`reference_neighbor`): the projected direction, or 0 without one.
  Eigen::VectorXd frame_angle;
  std::vector<std::size_t> reference_neighbor;
  Taylor_operators taylor;         ///< Q_* in the frames given by `frame_angle`
  /// Rings of the fitting stencil per vertex (1 to 3); 0 marks a Tikhonov-regularised fit.
  std::vector<unsigned char> fit_rings;
  std::size_t number_of_widened_fits = 0;       ///< vertices fitted on more than their 1-ring
  std::size_t number_of_regularized_fits = 0;   ///< vertices whose fit needed regularisation
  std::size_t number_of_unprojectable_directions = 0; ///< directions normal to the surface (frame kept on the first edge)

  std::size_t number_of_vertices() const { return static_cast<std::size_t>(D.size()); }
  /// D as a diagonal sparse matrix (the B of the generalized eigenproblem K φ = μ D φ).
  Eigen::SparseMatrix<double> mass_matrix() const
  {
    Eigen::SparseMatrix<double> M(D.size(), D.size());
    M.reserve(Eigen::VectorXi::Constant(D.size(), 1));
    for(Eigen::Index i = 0; i < D.size(); ++i) M.insert(i, i) = D[i];
    M.makeCompressed();
    return M;
  }
};

namespace internal {

/// Reciprocal condition number (Eigen's LDLᵀ estimate) below which a fit is rejected.
constexpr double fit_rcond_threshold = 1e-8;
constexpr int max_fit_rings = 3;

/// Points of a fitting stencil in the polar map of its centre (the centre first).
struct Stencil
{
  std::vector<std::size_t> vertex;
  std::vector<double> u, v;
  std::vector<double> rho;     // angle, in the centre's map, of each vertex's own reference edge
  void clear() { vertex.clear(); u.clear(); v.clear(); rho.clear(); }
  std::size_t size() const { return vertex.size(); }
};

/// Places the `rings`-ring of vertex i: ring 1 by the exponential map of i, further rings by
/// discrete exponential-map propagation (Schmidt et al. 2006): a vertex l reached from a placed
/// vertex j sits at x_j + R(ρ_j)·(polar coordinates of l in the map of j), averaged over its
/// placed neighbours of the previous ring. Exact (isometric) on planar meshes.
inline void place_stencil(const Vertex_umbrellas& U, std::size_t i, int rings, Stencil& S,
                          std::vector<int>& mark)
{
  S.clear();
  S.vertex.push_back(i); S.u.push_back(0.); S.v.push_back(0.); S.rho.push_back(0.);
  mark[i] = 0;
  for(std::size_t s = U.begin(i); s < U.end(i); ++s)
  {
    const std::size_t j = U.neighbor[s];
    const double phi = U.polar_angle[s];
    mark[j] = static_cast<int>(S.size());
    S.vertex.push_back(j);
    S.u.push_back(U.length[s] * std::cos(phi));
    S.v.push_back(U.length[s] * std::sin(phi));
    S.rho.push_back(phi + CGAL_PI - U.polar_angle[U.slot(j, i)]);
  }
  std::size_t prev_begin = 1;
  std::vector<int> count;
  for(int r = 2; r <= rings; ++r)
  {
    const std::size_t prev_end = S.size();
    for(std::size_t a = prev_begin; a < prev_end; ++a)
    {
      const std::size_t j = S.vertex[a];
      for(std::size_t t = U.begin(j); t < U.end(j); ++t)
      {
        const std::size_t l = U.neighbor[t];
        const double dir = S.rho[a] + U.polar_angle[t];
        if(mark[l] < 0)
        {
          mark[l] = static_cast<int>(S.size());
          S.vertex.push_back(l); S.u.push_back(0.); S.v.push_back(0.);
          S.rho.push_back(dir + CGAL_PI - U.polar_angle[U.slot(l, j)]);
          count.resize(S.size(), 0);
        }
        const std::size_t b = static_cast<std::size_t>(mark[l]);
        if(b < prev_end) continue;             // already placed in an inner ring
        S.u[b] += S.u[a] + U.length[t] * std::cos(dir);
        S.v[b] += S.v[a] + U.length[t] * std::sin(dir);
        ++count[b];
      }
    }
    for(std::size_t b = prev_end; b < S.size(); ++b)
    {
      S.u[b] /= count[b];
      S.v[b] /= count[b];
      count[b] = 0;
    }
    prev_begin = prev_end;
    if(prev_begin == S.size()) break;         // the whole component is placed
  }
  for(std::size_t a = 0; a < S.size(); ++a) mark[S.vertex[a]] = -1;
}

/// Taylor operators fitted in the frame whose u axis makes the angle `frame_angle[i]` with the
/// first edge of vertex i. Records the rings used per vertex (0 = regularised).
inline Taylor_operators fit_taylor_operators(const Vertex_umbrellas& U, const Eigen::VectorXd& area,
                                             const Eigen::VectorXd& frame_angle,
                                             std::vector<unsigned char>& fit_rings)
{
  typedef Eigen::Matrix<double, Eigen::Dynamic, 6> Basis;
  typedef Eigen::Matrix<double, 6, 6> Matrix6;
  const std::size_t n = U.size();
  std::vector<Eigen::Triplet<double>> trip[6];
  for(auto& t : trip) t.reserve(8 * n);
  fit_rings.assign(n, 1);

  Stencil S;
  std::vector<int> mark(n, -1);
  Basis B;
  Eigen::Matrix<double, 6, Eigen::Dynamic> BtW, G;
  for(std::size_t i = 0; i < n; ++i)
  {
    double h = 0.;
    for(std::size_t s = U.begin(i); s < U.end(i); ++s) h += U.length[s];
    h /= static_cast<double>(U.valence(i));
    const double c = std::cos(frame_angle[i]), sn = std::sin(frame_angle[i]);

    bool accepted = false;
    for(int rings = U.is_border(i) ? 2 : 1; rings <= max_fit_rings + 1 && !accepted; ++rings)
    {
      const bool regularize = rings > max_fit_rings;
      if(!regularize || S.size() == 0) place_stencil(U, i, (std::min)(rings, max_fit_rings), S, mark);
      const Eigen::Index m = static_cast<Eigen::Index>(S.size());
      B.resize(m, 6);
      BtW.resize(6, m);
      for(Eigen::Index a = 0; a < m; ++a)
      {
        // rotate into the requested frame and scale by the local edge length (conditioning)
        const double u = ( c * S.u[a] + sn * S.v[a]) / h;
        const double v = (-sn * S.u[a] + c * S.v[a]) / h;
        B.row(a) << 1., u, v, 0.5 * u * u, u * v, 0.5 * v * v;
        BtW.col(a) = B.row(a).transpose() * (area[S.vertex[a]] / area[i]);
      }
      Matrix6 N = BtW * B;
      if(regularize)
        N.diagonal().tail<3>().array() += 1e-6 * N.trace();
      Eigen::LDLT<Matrix6> ldlt(N);
      if(!regularize && (m < 7 || !(ldlt.rcond() >= fit_rcond_threshold)))
        continue;
      if(regularize)
        G = ldlt.solve(BtW);
      else
      {
        // least squares through QR of √W·B: the error grows with cond(B), not cond(N) = cond(B)²
        Basis WB(m, 6);
        Eigen::MatrixXd sqrtW = Eigen::MatrixXd::Zero(m, m);
        for(Eigen::Index a = 0; a < m; ++a)
        {
          const double w = std::sqrt(area[S.vertex[a]] / area[i]);
          WB.row(a) = w * B.row(a);
          sqrtW(a, a) = w;
        }
        G = WB.householderQr().solve(sqrtW);
      }
      const double unscale[6] = {1., 1. / h, 1. / h, 1. / (h * h), 1. / (h * h), 1. / (h * h)};
      for(int k = 0; k < 6; ++k)
        for(Eigen::Index a = 0; a < m; ++a)
          trip[k].emplace_back(static_cast<int>(i), static_cast<int>(S.vertex[a]), G(k, a) * unscale[k]);
      fit_rings[i] = regularize ? 0 : static_cast<unsigned char>(rings);
      accepted = true;
    }
  }
  Taylor_operators T;
  Taylor_operators::Matrix* Q[6] = {&T.Q_0, &T.Q_u, &T.Q_v, &T.Q_uu, &T.Q_uv, &T.Q_vv};
  for(int k = 0; k < 6; ++k)
  {
    Q[k]->resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    Q[k]->setFromTriplets(trip[k].begin(), trip[k].end());
  }
  return T;
}

/// Angle, in the scaled polar map of vertex i, of the tangent direction `d` (projected along
/// the angle-weighted vertex normal). The tangent-plane angle is mapped piecewise linearly
/// from the projected edges to their polar angles. Returns NaN if d is normal to the surface.
inline double direction_polar_angle(const Vertex_umbrellas& U, const std::vector<Eigen::Vector3d>& P,
                                    std::size_t i, const Eigen::Vector3d& d)
{
  const double two_pi = 2. * CGAL_PI;
  const std::size_t b = U.begin(i), m = U.valence(i);
  auto edge = [&](std::size_t k) -> Eigen::Vector3d { return P[U.neighbor[b + k]] - P[i]; };
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for(std::size_t k = 0; k < m; ++k)
  {
    if(U.wedge_angle[b + k] == 0.) continue;
    const Eigen::Vector3d fn = edge(k).cross(edge((k + 1) % m));
    if(fn.norm() > 0) normal += U.wedge_angle[b + k] * fn.normalized();
  }
  if(!(normal.norm() > 0)) return std::numeric_limits<double>::quiet_NaN();
  normal.normalize();
  auto project = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - x.dot(normal) * normal; };
  const Eigen::Vector3d dt = project(d);
  Eigen::Vector3d t0 = project(edge(0));
  if(!(dt.norm() > 1e-12 * d.norm()) || !(t0.norm() > 0)) return std::numeric_limits<double>::quiet_NaN();
  t0.normalize();
  const Eigen::Vector3d t1 = normal.cross(t0);
  auto tangent_angle = [&](const Eigen::Vector3d& x) {
    const double a = std::atan2(x.dot(t1), x.dot(t0));
    return a < 0 ? a + two_pi : a;
  };
  const double alpha_d = tangent_angle(dt);
  // unwrapped tangent-plane angles of the edges, and their polar angles
  double alpha_prev = 0.;
  for(std::size_t k = 0; k < m; ++k)
  {
    const bool closing = (k + 1 == m);
    if(closing && U.is_border(i)) break;
    const double alpha_next = closing ? two_pi : tangent_angle(edge(k + 1));
    const double phi_k = U.polar_angle[b + k];
    const double phi_next = closing ? two_pi : U.polar_angle[b + k + 1];
    if(alpha_d >= alpha_prev && alpha_d < alpha_next)
    {
      const double t = (alpha_d - alpha_prev) / (alpha_next - alpha_prev);
      return phi_k + t * (phi_next - phi_k);
    }
    if(alpha_next > alpha_prev) alpha_prev = alpha_next;
  }
  // in the border gap (or past a non-monotone projection): continue isometrically
  return U.polar_angle[b + m - 1] + (alpha_d - alpha_prev);
}

} // namespace internal

namespace internal {

template <class TriangleMesh, class VertexPointMap, class VertexIndexMap, class FaceIndexMap, class Geometry,
          class NamedParameters>
Discrete_operators compute_discrete_operators(const TriangleMesh& tm, const VertexPointMap& vpm,
                                              const VertexIndexMap& vim, const FaceIndexMap& fim,
                                              const Geometry& geometry, const NamedParameters& np)
{
  using parameters::get_parameter;
  typedef boost::graph_traits<TriangleMesh> GT;
  constexpr bool has_direction = !parameters::is_default_parameter<NamedParameters, internal_np::direction_map_t>::value;
  constexpr bool has_sizing = !parameters::is_default_parameter<NamedParameters, internal_np::sizing_map_t>::value;

  check_triangle_mesh(tm, vpm, vim, fim, geometry);
  const std::size_t n = num_vertices(tm);

  Discrete_operators ops;
  ops.area = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));

  // K and the lumped areas, face by face (border edges simply miss the second cot term).
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(12 * num_faces(tm));
  for(auto f : faces(tm))
  {
    const auto h = halfedge(f, tm);
    const typename GT::halfedge_descriptor hs[3] = {h, next(h, tm), prev(h, tm)};
    double twice_area = 0, dot = 0;
    for(int k = 0; k < 3; ++k)
    {
      // halfedge k is opposite the corner at source(prev(hs[k])): ½ cot of that corner
      geometry.corner(prev(hs[k], tm), twice_area, dot);
      const double w = 0.5 * dot / twice_area;
      const double A = 0.5 * twice_area;
      const int s = static_cast<int>(get(vim, source(hs[k], tm)));
      const int t = static_cast<int>(get(vim, target(hs[k], tm)));
      trip.emplace_back(s, t, -w);
      trip.emplace_back(t, s, -w);
      trip.emplace_back(s, s, w);
      trip.emplace_back(t, t, w);
      ops.area[get(vim, source(hs[k], tm))] += A / 3.;
    }
  }
  ops.K.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  ops.K.setFromTriplets(trip.begin(), trip.end());
  ops.K.makeCompressed();
  ops.total_area = ops.area.sum();

  ops.D = ops.area;
  if constexpr(has_sizing)
  {
    const auto sizing = get_parameter(np, internal_np::sizing_map);
    for(auto v : vertices(tm))
    {
      const double hv = CGAL::to_double(get(sizing, v));
      if(!(std::isfinite(hv) && hv > 0))
        throw_invalid_input("sizing_map gives " + std::to_string(hv) + " at vertex " +
                                      std::to_string(get(vim, v)) + "; sizes must be finite and positive");
      ops.D[get(vim, v)] /= hv * hv;
    }
  }

  // Frames and Taylor operators.
  const Vertex_umbrellas U = make_vertex_umbrellas(tm, vim, geometry);
  ops.reference_neighbor.resize(n);
  for(std::size_t i = 0; i < n; ++i) ops.reference_neighbor[i] = U.neighbor[U.begin(i)];
  ops.frame_angle = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if constexpr(has_direction)
  {
    const auto dmap = get_parameter(np, internal_np::direction_map);
    std::vector<Eigen::Vector3d> P(n);
    for(auto v : vertices(tm))
    {
      const auto& p = get(vpm, v);
      P[get(vim, v)] = Eigen::Vector3d(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    }
    for(auto v : vertices(tm))
    {
      const auto& dv = get(dmap, v);
      const Eigen::Vector3d d(CGAL::to_double(dv.x()), CGAL::to_double(dv.y()), CGAL::to_double(dv.z()));
      const std::size_t i = get(vim, v);
      const double phi = std::isfinite(d.squaredNorm()) ? direction_polar_angle(U, P, i, d)
                                                        : std::numeric_limits<double>::quiet_NaN();
      if(std::isfinite(phi)) ops.frame_angle[i] = phi;
      else ++ops.number_of_unprojectable_directions;
    }
  }
  ops.taylor = fit_taylor_operators(U, ops.area, ops.frame_angle, ops.fit_rings);
  for(unsigned char r : ops.fit_rings)
  {
    if(r != 1) ++ops.number_of_widened_fits;
    if(r == 0) ++ops.number_of_regularized_fits;
  }
  return ops;
}

} // namespace internal

/// Computes stage 1 on a triangle mesh.
///
/// \tparam TriangleMesh a model of `FaceListGraph` (pure triangle, manifold, possibly with border)
/// \param np optional named parameters among
///   - `vertex_point_map`, `vertex_index_map`, `face_index_map`: as usual in CGAL;
///   - `direction_map` (vertex → `Vector_3`): the u axis of each frame is this direction
///     projected into the tangent plane; default: the first edge of each vertex's ring;
///   - `sizing_map` (vertex → FT > 0): relative target edge length h; D is scaled by (1/h)²;
///     default 1;
///   - `edge_length_map` (edge → FT > 0): an intrinsic metric used instead of the point
///     distances (for K, D and the frames; the points still project `direction_map`).
/// \throws Invalid_input for an empty, non-triangle or non-manifold mesh, an isolated vertex,
///   a non-finite coordinate, a face of zero area or a non-positive size; the mesh is untouched.
template <class TriangleMesh, class NamedParameters = parameters::Default_named_parameters>
Discrete_operators compute_discrete_operators(const TriangleMesh& tm,
                                              const NamedParameters& np = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  typedef boost::graph_traits<TriangleMesh> GT;

  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point),
                                    CGAL::get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);

  constexpr bool has_metric = !parameters::is_default_parameter<NamedParameters, internal_np::edge_length_map_t>::value;
  constexpr bool has_direction = !parameters::is_default_parameter<NamedParameters, internal_np::direction_map_t>::value;
  constexpr bool has_sizing = !parameters::is_default_parameter<NamedParameters, internal_np::sizing_map_t>::value;

  // Corner angles and areas come from the points (accurate on needles), or from the lengths
  // of a user metric.
  if constexpr(has_metric)
  {
    const internal::Metric_geometry<TriangleMesh, std::decay_t<decltype(get_parameter(np, internal_np::edge_length_map))>>
      geometry(tm, get_parameter(np, internal_np::edge_length_map));
    return internal::compute_discrete_operators(tm, vpm, vim, fim, geometry, np);
  }
  else
  {
    const internal::Point_geometry<TriangleMesh, std::decay_t<decltype(vpm)>> geometry(tm, vpm);
    return internal::compute_discrete_operators(tm, vpm, vim, fim, geometry, np);
  }
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif // CGAL_SPECTRAL_QUADRANGULATION_DISCRETE_OPERATORS_H
