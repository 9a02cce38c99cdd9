// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The counter-clockwise one-ring ("umbrella") of every vertex, flattened, with the intrinsic
// quantities every stage needs: edge lengths, corner angles and the discrete polar map
// (exponential map of the 1-ring). Built once from any FaceGraph through index maps, so later
// stages work on plain arrays.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_VERTEX_UMBRELLAS_H
#define CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_VERTEX_UMBRELLAS_H

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <boost/graph/graph_traits.hpp>

#include <CGAL/number_utils.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

/// Area of a triangle from its edge lengths (Kahan's stable form of Heron's formula).
inline double triangle_area_from_lengths(double a, double b, double c)
{
  if(a < b) std::swap(a, b);
  if(a < c) std::swap(a, c);
  if(b < c) std::swap(b, c);
  const double p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
  return p > 0 ? 0.25 * std::sqrt(p) : 0.;
}

/// Intrinsic triangle quantities from vertex points: corner angles and areas from cross and dot
/// products, accurate even for needles whose angles lengths alone cannot resolve.
template <class TriangleMesh, class VertexPointMap>
struct Point_geometry
{
  typedef typename boost::graph_traits<TriangleMesh>::halfedge_descriptor halfedge_descriptor;
  const TriangleMesh& tm;
  VertexPointMap vpm;

  Point_geometry(const TriangleMesh& m, const VertexPointMap& p) : tm(m), vpm(p) {}

  std::array<double, 3> point(typename boost::graph_traits<TriangleMesh>::vertex_descriptor v) const
  {
    const auto& p = get(vpm, v);
    return {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
  }
  double length(halfedge_descriptor h) const
  {
    const auto p = point(source(h, tm)), q = point(target(h, tm));
    return std::sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]));
  }
  /// Corner at source(h) in face(h): twice the face area and the dot product of its two edges.
  void corner(halfedge_descriptor h, double& twice_area, double& dot) const
  {
    const auto o = point(source(h, tm)), a = point(target(h, tm)), b = point(source(prev(h, tm), tm));
    const double e[3] = {a[0] - o[0], a[1] - o[1], a[2] - o[2]}, f[3] = {b[0] - o[0], b[1] - o[1], b[2] - o[2]};
    const double c[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
    twice_area = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    dot = e[0] * f[0] + e[1] * f[1] + e[2] * f[2];
  }
};

/// The same quantities from a user metric (edge lengths only), by Kahan's Heron formula.
template <class TriangleMesh, class EdgeLengthMap>
struct Metric_geometry
{
  typedef typename boost::graph_traits<TriangleMesh>::halfedge_descriptor halfedge_descriptor;
  const TriangleMesh& tm;
  EdgeLengthMap elm;

  Metric_geometry(const TriangleMesh& m, const EdgeLengthMap& l) : tm(m), elm(l) {}

  double length(halfedge_descriptor h) const { return CGAL::to_double(get(elm, edge(h, tm))); }
  void corner(halfedge_descriptor h, double& twice_area, double& dot) const
  {
    const double a = length(h), b = length(prev(h, tm)), c = length(next(h, tm));
    twice_area = 2. * triangle_area_from_lengths(a, b, c);
    dot = 0.5 * (a * a + b * b - c * c);
  }
};

/// CCW one-rings of all vertices. For a border vertex the ring starts at the neighbour just
/// after the border and ends just before it, so the wedges are k = (j_k, j_{k+1}), k < m-1;
/// for an interior vertex the wedges are cyclic.
struct Vertex_umbrellas
{
  std::vector<std::size_t> offset;      // ring of vertex i is [offset[i], offset[i+1])
  std::vector<std::size_t> neighbor;    // vertex index of j_k
  std::vector<double> length;           // |p_i p_{j_k}|
  std::vector<double> wedge_angle;      // corner angle at i between j_k and j_{k+1} (0 for the border gap)
  std::vector<double> cot_weight;       // ½(cot α + cot β) of edge (i, j_k): the FEM stiffness weight
  std::vector<double> wedge_area;       // area of face (i, j_k, j_{k+1}) (0 for the border gap)
  std::vector<double> polar_angle;      // scaled polar angle of j_k in the exponential map of i
  std::vector<double> scale;            // 2π/Θ_i inside, 1 on the border (keeps flat borders isometric)
  std::vector<unsigned char> on_border;

  std::size_t size() const { return on_border.size(); }
  std::size_t begin(std::size_t i) const { return offset[i]; }
  std::size_t end(std::size_t i) const { return offset[i + 1]; }
  std::size_t valence(std::size_t i) const { return offset[i + 1] - offset[i]; }
  bool is_border(std::size_t i) const { return on_border[i] != 0; }

  /// Slot of `j` in the ring of `i`, or `end(i)` if `j` is not a neighbour.
  std::size_t slot(std::size_t i, std::size_t j) const
  {
    for(std::size_t s = begin(i); s < end(i); ++s)
      if(neighbor[s] == j) return s;
    return end(i);
  }
};

/// First outgoing halfedge of the CCW walk around `v`: the one after the border if any.
template <class TriangleMesh>
typename boost::graph_traits<TriangleMesh>::halfedge_descriptor
first_outgoing_halfedge(typename boost::graph_traits<TriangleMesh>::vertex_descriptor v,
                        const TriangleMesh& tm)
{
  auto start = opposite(halfedge(v, tm), tm);
  for(auto h : CGAL::halfedges_around_target(v, tm))
    if(is_border(h, tm)) return opposite(h, tm);
  return start;
}

/// The connectivity of the rings only (offset, neighbor, on_border); `slot_halfedges`, when
/// given, receives the outgoing halfedge of every slot (i → j_k).
template <class TriangleMesh, class VertexIndexMap>
Vertex_umbrellas make_vertex_rings(
  const TriangleMesh& tm, const VertexIndexMap& vim,
  std::vector<typename boost::graph_traits<TriangleMesh>::halfedge_descriptor>* slot_halfedges = nullptr)
{
  Vertex_umbrellas U;
  const std::size_t n = num_vertices(tm);
  U.offset.assign(n + 1, 0);
  U.on_border.assign(n, 0);
  U.neighbor.reserve(num_halfedges(tm));
  std::vector<typename boost::graph_traits<TriangleMesh>::vertex_descriptor> by_index(n);
  for(auto v : vertices(tm)) by_index[get(vim, v)] = v;
  for(std::size_t i = 0; i < n; ++i)
  {
    const auto h0 = first_outgoing_halfedge(by_index[i], tm);
    U.on_border[i] = is_border(opposite(h0, tm), tm) ? 1 : 0;
    auto h = h0;
    do
    {
      U.neighbor.push_back(get(vim, target(h, tm)));
      if(slot_halfedges) slot_halfedges->push_back(h);
      if(is_border(h, tm)) break;      // the border gap closes the ring of a border vertex
      h = opposite(prev(h, tm), tm);
    }
    while(h != h0);
    U.offset[i + 1] = U.neighbor.size();
  }
  return U;
}

/// Builds the umbrellas from a geometry (`Point_geometry` or `Metric_geometry`); `vim` maps
/// vertices to 0..n-1. The mesh must already have passed the input checks.
template <class TriangleMesh, class VertexIndexMap, class Geometry>
Vertex_umbrellas make_vertex_umbrellas(const TriangleMesh& tm, const VertexIndexMap& vim,
                                       const Geometry& geometry)
{
  const double two_pi = 2. * CGAL_PI;
  std::vector<typename boost::graph_traits<TriangleMesh>::halfedge_descriptor> slot_halfedge;
  Vertex_umbrellas U = make_vertex_rings(tm, vim, &slot_halfedge);
  const std::size_t n = U.size();
  const std::size_t slots = U.neighbor.size();
  U.length.assign(slots, 0.);
  U.cot_weight.assign(slots, 0.);
  U.wedge_angle.assign(slots, 0.);   // stays 0 for the border gap
  U.wedge_area.assign(slots, 0.);
  U.scale.assign(n, 1.);
  for(std::size_t i = 0; i < n; ++i)
  {
    const std::size_t b = U.offset[i], e = U.offset[i + 1];
    for(std::size_t s = b; s < e; ++s)
    {
      const auto h = slot_halfedge[s];
      U.length[s] = geometry.length(h);
      if(is_border(h, tm)) continue;
      double twice_area, dot;
      geometry.corner(h, twice_area, dot);
      U.wedge_angle[s] = std::atan2(twice_area, dot);
      U.wedge_area[s] = 0.5 * twice_area;
      // the corners at j_{k+1} and j_k face the edges (i, j_k) and (i, j_{k+1}); the ring of j
      // evaluates the same corners, so the weights come out exactly symmetric
      geometry.corner(prev(h, tm), twice_area, dot);
      U.cot_weight[s] += 0.5 * dot / twice_area;
      geometry.corner(next(h, tm), twice_area, dot);
      U.cot_weight[s + 1 < e ? s + 1 : b] += 0.5 * dot / twice_area;   // an interior ring closes on slot 0
    }
    double theta = 0.;
    for(std::size_t s = b; s < e; ++s) theta += U.wedge_angle[s];
    U.scale[i] = U.on_border[i] ? 1. : (theta > 0 ? two_pi / theta : 1.);
  }

  U.polar_angle.assign(slots, 0.);
  for(std::size_t i = 0; i < n; ++i)
  {
    double phi = 0.;
    for(std::size_t s = U.begin(i); s < U.end(i); ++s)
    {
      U.polar_angle[s] = phi;
      phi += U.scale[i] * U.wedge_angle[s];
    }
  }
  return U;
}

} // namespace internal
} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
