// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Feature lines (ALGORITHMS.md §7.3–§7.4, H08 §3.5–§3.6): feature edges, from a user's edge map
// or CGAL's dihedral-angle detection, chained into polylines broken at corners (feature degree
// ≠ 2); the border is always a feature. At each feature vertex the tangent of its line, as a
// polar angle of its scaled polar map, gives the alignment rows of the constrained eigenproblem.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_FEATURE_LINES_H
#define CGAL_SPECTRAL_QUADRANGULATION_FEATURE_LINES_H

#include <CGAL/Spectral_quadrangulation/constrained_eigenproblem.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>

#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <unordered_map>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Feature polylines over vertex indices (the vertex index map's).
struct Feature_lines
{
  /// Each polyline runs corner to corner, or around a closed loop (then its first vertex is
  /// repeated at its end).
  std::vector<std::vector<std::size_t>> polylines;
  std::vector<std::size_t> corners;     ///< vertices of feature degree 1 or ≥ 3
  std::vector<unsigned> degree;         ///< feature edges per vertex
  std::size_t number_of_edges = 0;
  double length = 0;                    ///< total, from the points
};

/// Chains the edges marked by `ecm` (edge → bool), and every border edge, into polylines.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class TriangleMesh, class EdgeIsConstrainedMap, class NamedParameters = parameters::Default_named_parameters>
Feature_lines chain_feature_lines(const TriangleMesh& tm, const EdgeIsConstrainedMap& ecm,
                                  const NamedParameters& np = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point),
                                    CGAL::get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const std::size_t n = num_vertices(tm);
  Feature_lines L;
  L.degree.assign(n, 0);
  std::vector<std::vector<std::size_t>> neighbours(n);
  std::vector<std::array<double, 3>> P(n);
  for(auto v : vertices(tm))
  {
    const auto& p = get(vpm, v);
    P[get(vim, v)] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
  }
  for(auto e : edges(tm))
  {
    if(!get(ecm, e) && !is_border(e, tm)) continue;
    const std::size_t a = get(vim, source(halfedge(e, tm), tm)), b = get(vim, target(halfedge(e, tm), tm));
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
    ++L.degree[a];
    ++L.degree[b];
    ++L.number_of_edges;
    L.length += std::sqrt((P[a][0] - P[b][0]) * (P[a][0] - P[b][0]) + (P[a][1] - P[b][1]) * (P[a][1] - P[b][1]) +
                          (P[a][2] - P[b][2]) * (P[a][2] - P[b][2]));
  }
  for(auto& nb : neighbours) std::sort(nb.begin(), nb.end());   // deterministic walks
  // walk each unused feature edge: from corners first, then around the remaining loops
  std::vector<std::unordered_map<std::size_t, bool>> used(n);
  auto walk = [&](std::size_t start, std::size_t next) {
    std::vector<std::size_t> line{start};
    std::size_t prev = start, cur = next;
    used[prev][cur] = used[cur][prev] = true;
    for(;;)
    {
      line.push_back(cur);
      if(L.degree[cur] != 2 || cur == start) break;
      const std::size_t nxt = neighbours[cur][0] == prev ? neighbours[cur][1] : neighbours[cur][0];
      if(used[cur][nxt]) break;
      used[cur][nxt] = used[nxt][cur] = true;
      prev = cur;
      cur = nxt;
    }
    L.polylines.push_back(std::move(line));
  };
  for(std::size_t v = 0; v < n; ++v)
    if(L.degree[v] != 0 && L.degree[v] != 2) L.corners.push_back(v);
  for(std::size_t c : L.corners)
    for(std::size_t w : neighbours[c])
      if(!used[c][w]) walk(c, w);
  for(std::size_t v = 0; v < n; ++v)
    if(L.degree[v] == 2)
      for(std::size_t w : neighbours[v])
        if(!used[v][w]) walk(v, w);
  return L;
}

/// Marks as features the edges whose dihedral angle exceeds `angle_in_degrees` (CGAL's
/// `Polygon_mesh_processing::detect_sharp_edges`; border edges are always marked) in `ecm`
/// (a read-write edge → bool map), and chains them.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class TriangleMesh, class EdgeIsConstrainedMap, class NamedParameters = parameters::Default_named_parameters>
Feature_lines detect_feature_lines(const TriangleMesh& tm, double angle_in_degrees, EdgeIsConstrainedMap ecm,
                                   const NamedParameters& np = parameters::default_values())
{
  if(!(angle_in_degrees >= 0 && angle_in_degrees <= 180))
    throw Invalid_input("detect_feature_lines: the feature angle must be in [0°, 180°], not " +
                        std::to_string(angle_in_degrees));
  for(auto e : edges(tm)) put(ecm, e, false);
  Polygon_mesh_processing::detect_sharp_edges(
    tm, angle_in_degrees, ecm,
    CGAL::parameters::vertex_point_map(parameters::choose_parameter(
      parameters::get_parameter(np, internal_np::vertex_point), CGAL::get_const_property_map(CGAL::vertex_point, tm))));
  return chain_feature_lines(tm, ecm, np);
}

namespace internal {
// The points as doubles, indexed by the vertex index map of `np`.
template <class TriangleMesh, class NamedParameters>
std::vector<std::array<double, 3>> vertex_points(const TriangleMesh& tm, const NamedParameters& np)
{
  const auto vpm = parameters::choose_parameter(parameters::get_parameter(np, internal_np::vertex_point),
                                                CGAL::get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  std::vector<std::array<double, 3>> P(num_vertices(tm));
  for(auto v : vertices(tm))
  {
    const auto& p = get(vpm, v);
    P[get(vim, v)] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
  }
  return P;
}
} // namespace internal

/// The border vertices at a convex corner, where the quad layout wants a node of one quad: the
/// border turns towards the surface by more than `angle_in_degrees` between the chords to the
/// vertices `window` steps before and after it along the border, and also between those
/// `window` + 1 steps away (both projected on the tangent plane, the normal of the faces round
/// the vertex). Chords rather than the vertices' own turning (π minus their angle sum): on a
/// jagged border, or a hole's border of alternate fans and single triangles, that turning
/// swings by ±100° from one vertex to the next. Indexed by vertex (the vertex index map's);
/// 0 inside and along straight, gently curved or concave parts of the border.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class TriangleMesh, class NamedParameters = parameters::Default_named_parameters>
std::vector<char> border_corners(const TriangleMesh& tm, double angle_in_degrees = 45., std::size_t window = 2,
                                 const NamedParameters& np = parameters::default_values())
{
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const std::size_t n = num_vertices(tm), none = std::size_t(-1);
  typedef std::array<double, 3> V3;
  const std::vector<V3> P = internal::vertex_points(tm, np);
  auto minus = [](const V3& a, const V3& b) { return V3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto dot = [](const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto cross = [](const V3& a, const V3& b) {
    return V3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  // along the border with the surface on the left: a border half-edge runs against that way
  std::vector<std::size_t> succ(n, none), pred(n, none);
  std::vector<V3> normal(n, V3{0., 0., 0.});
  for(auto h : halfedges(tm))
  {
    const std::size_t s = get(vim, source(h, tm)), t = get(vim, target(h, tm));
    if(is_border(h, tm)) { succ[t] = s; pred[s] = t; continue; }
    const std::size_t u = get(vim, target(next(h, tm), tm));
    const V3 c = cross(minus(P[t], P[s]), minus(P[u], P[s]));   // each face round s once: twice its area along its normal
    for(int k = 0; k < 3; ++k) normal[s][k] += c[k];
  }
  std::vector<char> corner(n, 0);
  const double limit = angle_in_degrees * CGAL_PI / 180.;
  for(std::size_t i = 0; i < n; ++i)
  {
    if(succ[i] == none || pred[i] == none) continue;
    const double nn = std::sqrt(dot(normal[i], normal[i]));
    if(!(nn > 0)) continue;
    const V3 N{normal[i][0] / nn, normal[i][1] / nn, normal[i][2] / nn};
    auto tangent = [&](V3 a) {
      const double h = dot(a, N);
      for(int k = 0; k < 3; ++k) a[k] -= h * N[k];
      return a;
    };
    bool at_corner = true;
    std::size_t before = i, after = i;
    for(std::size_t k = 1; k <= window + 1 && at_corner; ++k)
    {
      before = pred[before];
      after = succ[after];
      if(k < window) continue;
      const V3 a = tangent(minus(P[i], P[before])), b = tangent(minus(P[after], P[i]));
      at_corner = std::atan2(dot(cross(a, b), N), dot(a, b)) > limit;
    }
    corner[i] = at_corner;
  }
  return corner;
}

/// The alignment rows' input: every feature vertex of degree 2 with the tangent of its line (the
/// mean of its two feature edges' directions, as lines) in its scaled polar map. Corners get no
/// row (their tangent is not defined; node constraints are the tool for them).
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class TriangleMesh, class NamedParameters = parameters::Default_named_parameters>
Feature_alignment feature_alignment(const TriangleMesh& tm, const Feature_lines& L,
                                    const NamedParameters& np = parameters::default_values())
{
  const internal::Vertex_umbrellas U = internal::point_umbrellas(tm, np);
  if(L.degree.size() != U.size()) throw Invalid_input("feature_alignment: the feature lines do not belong to this mesh");
  std::vector<std::complex<double>> line(U.size(), 0.);
  std::vector<double> element(U.size(), 0.);
  for(const auto& pl : L.polylines)
    for(std::size_t k = 0; k + 1 < pl.size(); ++k)
    {
      const std::size_t a = pl[k], b = pl[k + 1];
      element[a] += 0.5 * U.length[U.slot(a, b)];
      element[b] += 0.5 * U.length[U.slot(a, b)];
      // a line's direction as e^{2iφ}: the same for both senses of the edge
      line[a] += std::polar(1., 2. * U.polar_angle[U.slot(a, b)]);
      line[b] += std::polar(1., 2. * U.polar_angle[U.slot(b, a)]);
    }
  Feature_alignment A;
  for(std::size_t v = 0; v < U.size(); ++v)
  {
    if(L.degree[v] != 2 || !(std::abs(line[v]) > 1e-9)) continue;
    A.vertices.push_back(v);
    A.tangent_angle.push_back(0.5 * std::arg(line[v]));
    A.weight.push_back(element[v]);
  }
  return A;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
