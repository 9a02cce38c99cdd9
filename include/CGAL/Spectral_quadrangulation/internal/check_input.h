// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Input checks shared by every stage that reads a triangle mesh: they throw Invalid_input with
// a message naming the problem and one offending element, and never modify the mesh.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_CHECK_INPUT_H
#define CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_CHECK_INPUT_H

#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/number_utils.h>

#include <algorithm>
#include <map>
#include <memory>
#include <type_traits>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

/// Faces whose area is below this fraction of their longest edge squared are degenerate
/// (the sine of their smallest angle is about 2·this). Needles and slivers above it are accepted.
constexpr double degenerate_face_ratio = 1e-12;

/// The fan of halfedges walked around a vertex: its size and how many of them are border
/// halfedges. A vertex is manifold iff the walk sees every halfedge ending at it (its count in
/// `incoming_halfedges`) and meets the border at most once; then `size` is its valence.
struct Vertex_fan
{
  std::size_t size = 0, border = 0;
  bool manifold(std::size_t incoming) const { return size == incoming && border <= 1; }
};

template <class PolygonMesh>
Vertex_fan walk_fan(typename boost::graph_traits<PolygonMesh>::vertex_descriptor v, const PolygonMesh& pm)
{
  Vertex_fan fan;
  for(auto h : CGAL::halfedges_around_target(v, pm))
  {
    ++fan.size;
    if(is_border(h, pm)) ++fan.border;
  }
  return fan;
}

/// Number of halfedges ending at each vertex, over the whole mesh (the walk sees one fan only).
template <class PolygonMesh, class VertexIndexMap>
std::vector<std::size_t> incoming_halfedges(const PolygonMesh& pm, const VertexIndexMap& vim)
{
  std::vector<std::size_t> incoming(num_vertices(pm), 0);
  for(auto h : halfedges(pm)) ++incoming[get(vim, target(h, pm))];
  return incoming;
}

[[noreturn]] inline void throw_invalid_input(const std::string& what)
{
  throw Invalid_input("Spectral_quadrangulation: " + what);
}

/// Checks that `tm` is a non-empty, manifold, pure triangle mesh without isolated vertices or
/// multi-edges (connectivity only); with `polygons`, faces of more than three vertices pass
/// (the caller triangulates them).
template <class TriangleMesh, class VertexIndexMap, class FaceIndexMap>
void check_mesh_connectivity(const TriangleMesh& tm, const VertexIndexMap& vim, const FaceIndexMap& fim,
                             bool polygons = false)
{
  typedef boost::graph_traits<TriangleMesh> GT;
  if(num_vertices(tm) == 0 || num_faces(tm) == 0)
    throw_invalid_input("the mesh is empty (" + std::to_string(num_vertices(tm)) + " vertices, " +
                        std::to_string(num_faces(tm)) + " faces)");

  for(auto v : vertices(tm))
    if(halfedge(v, tm) == GT::null_halfedge())
      throw_invalid_input("vertex " + std::to_string(get(vim, v)) + " is isolated (no incident face)");

  for(auto f : faces(tm))
  {
    std::size_t degree = 0;
    for(auto h : CGAL::halfedges_around_face(halfedge(f, tm), tm)) { (void)h; ++degree; }
    if(degree < 3 || (degree > 3 && !polygons))
      throw_invalid_input("face " + std::to_string(get(fim, f)) + " has " + std::to_string(degree) +
                          " vertices; only triangle meshes are accepted" +
                          (degree > 3 ? " (triangulate_faces(true) cuts such faces into triangles on a copy)" : ""));
  }

  // A manifold vertex has one umbrella: its CCW walk reaches every halfedge that ends at it,
  // and it meets the border at most once.
  const std::vector<std::size_t> incoming = incoming_halfedges(tm, vim);
  for(auto v : vertices(tm))
  {
    if(!walk_fan(v, tm).manifold(incoming[get(vim, v)]))
      throw_invalid_input("vertex " + std::to_string(get(vim, v)) +
                          " is non-manifold (its incident faces form more than one fan)");
  }

  // Two edges joining the same pair of vertices (a multi-edge) make the operators ambiguous.
  std::vector<std::size_t> ring;
  for(auto v : vertices(tm))
  {
    ring.clear();
    for(auto w : CGAL::vertices_around_target(halfedge(v, tm), tm)) ring.push_back(get(vim, w));
    std::sort(ring.begin(), ring.end());
    const auto dup = std::adjacent_find(ring.begin(), ring.end());
    if(dup != ring.end())
      throw_invalid_input("vertices " + std::to_string(get(vim, v)) + " and " + std::to_string(*dup) +
                          " are joined by more than one edge");
  }
}

/// Checks the connectivity (above), then finite coordinates and faces of non-zero area,
/// measured by `geometry` (the points or a user metric); with `polygons`, the faces of more than
/// three vertices are left to the caller's triangulation.
template <class TriangleMesh, class VertexPointMap, class VertexIndexMap, class FaceIndexMap,
          class Geometry>
void check_triangle_mesh(const TriangleMesh& tm, const VertexPointMap& vpm, const VertexIndexMap& vim,
                         const FaceIndexMap& fim, const Geometry& geometry, bool polygons = false)
{
  if(num_vertices(tm) != 0)
    for(auto v : vertices(tm))
    {
      const auto& p = get(vpm, v);
      const double x = CGAL::to_double(p.x()), y = CGAL::to_double(p.y()), z = CGAL::to_double(p.z());
      if(!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      {
        std::ostringstream os;
        os << "vertex " << get(vim, v) << " has a non-finite coordinate (" << x << " " << y << " " << z << ")";
        throw_invalid_input(os.str());
      }
    }
  check_mesh_connectivity(tm, vim, fim, polygons);

  for(auto f : faces(tm))
  {
    const auto h = halfedge(f, tm);
    if(polygons && next(next(next(h, tm), tm), tm) != h) continue;
    const double a = geometry.length(h), b = geometry.length(next(h, tm)), c = geometry.length(prev(h, tm));
    if(!(std::isfinite(a) && std::isfinite(b) && std::isfinite(c)) || !(a > 0 && b > 0 && c > 0))
      throw_invalid_input("face " + std::to_string(get(fim, f)) +
                          " has an edge of zero, negative or non-finite length");
    const double lmax = (std::max)(a, (std::max)(b, c));
    double twice_area, dot;
    geometry.corner(h, twice_area, dot);
    if(!(0.5 * twice_area > degenerate_face_ratio * lmax * lmax))
      throw_invalid_input("face " + std::to_string(get(fim, f)) + " (vertices " +
                          std::to_string(get(vim, source(h, tm))) + ", " +
                          std::to_string(get(vim, target(h, tm))) + ", " +
                          std::to_string(get(vim, target(next(h, tm), tm))) + ") has zero area");
  }
}

// An edge index map for `tm`: the caller's `edge_index_map`, else CGAL's default, except for
// halfedge data structures whose items have no ids (Polyhedron_3 with its default items), where
// CGAL 5.5's default edge index reads ids the items do not have: there, an associative map
// numbered in `edges(tm)` order.
template <class TM, class = void>
struct has_handle_halfedges : std::false_type {};
template <class TM>
struct has_handle_halfedges<TM, std::void_t<decltype(std::declval<typename boost::graph_traits<TM>::halfedge_descriptor>()->opposite())>>
  : std::true_type {};
template <class TM, class = void>
struct has_halfedge_ids : std::false_type {};
template <class TM>
struct has_halfedge_ids<TM, std::void_t<decltype(std::declval<typename boost::graph_traits<TM>::halfedge_descriptor>()->id())>>
  : std::true_type {};

template <class TM>
struct Numbered_edges
{
  typedef typename boost::graph_traits<TM>::edge_descriptor key_type;
  typedef std::size_t value_type;
  typedef std::size_t reference;
  typedef boost::readable_property_map_tag category;
  std::shared_ptr<std::map<key_type, std::size_t>> index;
  friend std::size_t get(const Numbered_edges& m, const key_type& e) { return m.index->at(e); }
};

template <class TM, class NamedParameters>
auto edge_index_map_of(const TM& tm, const NamedParameters& np)
{
  if constexpr(has_handle_halfedges<TM>::value && !has_halfedge_ids<TM>::value &&
               parameters::is_default_parameter<NamedParameters, internal_np::edge_index_t>::value)
  {
    Numbered_edges<TM> m{std::make_shared<std::map<typename boost::graph_traits<TM>::edge_descriptor, std::size_t>>()};
    std::size_t i = 0;
    for(auto e : edges(tm)) (*m.index)[e] = i++;
    return m;
  }
  else
    return CGAL::get_initialized_edge_index_map(tm, np);
}

} // namespace internal
} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
