// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The entry point (DESIGN.md §4): a triangle mesh in (closed or with border), a pure-quad mesh out, through the
// stages of the package — operators, a band of eigenfunctions near the eigenvalue of the
// requested size, the Morse–Smale complex of each simplified to that size, the most square of
// them (E_square at the extrema, Huang et al. 2008 §3.2) among those whose quasi-dual atlas is
// valid, the seamless parameterization over it, the d × d grid of every patch, a relaxation.
//
// The selected eigenfunction is then twisted by the constrained eigenproblem (orientation along
// the user's or the automatic cross field, alignment to feature lines, node constraints), and
// the constrained field's layout replaces the selection's when it is valid and of the size asked.
// The caller's mesh is first copied into a canonical Surface_mesh (its numbering, faces from their
// smallest vertex), so that the output does not depend on the data structure and the stages are
// compiled once. Several components are quadrangulated one by one. On a mesh with border the complex is the
// Neumann one (the half of the doubled surface's), the border made of quad sides by the atlas,
// and the border vertices slide along them.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_H
#define CGAL_SPECTRAL_QUADRANGULATION_H

#include <CGAL/Spectral_quadrangulation/Default_visitor.h>
#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/constrained_eigenproblem.h>
#include <CGAL/Spectral_quadrangulation/direction_field.h>
#include <CGAL/Spectral_quadrangulation/direction_sizing.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/eigenfunction_selection.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/feature_lines.h>
#include <CGAL/Spectral_quadrangulation/parameterization.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/quad_extraction.h>
#include <CGAL/Spectral_quadrangulation/quad_soup_untangling.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>
#include <CGAL/Spectral_quadrangulation/internal/run_all.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <initializer_list>
#include <numeric>
#include <map>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <queue>
#include <string>
#include <type_traits>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// What a call did: sizes, the chosen eigenfunction, the layout, and seconds per stage.
struct Quadrangulation_report
{
  std::size_t input_vertices = 0, input_faces = 0;
  long input_euler = 0;
  std::size_t components = 1;                 ///< quadrangulated one by one
  std::size_t output_vertices = 0, output_faces = 0;
  int subdivision = 0;
  double target_patches = 0;                  ///< from the requested size
  double eigenvalue = 0;                      ///< of the chosen eigenfunction (FEM normalisation)
  double e_square = 0;                        ///< its mean E_square at the extrema
  std::size_t candidates = 0, candidate = 0;  ///< eigenfunctions tried; the one chosen (in its band)
  std::size_t valid_candidates = 0;           ///< found with a valid quasi-dual atlas (see Candidate_score::checked)
  std::size_t patches = 0, nodes = 0;         ///< of the layout (quads = saddles; extrema)
  std::size_t irregular_nodes = 0;            ///< nodes not met by 4 quads (2 on the border)
  std::size_t parameterization_folds = 0;     ///< faces left folded after the untangling
  std::size_t unlocated_samples = 0;          ///< grid points no triangle covered
  std::size_t collapsed_quads = 0;            ///< inverted quads removed by a diagonal collapse (collapse_inverted_quads)
  std::size_t fitted_points = 0;              ///< points moved to where quads and input were farthest apart (fit_quad_soup_to_input)
  std::size_t untangled_points = 0;           ///< point moves that untangled inverted quads (untangle_quad_soup)
  std::size_t rotated_edges = 0;              ///< quad edges turned in their hexagon where they left the surface (rotate_far_edges)
  std::size_t split_edges = 0;                ///< long edges far from the input split by a point of three quads (split_far_edges)
  std::size_t feature_edges = 0, feature_corners = 0; ///< of the feature lines used for alignment
  std::size_t feature_vertices_on_grid_lines = 0; ///< feature vertices the parameterization put on a grid line
  bool constrained = false;                   ///< the constrained eigenproblem was solved
  bool constrained_layout = false;            ///< and its field's layout was used (else the selection's)
  std::size_t iterations = 0;                 ///< of the constrained eigenproblem
  bool converged = false;
  double orientation_energy = 0, alignment_energy = 0, residual_energy = 0; ///< of the field used
  std::size_t direction_singularities = 0;    ///< of the automatic cross field
  bool primal_complex = false;                ///< the quads are the primal complex's cells (else the quasi-dual's)
  bool stripe_orientation = false;            ///< the constrained field was two stripe fields (use_stripe_orientation)
  bool direction_sizing = false;              ///< the sizes followed the direction field (use_direction_sizing)
  double direction_sizing_range = 1;          ///< then the largest over the smallest relative edge length
  /// With a user direction map: the mean angle in degrees (in [0, 45]) between the output's edges and the
  /// field modulo 90° (each edge against the field at the input vertex nearest its midpoint); 0 otherwise.
  double field_deviation = 0;
  std::size_t alternatives_tried = 0;         ///< next candidates taken through the chain (quads missed the surface)
  std::size_t thin_part_extrema = 0;          ///< extrema of valence 2 kept on thin parts the layout had cut off
  /// Times a component was cut into four at its edge midpoints (the same surface) because no
  /// candidate gave a valid layout at its own resolution (a few dozen vertices; holes of a few edges)
  std::size_t refinements = 0;
  double vertex_distance = 0;                 ///< largest distance between the input and the quads, either way (input vertices; quad halves' centroids and edge midpoints) / bounding-box diagonal
  double seconds_operators = 0, seconds_direction_field = 0, seconds_eigenfunctions = 0, seconds_selection = 0,
         seconds_constrained = 0, seconds_parameterization = 0, seconds_extraction = 0, seconds_total = 0;
};

namespace internal {
template <class T, class Tag, class Base>
std::true_type named_parameters_test(const CGAL::Named_function_parameters<T, Tag, Base>*);
std::false_type named_parameters_test(...);
template <class T>
struct is_named_parameters : decltype(named_parameters_test(static_cast<const T*>(nullptr))) {};

// An edge → bool map over the edges' indices (feature edges detected or copied here).
template <class EdgeIndexMap>
struct Edge_flags
{
  typedef typename boost::property_traits<EdgeIndexMap>::key_type key_type;
  typedef bool value_type;
  typedef bool reference;
  typedef boost::read_write_property_map_tag category;
  std::shared_ptr<std::vector<char>> flag;
  EdgeIndexMap index;
  friend bool get(const Edge_flags& m, const key_type& e) { return (*m.flag)[get(m.index, e)] != 0; }
  friend void put(const Edge_flags& m, const key_type& e, bool b) { (*m.flag)[get(m.index, e)] = b ? 1 : 0; }
};

inline double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}

typedef CGAL::Exact_predicates_inexact_constructions_kernel Canonical_kernel;
typedef CGAL::Surface_mesh<Canonical_kernel::Point_3> Canonical_mesh;

// The caller's mesh as every stage sees it: a Surface_mesh whose numbering depends only on the
// points and triangles (vertices along a Morton curve, faces by their vertex triples, each face
// from its smallest vertex), with the per-element maps copied beside it. The same triangles in a
// Surface_mesh, a Polyhedron_3 or an OpenMesh, numbered in any order, give the same output, and
// the stages are compiled once whatever the caller's types. Not copyable: the maps name `mesh`.
struct Canonical_input
{
  typedef Canonical_mesh::Vertex_index Vertex;
  typedef Canonical_mesh::Edge_index Edge;
  Canonical_mesh mesh;
  Canonical_mesh::Property_map<Vertex, double> sizing;                         // 1 unless given
  Canonical_mesh::Property_map<Vertex, Canonical_kernel::Vector_3> direction;  // read when has_direction
  Canonical_mesh::Property_map<Edge, bool> feature;                            // read when has_features
  bool has_direction = false, has_features = false;
  std::vector<double> direction_weight;   // per vertex; empty when not given
  std::vector<std::size_t> nodes;         // node constraints (vertex indices)

  Canonical_input()
  {
    sizing = mesh.add_property_map<Vertex, double>("v:sq_sizing", 1.).first;
    direction = mesh.add_property_map<Vertex, Canonical_kernel::Vector_3>("v:sq_direction", CGAL::NULL_VECTOR).first;
    feature = mesh.add_property_map<Edge, bool>("e:sq_feature", false).first;
  }
  Canonical_input(const Canonical_input&) = delete;
  Canonical_input& operator=(const Canonical_input&) = delete;

  // the face's vertex indices from its smallest one, in its order
  std::array<std::size_t, 3> triangle(Canonical_mesh::Face_index f) const
  {
    std::array<std::size_t, 3> t{};
    std::size_t k = 0;
    for(auto v : vertices_around_face(mesh.halfedge(f), mesh))
      if(k < 3) t[k++] = std::size_t(v);
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  }
  void add_triangle(const std::array<std::size_t, 3>& t, std::size_t index)
  {
    if(mesh.add_face(Vertex(Canonical_mesh::size_type(t[0])), Vertex(Canonical_mesh::size_type(t[1])),
                     Vertex(Canonical_mesh::size_type(t[2]))) == Canonical_mesh::null_face())
      throw_invalid_input("face " + std::to_string(index) + " cannot be joined to the others (non-manifold or misoriented)");
  }

  // marks the edge between vertices a and b, if there is one, as a feature
  void mark_feature(std::size_t a, std::size_t b)
  {
    const auto h = halfedge(Vertex(Canonical_mesh::size_type(a)), Vertex(Canonical_mesh::size_type(b)), mesh);
    if(h.second) feature[edge(h.first, mesh)] = true;
  }
};

// The rank of each point along a Morton (Z-order) curve over the bounding box, 21 bits an axis;
// ties by coordinates, then by index. It depends on the points only, and keeps neighbours close
// in memory (the fit and the solvers read the rings).
inline std::vector<std::size_t> morton_ranks(const std::vector<Canonical_kernel::Point_3>& points)
{
  const std::size_t n = points.size();
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  for(std::size_t i = 0; i < n; ++i)
    for(int k = 0; k < 3; ++k)
    {
      lo[k] = i == 0 ? points[i][k] : (std::min)(lo[k], points[i][k]);
      hi[k] = i == 0 ? points[i][k] : (std::max)(hi[k], points[i][k]);
    }
  const double extent = (std::max)({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], std::numeric_limits<double>::min()});
  std::vector<std::uint64_t> key(n, 0);
  for(std::size_t i = 0; i < n; ++i)
    for(int k = 0; k < 3; ++k)
    {
      const std::uint64_t c = std::uint64_t((std::min)(2097151., std::floor((points[i][k] - lo[k]) / extent * 2097152.)));
      for(int b = 0; b < 21; ++b) key[i] |= ((c >> b) & 1u) << (3 * b + k);
    }
  std::vector<std::size_t> order(n);
  for(std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if(key[a] != key[b]) return key[a] < key[b];
    for(int k = 0; k < 3; ++k)
      if(points[a][k] != points[b][k]) return points[a][k] < points[b][k];
    return a < b;
  });
  std::vector<std::size_t> rank(n);
  for(std::size_t r = 0; r < n; ++r) rank[order[r]] = r;
  return rank;
}

// A face of more than three vertices (canonical numbers, in its order) cut into triangles, for
// triangulate_faces: the fan from the corner whose worst triangle is the fullest (area over its
// longest edge squared, every triangle facing the face's Newell normal), corners tried from the
// lowest number on, so that the choice does not depend on the data structure (a quad: the
// better diagonal); without such a fan, ear clipping on the plane of that normal. A face that
// gives neither (a bow tie, whose normal vanishes) is refused by name.
inline void triangulate_polygon(std::vector<std::size_t> ring, const std::vector<Canonical_kernel::Point_3>& points,
                                std::size_t face, std::vector<std::array<std::size_t, 4>>& triangles)
{
  typedef Canonical_kernel::Vector_3 Vector;
  std::rotate(ring.begin(), std::min_element(ring.begin(), ring.end()), ring.end());
  const std::size_t k = ring.size();
  Vector normal(0, 0, 0);
  for(std::size_t i = 0; i < k; ++i)
    normal = normal + CGAL::cross_product(points[ring[i]] - CGAL::ORIGIN, points[ring[(i + 1) % k]] - CGAL::ORIGIN);
  const double length = std::sqrt(normal.squared_length());
  if(!(length > 0))
    throw_invalid_input("face " + std::to_string(face) + " (" + std::to_string(k) + " vertices) has no normal (a bow tie?)");
  const Vector n = normal / length;
  // the triangle of ring positions (a, b, c): area along n over its longest edge squared
  auto fullness = [&](std::size_t a, std::size_t b, std::size_t c) {
    const auto &pa = points[ring[a]], &pb = points[ring[b]], &pc = points[ring[c]];
    const double longest = (std::max)((pb - pa).squared_length(), (std::max)((pc - pb).squared_length(), (pa - pc).squared_length()));
    return 0.5 * (CGAL::cross_product(pb - pa, pc - pa) * n) / longest;
  };
  auto add = [&](std::size_t a, std::size_t b, std::size_t c) {
    std::array<std::size_t, 4> t{ring[a], ring[b], ring[c], face};
    std::rotate(t.begin(), std::min_element(t.begin(), t.begin() + 3), t.begin() + 3);
    triangles.push_back(t);
  };
  double best = -std::numeric_limits<double>::infinity();
  std::size_t start = 0;
  for(std::size_t s = 0; s < k; ++s)
  {
    double worst = std::numeric_limits<double>::infinity();
    for(std::size_t i = 1; i + 1 < k; ++i) worst = (std::min)(worst, fullness(s, (s + i) % k, (s + i + 1) % k));
    if(worst > best) { best = worst; start = s; }
  }
  if(best > degenerate_face_ratio)
  {
    for(std::size_t i = 1; i + 1 < k; ++i) add(start, (start + i) % k, (start + i + 1) % k);
    return;
  }
  // no fan: ear clipping on the plane of n (a polygon that is not star-shaped, CGAL's mpi.off),
  // each time the fullest ear with no other corner in it
  const Vector e1 = CGAL::cross_product(n, std::abs(n.x()) < 0.6 ? Vector(1, 0, 0) : Vector(0, 1, 0));
  const Vector e2 = CGAL::cross_product(n, e1);
  std::vector<std::array<double, 2>> xy;
  for(std::size_t v : ring) xy.push_back({(points[v] - CGAL::ORIGIN) * e1, (points[v] - CGAL::ORIGIN) * e2});
  auto left_of = [&](std::size_t a, std::size_t b, std::size_t c) {   // c on the left of a → b, or on it
    return (xy[b][0] - xy[a][0]) * (xy[c][1] - xy[a][1]) - (xy[b][1] - xy[a][1]) * (xy[c][0] - xy[a][0]) >= 0;
  };
  std::vector<std::size_t> left(k);
  std::iota(left.begin(), left.end(), std::size_t(0));
  std::vector<std::array<std::size_t, 3>> ears;
  while(left.size() > 3)
  {
    const std::size_t m = left.size();
    double fullest = degenerate_face_ratio;
    std::size_t chosen = m;
    for(std::size_t i = 0; i < m; ++i)
    {
      const std::size_t a = left[(i + m - 1) % m], b = left[i], c = left[(i + 1) % m];
      const double f = fullness(a, b, c);
      if(!(f > fullest)) continue;
      bool empty = true;
      for(std::size_t j : left)
        empty = empty && (j == a || j == b || j == c || !(left_of(a, b, j) && left_of(b, c, j) && left_of(c, a, j)));
      if(empty) { fullest = f; chosen = i; }
    }
    if(chosen == m) break;
    ears.push_back({left[(chosen + m - 1) % m], left[chosen], left[(chosen + 1) % m]});
    left.erase(left.begin() + std::ptrdiff_t(chosen));
  }
  if(left.size() != 3 || !(fullness(left[0], left[1], left[2]) > degenerate_face_ratio))
    throw_invalid_input("face " + std::to_string(face) + " (" + std::to_string(k) +
                        " vertices) cannot be cut into triangles of non-zero area facing its normal");
  ears.push_back({left[0], left[1], left[2]});
  for(const auto& t : ears) add(t[0], t[1], t[2]);
}

// The caller's mesh and maps into `in`, after the input checks (in the caller's numbering); with
// triangulate_faces(true), its faces of more than three vertices are cut into triangles here.
template <class TriangleMesh, class NamedParameters>
void make_canonical_input(const TriangleMesh& tm, const NamedParameters& np, Canonical_input& in)
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  using parameters::is_default_parameter;
  typedef Canonical_input::Vertex Vertex;
  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point), CGAL::get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  const Point_geometry<TriangleMesh, std::decay_t<decltype(vpm)>> geometry(tm, vpm);
  const bool triangulate = choose_parameter(get_parameter(np, internal_np::triangulate_faces), false);
  check_triangle_mesh(tm, vpm, vim, fim, geometry, triangulate);

  // the canonical numbering: vertices along a Morton curve of their points in the bounding box
  // (ties by coordinates, then by the caller's index), faces by their vertex triples
  const std::size_t n = num_vertices(tm);
  std::vector<Canonical_kernel::Point_3> points(n);
  for(auto v : vertices(tm))
  {
    const auto& p = get(vpm, v);
    points[get(vim, v)] = Canonical_kernel::Point_3(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  }
  const std::vector<std::size_t> rank = morton_ranks(points);
  auto index = [&](auto v) { return Vertex(Canonical_mesh::size_type(rank[get(vim, v)])); };
  std::vector<Canonical_kernel::Point_3> ordered(n);
  for(std::size_t i = 0; i < n; ++i) ordered[rank[i]] = points[i];
  in.mesh.reserve(Canonical_mesh::size_type(n), Canonical_mesh::size_type(num_edges(tm)), Canonical_mesh::size_type(num_faces(tm)));
  for(const auto& p : ordered) in.mesh.add_vertex(p);
  std::vector<std::array<std::size_t, 4>> triangles;   // three vertices, then the caller's face index
  triangles.reserve(num_faces(tm));
  std::vector<std::size_t> ring;
  for(auto f : faces(tm))
  {
    ring.clear();
    for(auto h : halfedges_around_face(halfedge(f, tm), tm)) ring.push_back(rank[get(vim, target(h, tm))]);
    if(ring.size() > 3)
    {
      triangulate_polygon(ring, ordered, get(fim, f), triangles);
      continue;
    }
    std::array<std::size_t, 4> t{ring[0], ring[1], ring[2], get(fim, f)};
    std::rotate(t.begin(), std::min_element(t.begin(), t.begin() + 3), t.begin() + 3);
    triangles.push_back(t);
  }
  std::sort(triangles.begin(), triangles.end());
  for(const auto& t : triangles) in.add_triangle({t[0], t[1], t[2]}, t[3]);

  if constexpr(!is_default_parameter<NamedParameters, internal_np::sizing_map_t>::value)
  {
    const auto sizing = get_parameter(np, internal_np::sizing_map);
    for(auto v : vertices(tm))
    {
      const double h = CGAL::to_double(get(sizing, v));
      if(!(std::isfinite(h) && h > 0))
        throw_invalid_input("sizing_map gives " + std::to_string(h) + " at vertex " + std::to_string(get(vim, v)) +
                            "; sizes must be finite and positive");
      in.sizing[index(v)] = h;
    }
  }
  if constexpr(!is_default_parameter<NamedParameters, internal_np::direction_map_t>::value)
  {
    const auto dmap = get_parameter(np, internal_np::direction_map);
    in.has_direction = true;
    for(auto v : vertices(tm))
    {
      const auto& d = get(dmap, v);
      in.direction[index(v)] = Canonical_kernel::Vector_3(CGAL::to_double(d.x()), CGAL::to_double(d.y()), CGAL::to_double(d.z()));
    }
  }
  if constexpr(!is_default_parameter<NamedParameters, internal_np::direction_weight_map_t>::value)
  {
    const auto wmap = get_parameter(np, internal_np::direction_weight_map);
    in.direction_weight.assign(n, 0.);
    for(auto v : vertices(tm))
    {
      const double w = CGAL::to_double(get(wmap, v));
      if(!(w >= 0) || !std::isfinite(w))
        throw_invalid_input("direction_weight_map gives " + std::to_string(w) + " at vertex " + std::to_string(get(vim, v)));
      in.direction_weight[rank[get(vim, v)]] = w;
    }
  }
  if constexpr(!is_default_parameter<NamedParameters, internal_np::edge_is_constrained_t>::value)
  {
    const auto ecm = get_parameter(np, internal_np::edge_is_constrained);
    in.has_features = true;
    for(auto e : edges(tm))
      if(get(ecm, e))
        in.feature[edge(halfedge(index(source(halfedge(e, tm), tm)), index(target(halfedge(e, tm), tm)), in.mesh).first, in.mesh)] = true;
  }
  if constexpr(!is_default_parameter<NamedParameters, internal_np::node_vertices_t>::value)
    for(auto v : get_parameter(np, internal_np::node_vertices)) in.nodes.push_back(rank[get(vim, v)]);
}

// The faces of component `c` of `in`, with their maps, into `out`, numbered canonically on
// their own (a component gives the same output as the same triangles alone).
inline void restrict_canonical_input(const Canonical_input& in, const std::vector<std::size_t>& component, std::size_t c,
                                     Canonical_input& out)
{
  typedef Canonical_input::Vertex Vertex;
  auto vertex = [](std::size_t i) { return Vertex(Canonical_mesh::size_type(i)); };
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> renumber(in.mesh.number_of_vertices(), none), kept;
  for(auto f : in.mesh.faces())
    if(component[std::size_t(f)] == c)
      for(std::size_t v : in.triangle(f)) renumber[v] = 0;
  std::vector<Canonical_kernel::Point_3> points;
  for(std::size_t v = 0; v < renumber.size(); ++v)
    if(renumber[v] != none)
    {
      kept.push_back(v);
      points.push_back(in.mesh.point(vertex(v)));
    }
  const std::vector<std::size_t> rank = morton_ranks(points);
  std::vector<std::size_t> old_of(kept.size());
  for(std::size_t i = 0; i < kept.size(); ++i)
  {
    renumber[kept[i]] = rank[i];
    old_of[rank[i]] = kept[i];
  }
  for(std::size_t v : old_of)
  {
    const Vertex w = out.mesh.add_vertex(in.mesh.point(vertex(v)));
    out.sizing[w] = in.sizing[vertex(v)];
    out.direction[w] = in.direction[vertex(v)];
    if(!in.direction_weight.empty()) out.direction_weight.push_back(in.direction_weight[v]);
  }
  std::vector<std::array<std::size_t, 4>> triangles;
  for(auto f : in.mesh.faces())
  {
    if(component[std::size_t(f)] != c) continue;
    std::array<std::size_t, 4> t{0, 0, 0, std::size_t(f)};
    const std::array<std::size_t, 3> old = in.triangle(f);
    for(int k = 0; k < 3; ++k) t[k] = renumber[old[k]];
    std::rotate(t.begin(), std::min_element(t.begin(), t.begin() + 3), t.begin() + 3);
    triangles.push_back(t);
  }
  std::sort(triangles.begin(), triangles.end());
  for(const auto& t : triangles) out.add_triangle({t[0], t[1], t[2]}, t[3]);
  out.has_direction = in.has_direction;
  out.has_features = in.has_features;
  for(auto e : in.mesh.edges())
  {
    if(!in.feature[e]) continue;
    const std::size_t a = renumber[std::size_t(in.mesh.source(in.mesh.halfedge(e)))];
    const std::size_t b = renumber[std::size_t(in.mesh.target(in.mesh.halfedge(e)))];
    if(a != none && b != none) out.mark_feature(a, b);
  }
  for(std::size_t v : in.nodes)
    if(renumber[v] != none) out.nodes.push_back(renumber[v]);
}

// `in` with every triangle cut into four at its edge midpoints (the same surface, four times the
// faces), renumbered along the Morton curve like any canonical input. Per-vertex values at a
// midpoint are the mean of the edge's ends; a feature edge gives two feature halves; nodes and
// face numbers (for messages) are the parents'.
inline void subdivide_canonical_input(const Canonical_input& in, Canonical_input& out)
{
  typedef Canonical_input::Vertex Vertex;
  auto vertex = [](std::size_t i) { return Vertex(Canonical_mesh::size_type(i)); };
  const std::size_t n = in.mesh.number_of_vertices();
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> midpoint;   // edge (a < b) → new vertex
  std::vector<Canonical_kernel::Point_3> points;
  std::vector<std::array<std::size_t, 2>> parents;   // of every new point (a == b: an old vertex)
  for(std::size_t v = 0; v < n; ++v)
  {
    points.push_back(in.mesh.point(vertex(v)));
    parents.push_back({v, v});
  }
  auto middle = [&](std::size_t a, std::size_t b) {
    const auto key = std::make_pair((std::min)(a, b), (std::max)(a, b));
    auto it = midpoint.find(key);
    if(it != midpoint.end()) return it->second;
    midpoint.emplace(key, points.size());
    points.push_back(CGAL::midpoint(in.mesh.point(vertex(key.first)), in.mesh.point(vertex(key.second))));
    parents.push_back({key.first, key.second});
    return points.size() - 1;
  };
  std::vector<std::array<std::size_t, 4>> triangles;   // before renumbering, with the parent face
  for(auto f : in.mesh.faces())
  {
    const std::array<std::size_t, 3> t = in.triangle(f);
    const std::size_t ab = middle(t[0], t[1]), bc = middle(t[1], t[2]), ca = middle(t[2], t[0]);
    for(const std::array<std::size_t, 3>& u : {std::array<std::size_t, 3>{t[0], ab, ca}, std::array<std::size_t, 3>{ab, t[1], bc},
                                               std::array<std::size_t, 3>{ca, bc, t[2]}, std::array<std::size_t, 3>{ab, bc, ca}})
      triangles.push_back({u[0], u[1], u[2], std::size_t(f)});
  }
  const std::vector<std::size_t> rank = morton_ranks(points);
  std::vector<std::size_t> old_of(points.size());
  for(std::size_t i = 0; i < points.size(); ++i) old_of[rank[i]] = i;
  for(std::size_t r = 0; r < points.size(); ++r)
  {
    const std::array<std::size_t, 2> p = parents[old_of[r]];
    const Vertex w = out.mesh.add_vertex(points[old_of[r]]);
    out.sizing[w] = 0.5 * (in.sizing[vertex(p[0])] + in.sizing[vertex(p[1])]);
    out.direction[w] = 0.5 * (in.direction[vertex(p[0])] + in.direction[vertex(p[1])]);
    if(!in.direction_weight.empty()) out.direction_weight.push_back(0.5 * (in.direction_weight[p[0]] + in.direction_weight[p[1]]));
  }
  for(auto& t : triangles)
  {
    for(int k = 0; k < 3; ++k) t[k] = rank[t[k]];
    std::rotate(t.begin(), std::min_element(t.begin(), t.begin() + 3), t.begin() + 3);
  }
  std::sort(triangles.begin(), triangles.end());
  for(const auto& t : triangles) out.add_triangle({t[0], t[1], t[2]}, t[3]);
  out.has_direction = in.has_direction;
  out.has_features = in.has_features;
  for(auto e : in.mesh.edges())
  {
    if(!in.feature[e]) continue;
    const std::size_t a = std::size_t(in.mesh.source(in.mesh.halfedge(e))), b = std::size_t(in.mesh.target(in.mesh.halfedge(e)));
    const std::size_t m = rank[midpoint.at(std::make_pair((std::min)(a, b), (std::max)(a, b)))];
    out.mark_feature(rank[a], m);
    out.mark_feature(rank[b], m);
  }
  for(std::size_t v : in.nodes) out.nodes.push_back(rank[v]);
}

// A component with fewer than `minimum` vertices is cut into four until it has as many (a
// 12-vertex icosahedron had no valid layout; its 42-vertex refinement has a cube): `in` itself,
// or the refinement, held by `holder`.
inline const Canonical_input& refined_enough(const Canonical_input& in, std::size_t minimum,
                                             std::vector<std::unique_ptr<Canonical_input>>& holder)
{
  const Canonical_input* current = &in;
  while(current->mesh.number_of_vertices() < minimum && current->mesh.number_of_faces() > 0)
  {
    holder.push_back(std::make_unique<Canonical_input>());
    subdivide_canonical_input(*current, *holder.back());
    current = holder.back().get();
  }
  return *current;
}

// The scalar parameters, read once from the caller's pack.
struct Run_options
{
  enum Size { default_faces, faces, patches, edge_length } size = default_faces;
  double size_value = 0;
  int subdivision = 3;
  bool automatic_subdivision = true;   // 3, raised when the mesh cannot resolve the patches asked
  std::size_t candidates = 8;
  double orientation_weight = 0, alignment_weight = 1;
  bool detect_features = false;
  double feature_angle = 0;
  bool primal = false;   // the primal complex's cells, from the quasi-dual grid of 2 × subdivision
  bool complex_given = false;   // use_quasi_dual_complex was given (else the primal one may be tried, see quadrangulate_along_field)
  bool per_chain = false;       // per-chain grid counts instead of d × d (chain_counts)
  // the orientation as two stripe fields (Constrained_eigenproblem_options::stripes) and the
  // sizing of the direction field (compute_direction_sizing): 1 on, 0 off, −1 when the user's
  // field has no singularity on the component
  int stripes = 0;
  int direction_sizing = 0;
  bool other_stripe_sum = false; // stripe_u − stripe_v first (see quadrangulate_along_field)
};

template <class NPin>
Run_options read_run_options(const NPin& np)
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  using parameters::is_default_parameter;
  Run_options o;
  constexpr int given = int(!is_default_parameter<NPin, internal_np::number_of_faces_t>::value) +
                        int(!is_default_parameter<NPin, internal_np::number_of_patches_t>::value) +
                        int(!is_default_parameter<NPin, internal_np::target_edge_length_t>::value);
  if(given > 1) throw_invalid_input("give at most one of number_of_faces, number_of_patches and target_edge_length");
  if constexpr(!is_default_parameter<NPin, internal_np::number_of_patches_t>::value)
  {
    o.size = Run_options::patches;
    o.size_value = double(get_parameter(np, internal_np::number_of_patches));
  }
  else if constexpr(!is_default_parameter<NPin, internal_np::target_edge_length_t>::value)
  {
    o.size = Run_options::edge_length;
    o.size_value = double(get_parameter(np, internal_np::target_edge_length));
  }
  else if constexpr(!is_default_parameter<NPin, internal_np::number_of_faces_t>::value)
  {
    o.size = Run_options::faces;
    o.size_value = double(get_parameter(np, internal_np::number_of_faces));
  }
  if(o.size != Run_options::default_faces && !(o.size_value > 0 && std::isfinite(o.size_value)))
    throw_invalid_input("the requested size must be positive and finite");
  o.subdivision = choose_parameter(get_parameter(np, internal_np::subdivision), 0);
  if(o.subdivision < 0) throw_invalid_input("the subdivision must be at least 1 (or 0: automatic), not " + std::to_string(o.subdivision));
  o.automatic_subdivision = o.subdivision == 0;
  if(o.automatic_subdivision) o.subdivision = 3;
  o.candidates = choose_parameter(get_parameter(np, internal_np::number_of_candidate_eigenfunctions), std::size_t(8));
  if(o.candidates < 2) throw_invalid_input("at least 2 candidate eigenfunctions are needed");

  // orientation is on by default only with a user direction map: with the automatic field it
  // halves the irregular nodes (knot1 188 → 61, rocker-arm 554 → 513) but the output does not
  // follow the field yet (torus.off: 19° mean deviation of the quad edges, Hausdorff on knot1
  // 2.0 → 6.1 %), so it is asked for explicitly
  constexpr bool user_direction = !is_default_parameter<NPin, internal_np::direction_map_t>::value;
  o.orientation_weight = choose_parameter(get_parameter(np, internal_np::orientation_weight), user_direction ? 0.5 : 0.);
  o.alignment_weight = choose_parameter(get_parameter(np, internal_np::alignment_weight), 1.0);
  if(!(o.orientation_weight >= 0) || !(o.alignment_weight >= 0) || !std::isfinite(o.orientation_weight) ||
     !std::isfinite(o.alignment_weight))
    throw_invalid_input("the orientation and alignment weights must be finite and non-negative");
  o.primal = !choose_parameter(get_parameter(np, internal_np::use_quasi_dual_complex), true);
  o.complex_given = !is_default_parameter<NPin, internal_np::use_quasi_dual_complex_t>::value;
  o.per_chain = choose_parameter(get_parameter(np, internal_np::per_chain_subdivision), false);
  // with a user direction map without singularities, its quads follow it through two stripe
  // fields, sized by the field's own flattening (torus.off, field at 20° to the parallels,
  // default size: 17.3° mean deviation with the paper's Hessian term and one size, 8.9° with
  // both). Not by default along a field with singularities: its cones make sizes 16 times apart
  // and waves that must break (elephant with the tangential part of a fixed vector: Hausdorff
  // 11 % → 21 %, bunny00 1.3 % → 22 %; stripes alone: fandisk 2.6 % → 3.1 %, 15.7° → 20.3°)
  constexpr bool user_sizing = !is_default_parameter<NPin, internal_np::sizing_map_t>::value;
  if constexpr(!is_default_parameter<NPin, internal_np::use_stripe_orientation_t>::value)
    o.stripes = bool(get_parameter(np, internal_np::use_stripe_orientation)) ? 1 : 0;
  else
    o.stripes = user_direction ? -1 : 0;
  if constexpr(!is_default_parameter<NPin, internal_np::use_direction_sizing_t>::value)
    o.direction_sizing = bool(get_parameter(np, internal_np::use_direction_sizing)) ? 1 : 0;
  else
    o.direction_sizing = user_direction && !user_sizing ? -1 : 0;
  if(o.direction_sizing > 0 && !user_direction) throw_invalid_input("use_direction_sizing(true) needs a direction_map");
  if constexpr(!is_default_parameter<NPin, internal_np::feature_angle_t>::value)
  {
    o.detect_features = true;
    o.feature_angle = double(get_parameter(np, internal_np::feature_angle));
    if(!std::isfinite(o.feature_angle) || o.feature_angle < 0 || o.feature_angle > 180)
      throw_invalid_input("the feature angle must be in [0, 180] degrees, not " + std::to_string(o.feature_angle));
  }
  if constexpr(!is_default_parameter<NPin, internal_np::edge_length_map_t>::value)
    throw_invalid_input("edge_length_map is not read by spectral_quadrangulate (the output lies on the points)");
  return o;
}

// The visitor behind one non-template interface (the stages are compiled once for any visitor).
struct Visitor_hooks
{
  std::function<void(Quadrangulation_stage)> started;
  std::function<void(Quadrangulation_stage, double)> finished;
  std::function<bool()> should_stop;
};

// The visitor itself, whether the pack held it or a std::reference_wrapper to it.
template <class V>
V& unwrap_visitor(V& v) { return v; }
template <class V>
V& unwrap_visitor(std::reference_wrapper<V>& v) { return v.get(); }

// nodes whose valence is not the regular one (4 inside, 2 on the border)
inline std::size_t irregular_nodes(const Quasi_dual_atlas& atlas)
{
  std::size_t n = 0;
  for(std::size_t i = 0; i < atlas.number_of_nodes(); ++i) n += atlas.node_valence(i) != (atlas.node(i).on_border ? 2 : 4);
  return n;
}

inline std::vector<double> vertex_distances(const Canonical_mesh& tm, const Quad_soup& soup)
{
  typedef Canonical_kernel::Point_3 P;
  if(soup.quads.empty()) return std::vector<double>(num_vertices(tm), std::numeric_limits<double>::infinity());
  std::vector<Canonical_kernel::Triangle_3> triangles;
  triangles.reserve(2 * soup.quads.size());
  auto at = [&](std::size_t i) { return P(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  for(const auto& q : soup.quads)
  {
    triangles.emplace_back(at(q[0]), at(q[1]), at(q[2]));
    triangles.emplace_back(at(q[0]), at(q[2]), at(q[3]));
  }
  const Closest_points<Canonical_kernel::Triangle_3> tree(triangles);
  std::vector<double> distance;
  distance.reserve(num_vertices(tm));
  for(auto v : vertices(tm)) distance.push_back(std::sqrt(CGAL::to_double(tree.squared_distance(tm.point(v)))));
  return distance;
}

// The largest of distance(k) over k < bound.size(), bound[k] ≥ distance(k): searched in
// decreasing bound, in blocks (in parallel with TBB), until no bound left is over the largest
// found. The same maximum as searching every k, from a few searches: most quads and vertices
// are much nearer than the farthest place.
template <class Distance>
double largest_within_bounds(const std::vector<double>& bound, const Distance& distance)
{
  std::vector<std::size_t> order(bound.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bound[a] > bound[b] || (bound[a] == bound[b] && a < b); });
  double far = 0;
  const std::size_t block = 256;
  std::vector<double> found(block);
  for(std::size_t s = 0; s < order.size() && bound[order[s]] > far; s += block)
  {
    const std::size_t n = (std::min)(block, order.size() - s);
    const double so_far = far;
    auto search = [&](std::size_t i) { found[i] = bound[order[s + i]] > so_far ? distance(order[s + i]) : 0.; };
    run_all(n, search);
    for(std::size_t i = 0; i < n; ++i) far = (std::max)(far, found[i]);
  }
  return far;
}

// An upper bound from a distance d computed in floating point: the skipped searches cannot be
// the farthest by a rounding, so the maximum is that of the full search to the last bit.
inline double padded_bound(double d) { return d * (1 + 1e-9) + std::numeric_limits<double>::min(); }

// The largest distance of a vertex of `tm` to the quads of `soup` (each cut along a diagonal);
// a vertex is no farther from them than from their nearest corner (a k-d tree search), so only
// the vertices that far are searched against the quads.
inline double largest_vertex_distance(const Canonical_mesh& tm, const Quad_soup& soup)
{
  typedef Canonical_kernel::Point_3 P;
  if(num_vertices(tm) == 0) return 0.;
  if(soup.quads.empty()) return std::numeric_limits<double>::infinity();
  auto at = [&](std::size_t i) { return P(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  std::vector<P> input, corners;
  for(auto v : vertices(tm)) input.push_back(tm.point(v));
  std::vector<char> used(soup.points.size(), 0);
  for(const auto& q : soup.quads)
    for(std::size_t v : q) used[v] = 1;
  for(std::size_t i = 0; i < soup.points.size(); ++i)
    if(used[i]) corners.push_back(at(i));
  typedef CGAL::Search_traits_3<Canonical_kernel> Traits;
  typedef CGAL::Orthogonal_k_neighbor_search<Traits> Search;
  Search::Tree corner_tree(corners.begin(), corners.end());
  corner_tree.build();
  std::vector<double> bound(input.size());
  auto nearest_corner = [&](std::size_t i) {
    const Search search(corner_tree, input[i], 1);
    bound[i] = padded_bound(std::sqrt(CGAL::to_double(search.begin()->second)));
  };
  run_all(input.size(), nearest_corner);
  std::vector<Canonical_kernel::Triangle_3> triangles;
  triangles.reserve(2 * soup.quads.size());
  for(const auto& q : soup.quads)
  {
    triangles.emplace_back(at(q[0]), at(q[1]), at(q[2]));
    triangles.emplace_back(at(q[0]), at(q[2]), at(q[3]));
  }
  const Closest_points<Canonical_kernel::Triangle_3> tree(triangles, false);
  return largest_within_bounds(bound, [&](std::size_t i) { return std::sqrt(CGAL::to_double(tree.squared_distance(input[i]))); });
}

// The input's triangles, copied out for a tree that every layout trial searches (a tree over the
// face graph reads every point through the mesh and tests boxes with filtered predicates: joint's
// 20k quads took 0.27 s), built once per component.
typedef Closest_points<Canonical_kernel::Triangle_3> Input_triangles;
inline std::vector<Canonical_kernel::Triangle_3> input_triangles(const Canonical_mesh& tm)
{
  std::vector<Canonical_kernel::Triangle_3> triangles;
  triangles.reserve(num_faces(tm));
  for(auto f : faces(tm))
  {
    const auto h = halfedge(f, tm);
    triangles.emplace_back(tm.point(source(h, tm)), tm.point(target(h, tm)), tm.point(target(next(h, tm), tm)));
  }
  return triangles;
}

// Points on the quads of a soup whose largest distance to the input (`tree`) is sought, each with
// an upper bound: a sample is no farther from the input than a corner of its quad plus that
// corner's distance, so only those whose bound passes the farthest so far are searched.
struct Soup_samples
{
  typedef Canonical_kernel::Point_3 P;
  const Input_triangles& tree;
  const Quad_soup& soup;
  std::vector<double> corner;   // each point's distance to the input
  std::vector<P> samples;
  std::vector<double> bound;

  Soup_samples(const Input_triangles& t, const Quad_soup& s) : tree(t), soup(s), corner(s.points.size(), 0.)
  {
    run_all(soup.points.size(), [&](std::size_t i) { corner[i] = std::sqrt(CGAL::to_double(tree.squared_distance(at(i)))); });
  }
  P at(std::size_t i) const { return P(soup.points[i][0], soup.points[i][1], soup.points[i][2]); }
  // x, on the quad with the corners `from`
  template <class Corners>
  void add(const P& x, const Corners& from)
  {
    double b = std::numeric_limits<double>::infinity();
    for(std::size_t c : from) b = (std::min)(b, std::sqrt(CGAL::to_double(CGAL::squared_distance(x, at(c)))) + corner[c]);
    samples.push_back(x);
    bound.push_back(padded_bound(b));
  }
  double largest() const
  {
    return largest_within_bounds(bound, [&](std::size_t k) { return std::sqrt(CGAL::to_double(tree.squared_distance(samples[k]))); });
  }
};

// The largest distance to the input (`tree`) of the quads of `soup`, from their halves' centroids and edge midpoints (a
// quad bridging a gap, or a long edge from a node of high valence cutting under a bulge, leaves
// every input vertex near it and is only seen from this side).
inline double largest_quad_distance(const Input_triangles& tree, const Quad_soup& soup)
{
  if(soup.quads.empty()) return 0.;
  Soup_samples S(tree, soup);
  auto at = [&](std::size_t i) { return S.at(i); };
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  edges.reserve(4 * soup.quads.size());
  for(const auto& q : soup.quads)
  {
    // points of the quad's surface as measured (cut along the diagonal 0–2): the centroid of four
    // corners off a plane is on neither half
    S.add(CGAL::centroid(at(q[0]), at(q[1]), at(q[2])), std::array<std::size_t, 3>{q[0], q[1], q[2]});
    S.add(CGAL::centroid(at(q[0]), at(q[2]), at(q[3])), std::array<std::size_t, 3>{q[0], q[2], q[3]});
    for(int a = 0; a < 4; ++a) edges.push_back(std::minmax(q[a], q[(a + 1) % 4]));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());   // an inner edge once, not twice
  for(const auto& [a, b] : edges) S.add(CGAL::midpoint(at(a), at(b)), std::array<std::size_t, 2>{a, b});
  return S.largest();
}

// Each quad of `soup` written from the corner that puts its diagonal 0–2 along the input: the
// one whose midpoint is nearer the input (a quad bent along a diagonal lies on the surface along
// that one), the first unless the second's is nearer by a thousandth of the quad's size. Why: the
// quads are flat only in the limit, and who reads them as triangles (a renderer, a Hausdorff
// measure, this package's own distances) cuts them along 0–2. Returns the quads turned.
inline std::size_t choose_quad_diagonals(const Input_triangles& tree, Quad_soup& soup)
{
  typedef Canonical_kernel::Point_3 P;
  auto at = [&](std::size_t i) { return P(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  std::vector<char> turn(soup.quads.size(), 0);
  run_all(soup.quads.size(), [&](std::size_t k) {
    const auto& q = soup.quads[k];
    const double d02 = std::sqrt(CGAL::to_double(tree.squared_distance(CGAL::midpoint(at(q[0]), at(q[2])))));
    const double d13 = std::sqrt(CGAL::to_double(tree.squared_distance(CGAL::midpoint(at(q[1]), at(q[3])))));
    const double size = std::sqrt(CGAL::to_double((std::max)(CGAL::squared_distance(at(q[0]), at(q[2])), CGAL::squared_distance(at(q[1]), at(q[3])))));
    turn[k] = d13 < d02 - 1e-3 * size;
  });
  std::size_t turned = 0;
  for(std::size_t k = 0; k < soup.quads.size(); ++k)
    if(turn[k])
    {
      auto& q = soup.quads[k];
      std::rotate(q.begin(), q.begin() + 1, q.end());
      ++turned;
    }
  return turned;
}

// As largest_quad_distance(), from a grid of points on each half of each quad (4 steps a side,
// the edges at their quarter points, and more on a half whose longest side is over the mean
// edge: a step a quarter of the mean), as a user's measure samples them: a long edge from a node
// of high valence may be nearest the input at its midpoint and farthest at a third of it (cow's
// muzzle: 0.86 % of the diagonal at the midpoint, 1.17 % off it).
inline double largest_dense_quad_distance(const Input_triangles& tree, const Quad_soup& soup)
{
  if(soup.quads.empty()) return 0.;
  Soup_samples S(tree, soup);
  auto at = [&](std::size_t i) { return S.at(i); };
  double mean = 0;
  for(const auto& q : soup.quads)
    for(int a = 0; a < 4; ++a) mean += std::sqrt(CGAL::to_double(CGAL::squared_distance(at(q[a]), at(q[(a + 1) % 4]))));
  mean /= double(4 * soup.quads.size());
  for(const auto& q : soup.quads)
    for(const std::array<std::size_t, 3> t : {std::array<std::size_t, 3>{q[0], q[1], q[2]}, std::array<std::size_t, 3>{q[0], q[2], q[3]}})
    {
      double longest = 0;
      for(int a = 0; a < 3; ++a) longest = (std::max)(longest, CGAL::to_double(CGAL::squared_distance(at(t[a]), at(t[(a + 1) % 3]))));
      const int m = mean > 0 ? (std::min)(64, (std::max)(4, int(std::ceil(4 * std::sqrt(longest) / mean)))) : 4;
      for(int i = 0; i <= m; ++i)
        for(int j = 0; i + j <= m; ++j)
        {
          if((i == 0 && j == 0) || i == m || j == m) continue;   // the corners: measured already
          const double b1 = double(i) / m, b2 = double(j) / m;
          S.add(CGAL::barycenter(at(t[0]), 1. - b1 - b2, at(t[1]), b1, at(t[2]), b2), t);
        }
    }
  double far = 0;
  for(double c : S.corner) far = (std::max)(far, c);
  return (std::max)(far, S.largest());
}

// The vertices within `radius` (along mesh edges) of a vertex farther than `far` from the quads:
// the parts of the surface the layout cut off, and a margin round them.
inline std::vector<char> near_cut_off_parts(const Canonical_mesh& tm, const std::vector<double>& distance, double far, double radius)
{
  typedef Canonical_mesh::Vertex_index Vertex;
  std::vector<double> reach(num_vertices(tm), std::numeric_limits<double>::infinity());
  typedef std::pair<double, std::size_t> Item;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for(std::size_t v = 0; v < distance.size(); ++v)
    if(distance[v] > far) { reach[v] = 0; queue.push({0., v}); }
  while(!queue.empty())
  {
    const auto [r, v] = queue.top();
    queue.pop();
    if(r > reach[v]) continue;
    const Vertex x(static_cast<Canonical_mesh::size_type>(v));
    for(auto h : halfedges_around_target(halfedge(x, tm), tm))
    {
      const std::size_t w = std::size_t(source(h, tm));
      const double rw = r + std::sqrt(CGAL::to_double(CGAL::squared_distance(tm.point(x), tm.point(source(h, tm)))));
      if(rw <= radius && rw < reach[w]) { reach[w] = rw; queue.push({rw, w}); }
    }
  }
  std::vector<char> keep(reach.size(), 0);
  for(std::size_t v = 0; v < reach.size(); ++v) keep[v] = reach[v] <= radius;
  return keep;
}

// The interior nodes of valence two of `atlas` whose extremum is marked in `keep` (the rule of
// Morse_smale_complex::remove_low_valence_extrema: a minimum's vertex, any vertex of a maximum's face).
inline std::size_t kept_valence_two_nodes(const Quasi_dual_atlas& atlas, const std::vector<char>& keep)
{
  auto marked = [&](std::size_t v) { return v < keep.size() && keep[v] != 0; };
  std::size_t n = 0;
  for(std::size_t i = 0; i < atlas.number_of_nodes(); ++i)
  {
    const auto& node = atlas.node(i);
    if(atlas.node_valence(i) != 2 || node.on_border) continue;
    bool kept = !node.maximum && marked(node.extremum);
    if(node.maximum)
      for(std::size_t v : atlas.complex().face_vertices[node.extremum]) kept = kept || marked(v);
    n += kept;
  }
  return n;
}

// The end of the chain for one layout: its grid relaxed on the input, with the two figures the
// pipeline compares layouts by (the largest distance between input and quads, either way; the
// inverted quads).
struct Layout_trial
{
  Quad_soup soup;
  double distance = 0;
  std::size_t inverted = 0;
  std::size_t folds = 0, feature_vertices_on_grid_lines = 0;
};

inline Layout_trial relaxed_layout(const Canonical_mesh& tm, const Input_triangles& input, const Quasi_dual_atlas& A,
                                   const Seamless_parameterization& S, const Layout_geometry& G,
                                   const std::vector<std::vector<std::size_t>>& grid_lines, bool per_chain = false)
{
  Layout_trial T;
  T.soup = extract_quad_soup(A, S, G);
  if(per_chain)   // the counts from the d × d grid's side lengths, then the grid again
  {
    const std::vector<std::array<int, 2>> counts = chain_counts(A, T.soup);
    T.soup = extract_quad_soup(A, S, G, &counts);
  }
  relax_quad_soup(T.soup, A.complex(), G, 3, 17, grid_lines);
  T.distance = (std::max)(largest_vertex_distance(tm, T.soup), largest_quad_distance(input, T.soup));
  T.inverted = inverted_quads(T.soup);
  T.folds = S.flipped_faces;
  T.feature_vertices_on_grid_lines = S.feature_vertices_on_grid_lines;
  return T;
}

template <class SolverParameters>
Layout_trial relaxed_layout(const Canonical_mesh& tm, const Input_triangles& input, const Quasi_dual_atlas& A, const Layout_geometry& G,
                            const std::vector<std::vector<std::size_t>>& grid_lines, const SolverParameters& snp, bool per_chain = false)
{
  return relaxed_layout(tm, input, A, compute_seamless_parameterization(A, G, grid_lines, true, snp), G, grid_lines, per_chain);
}

// A candidate's layout taken through the chain (no trial when its atlas is not valid).
struct Candidate_layout
{
  std::optional<Quasi_dual_atlas> atlas;
  std::optional<Layout_trial> trial;
};

// One connected component, its quads into `soup`; `share` of the requested number of faces or
// patches goes to it.
template <class SolverParameters>
Quadrangulation_report quadrangulate_component(const Canonical_input& in, const Run_options& o, const SolverParameters& snp,
                                               Visitor_hooks& visitor, double share, Quad_soup& out)
{
  typedef std::chrono::steady_clock Clock;
  const Canonical_mesh& tm = in.mesh;
  const auto start = Clock::now();
  Quadrangulation_report R;
  R.input_vertices = num_vertices(tm);
  R.input_faces = num_faces(tm);
  R.input_euler = static_cast<long>(num_vertices(tm)) - static_cast<long>(num_edges(tm)) + static_cast<long>(num_faces(tm));
  // the primal complex is read off the quasi-dual grid of twice the subdivision (primal_quad_soup)
  int d = o.primal ? 2 * o.subdivision : o.subdivision;
  const double w1 = o.orientation_weight, w2 = o.alignment_weight;
  R.subdivision = o.subdivision;
  R.primal_complex = o.primal;
  if(o.primal)
    for(auto h : halfedges(tm))
      if(is_border(h, tm))
        throw_invalid_input("the primal complex is implemented for closed surfaces only (this one has a border): "
                            "use the quasi-dual complex");

  // progress and cancellation: asked before and after every stage (never once the output is written)
  auto check_stop = [&](Quadrangulation_stage s, bool after) {
    if(visitor.should_stop())
      throw Quadrangulation_cancelled(std::string("cancelled by the visitor ") + (after ? "after " : "before ") + stage_name(s));
  };
  auto begin_stage = [&](Quadrangulation_stage s) { check_stop(s, false); visitor.started(s); };
  auto end_stage = [&](Quadrangulation_stage s, double seconds) { visitor.finished(s, seconds); check_stop(s, true); };

  begin_stage(Quadrangulation_stage::operators);
  auto t = Clock::now();
  // relative edge lengths: the user's (1 by default), or those the direction field asks for
  std::vector<double> h(num_vertices(tm));
  for(auto v : vertices(tm)) h[std::size_t(v)] = in.sizing[v];
  bool stripes = o.stripes > 0;
  if(in.has_direction && (o.direction_sizing != 0 || o.stripes < 0))
  {
    std::vector<double> field(h.size(), 1.);
    const Direction_sizing_report S = compute_direction_sizing(tm, in.direction, CGAL::make_property_map(field), snp);
    const bool regular = S.singular_faces == 0 && S.singular_vertices == 0;   // the field has no singularity here
    if(o.stripes < 0) stripes = regular;
    if(o.direction_sizing > 0 || (o.direction_sizing < 0 && regular))
    {
      for(std::size_t i = 0; i < h.size(); ++i) h[i] *= field[i];   // times a sizing_map given with it
      R.direction_sizing = true;
      R.direction_sizing_range = S.largest / S.smallest;
    }
  }
  // the orientation term's 1-ring Hessian rows only when the paper's orientation term is solved
  const auto sizing = parameters::combine(snp, parameters::sizing_map(CGAL::make_property_map(h)),
                                          parameters::fit_orientation_hessian(w1 > 0 && !stripes));
  Discrete_operators ops = in.has_direction
                             ? Spectral_quadrangulation::compute_discrete_operators(tm, parameters::combine(sizing, parameters::direction_map(in.direction)))
                             : Spectral_quadrangulation::compute_discrete_operators(tm, sizing);
  // a component too small for the band asked (the Lanczos basis needs 2k + 2 vertices) gets a
  // smaller band; below 2 candidates (fewer than 6 vertices) it has no layout
  const std::size_t vertices_here = static_cast<std::size_t>(num_vertices(tm));
  const std::size_t candidates = (std::min)(o.candidates, (vertices_here - (std::min)(vertices_here, std::size_t(2))) / 2);
  if(candidates < 2)
    throw_invalid_input("the mesh has " + std::to_string(num_vertices(tm)) +
                        " vertices: too few for a quad layout (at least 6 are needed)");
  double patches;
  // in quasi-dual quads of the subdivision asked; a primal cell is half of one (2 per quad)
  if(o.size == Run_options::patches) patches = share * o.size_value;
  else if(o.size == Run_options::edge_length) patches = patches_for_edge_length(ops.total_area, o.size_value, o.subdivision);
  else patches = patches_for_faces(o.size == Run_options::faces ? share * o.size_value : double(num_vertices(tm)), o.subdivision);
  if(o.primal) patches *= 0.5;
  if(!(patches > 0) || !std::isfinite(patches)) throw_invalid_input("the requested size must be positive and finite");
  // fewer than a cube's six patches has no quad layout of a closed surface; more than one per
  // eight vertices cannot be resolved by the mesh (a tenth capped the default d = 3 at 0.9 V faces),
  // and with a sizing map not where the sizes are smallest: there the patches are denser by
  // 1/h² over its mean, so the cap is scaled by mean(1/h²) / P90(1/h²) (the field aliases past
  // it and gathers in the coarse part: knot1 with ½ on one half had longer edges there)
  double resolution = 1.;
  {
    std::vector<double> density(num_vertices(tm));
    double weighted = 0, area = 0;
    for(std::size_t i = 0; i < density.size(); ++i)
    {
      density[i] = ops.D[Eigen::Index(i)] / ops.area[Eigen::Index(i)];
      weighted += ops.D[Eigen::Index(i)];
      area += ops.area[Eigen::Index(i)];
    }
    auto p90 = density.begin() + std::ptrdiff_t(0.9 * double(density.size() - 1));
    std::nth_element(density.begin(), p90, density.end());
    if(*p90 > 0 && area > 0) resolution = (std::min)(1., weighted / area / *p90);
    // and a margin past which the localisation jumps (10k sphere, ½ on one half: the edge
    // length ratio is 0.42 at 700 patches, 0.84 at 790)
    if(resolution < 0.99) resolution *= 0.8;
  }
  const double asked = (std::max)(patches, 6.);
  const double most = (std::max)(6., 0.125 * resolution * double(num_vertices(tm)));
  patches = (std::min)(asked, most);
  // past that cap, an automatic subdivision grows so that the quads keep the size asked (elephant:
  // 16000 faces asked gave 3222 at d = 3), up to 16 faces per input vertex
  if(asked > most && o.automatic_subdivision && o.size != Run_options::patches)
  {
    const int base = o.subdivision;
    const double faces = (std::min)(asked * double(base * base), 16. * double(num_vertices(tm)));
    const int grown = (std::max)(base, static_cast<int>(std::lround(std::sqrt(faces / most))));
    patches = (std::min)(most, faces / double(grown * grown));
    R.subdivision = grown;
    d = o.primal ? 2 * grown : grown;
  }
  R.target_patches = patches;

  // feature lines: the user's edges, else CGAL's detection when `feature_angle` is given
  const auto eim = edge_index_map_of(tm, snp);
  Edge_flags<std::decay_t<decltype(eim)>> flags{std::make_shared<std::vector<char>>(num_edges(tm), 0), eim};
  Feature_lines lines;
  if(in.has_features)
  {
    for(auto e : edges(tm)) put(flags, e, bool(in.feature[e]));
    lines = chain_feature_lines(tm, flags, snp);
  }
  else if(o.detect_features)
    lines = detect_feature_lines(tm, o.feature_angle, flags, snp);
  R.feature_edges = lines.number_of_edges;
  R.feature_corners = lines.corners.size();
  R.seconds_operators = seconds_between(t, Clock::now());
  end_stage(Quadrangulation_stage::operators, R.seconds_operators);

  // orientation: the user's direction map (already in the frames), else the automatic cross field
  Eigen::VectorXd orientation_weights;
  if(!in.has_direction && w1 > 0)
  {
    begin_stage(Quadrangulation_stage::direction_field);
    t = Clock::now();
    const Direction_field F = compute_direction_field(tm, parameters::combine(snp, parameters::edge_is_constrained_map(flags)));
    orient_frames(ops, F.angle);
    orientation_weights = F.anisotropy;
    R.direction_singularities = F.number_of_singularities;
    R.seconds_direction_field = seconds_between(t, Clock::now());
    end_stage(Quadrangulation_stage::direction_field, R.seconds_direction_field);
  }
  if(!in.direction_weight.empty())
    orientation_weights = Eigen::Map<const Eigen::VectorXd>(in.direction_weight.data(), Eigen::Index(in.direction_weight.size()));

  begin_stage(Quadrangulation_stage::eigenfunction_selection);
  Eigenfunction_selection selection = select_eigenfunction(tm, ops, patches, candidates, d, snp);
  R.candidates = selection.candidates.size();
  for(const Candidate_score& c : selection.candidates) R.valid_candidates += c.valid;
  R.seconds_eigenfunctions = selection.seconds_eigenfunctions;
  R.seconds_selection = selection.seconds_scoring;
  if(!selection.atlas)
    throw Quadrangulation_failure("no candidate eigenfunction gives a valid quasi-dual layout (" + std::to_string(R.candidates) +
                                  " tried)");
  R.e_square = selection.e_square;
  R.eigenvalue = selection.eigenvalue;
  end_stage(Quadrangulation_stage::eigenfunction_selection, R.seconds_eigenfunctions + R.seconds_selection);

  // the constrained eigenproblem from the selected eigenfunction; its layout is used when valid
  // and within ±15 % of the size (else the selection's, reported)
  std::optional<Quasi_dual_atlas> constrained_atlas;
  std::function<std::optional<Quasi_dual_atlas>(int)> constrained_layout_of;
  int constrained_fields = 0, next_constrained_field = 0;   // layouts of the constrained field(s) tried so far
  const bool align = w2 > 0 && lines.number_of_edges > 0;
  if(w1 > 0 || align || !in.nodes.empty())
  {
    begin_stage(Quadrangulation_stage::constrained_eigenproblem);
    t = Clock::now();
    Constrained_eigenproblem_options co;
    co.orientation_weight = w1;
    co.alignment_weight = align ? w2 : 0.;
    co.frame_rotation = o.primal ? 0. : 0.25 * CGAL_PI;   // quasi-dual quads follow the π/4-rotated field
    co.orientation_weights = orientation_weights;
    if(align) co.alignment = feature_alignment(tm, lines, snp);
    co.node_vertices = in.nodes;
    co.stripes = stripes;
    R.stripe_orientation = stripes && w1 > 0;
    const Constrained_eigenfunction C = solve_constrained_eigenproblem(ops, selection.eigenvalue, selection.f, co, snp);
    R.constrained = true;
    R.iterations = C.iterations;
    R.converged = C.converged;
    constrained_layout_of = [&, C](int k) -> std::optional<Quasi_dual_atlas> {
      // k = 0: the field; k = 1 (stripes only): the other sum of the two stripe fields, the
      // same waves half a period apart, whose complex is another one
      const bool swap = o.other_stripe_sum && C.stripe_u.size() > 0;
      const Eigen::VectorXd f = (k == 0) != swap ? C.f : Eigen::VectorXd(C.stripe_u - C.stripe_v);
      const Eigen::VectorXd g = amplitude_normalized(ops, Eigen::MatrixXd(f), selection.eigenvalue, snp).col(0);
      const Morse_smale_complex<Canonical_mesh> msc = simplified_complex(tm, g, static_cast<std::size_t>(std::lround(patches)), snp);
      Quasi_dual_atlas candidate(msc, d);
      if(candidate.is_valid() && std::abs(double(layout_patches(msc)) - patches) <= 0.15 * patches) return candidate;
      return std::nullopt;
    };
    constrained_fields = C.stripe_u.size() > 0 && (C.stripe_u - C.stripe_v).cwiseProduct(ops.D).dot(C.stripe_u - C.stripe_v) > 1e-16 ? 2 : 1;
    for(; next_constrained_field < constrained_fields && !constrained_atlas; ++next_constrained_field)
      constrained_atlas = constrained_layout_of(next_constrained_field);
    if(constrained_atlas)
    {
      R.constrained_layout = true;
      R.orientation_energy = C.orientation_energy;
      R.alignment_energy = C.alignment_energy;
      R.residual_energy = C.residual_energy;
    }
    R.seconds_constrained = seconds_between(t, Clock::now());
    end_stage(Quadrangulation_stage::constrained_eigenproblem, R.seconds_constrained);
  }

  t = Clock::now();
  R.candidate = selection.chosen;
  const Quasi_dual_atlas& atlas = constrained_atlas ? *constrained_atlas : *selection.atlas;
  R.patches = atlas.number_of_quads();
  R.nodes = atlas.number_of_nodes();
  R.irregular_nodes = irregular_nodes(atlas);
  R.seconds_selection += seconds_between(t, Clock::now());

  // parameterization, grid, relaxation
  begin_stage(Quadrangulation_stage::parameterization);
  const Layout_geometry G = make_layout_geometry(tm, snp);
  // features onto grid lines when the layout is aligned to them
  const std::vector<std::vector<std::size_t>> no_lines;
  const std::vector<std::vector<std::size_t>>& grid_lines = align ? lines.polylines : no_lines;
  const Seamless_parameterization S = compute_seamless_parameterization(atlas, G, grid_lines, true, snp);
  R.seconds_parameterization = S.seconds;
  end_stage(Quadrangulation_stage::parameterization, R.seconds_parameterization);
  begin_stage(Quadrangulation_stage::extraction);
  t = Clock::now();
  const Input_triangles input(input_triangles(tm));
  // per-chain counts: not with the primal complex (read off the 2d grid's diagonals) nor with
  // feature grid lines (held on the charts' integer lines)
  const bool per_chain = o.per_chain && !o.primal && grid_lines.empty();
  Layout_trial best = relaxed_layout(tm, input, atlas, S, G, grid_lines, per_chain);
  // quads that leave input vertices more than 2 % of the diagonal away (the end of a thin part
  // squeezed into a patch's corner: no node there) → the selection's next candidates through the
  // same chain, until one is within 1 %; the nearest without more inverted quads is kept
  // (elephant's eight candidates range 2.9–11 %)
  const Quasi_dual_atlas* used = &atlas;
  const Eigen::VectorXd* used_field = &selection.field;
  std::optional<Quasi_dual_atlas> alternative_atlas;
  auto adopt = [&](Layout_trial&& T, Quasi_dual_atlas&& A) {
    best = std::move(T);
    alternative_atlas = std::move(A);
    used = &*alternative_atlas;
    R.patches = used->number_of_quads();
    R.nodes = used->number_of_nodes();
    R.irregular_nodes = irregular_nodes(*used);
  };
  const CGAL::Bbox_3 box = Polygon_mesh_processing::bbox(tm);
  const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                                    CGAL::square(box.zmax() - box.zmin()));
  // a layout of the constrained field that leaves the surface (torus.off with the field turned by
  // 45°: a node of valence 15 whose quads span the hole, 6 % of the diagonal off) gives way to the
  // selection's, when that is less than half as far; the report says so (constrained_layout)
  bool follow_field = bool(constrained_atlas);
  // first the other stripe sum, kept when nearer and with no more inverted quads
  for(; follow_field && best.distance > 0.02 * diagonal && next_constrained_field < constrained_fields; ++next_constrained_field)
  {
    check_stop(Quadrangulation_stage::extraction, false);
    std::optional<Quasi_dual_atlas> A = constrained_layout_of(next_constrained_field);
    if(!A) continue;
    Layout_trial T = relaxed_layout(tm, input, *A, G, grid_lines, snp, per_chain);
    if(T.distance < best.distance && T.inverted <= best.inverted) adopt(std::move(T), std::move(*A));
  }
  if(follow_field && best.distance > 0.02 * diagonal)
  {
    check_stop(Quadrangulation_stage::extraction, false);
    Quasi_dual_atlas A = *selection.atlas;
    Layout_trial T = relaxed_layout(tm, input, A, G, grid_lines, snp, per_chain);
    if(T.distance < 0.5 * best.distance && T.inverted <= best.inverted)
    {
      adopt(std::move(T), std::move(A));
      follow_field = false;
      R.constrained_layout = false;
    }
  }
  // the next candidates are also tried, three at most, when over one quad in 200 stays inverted
  // (mech-holes-shark: 40 of 5247, at a node of valence 7 on a hole's rim where the
  // parameterization folds); one is then taken with fewer inverted quads if no farther, or at
  // most 5 % farther (one in 500 and all seven candidates, with up to 1 % allowed: beetle
  // 83 → 51, but 4 times as long, and 83 → 67 with three at 0.8 % instead of 0.3 %)
  auto many_inverted = [&](const Layout_trial& T) { return T.inverted > T.soup.quads.size() / 200; };
  // the candidates' layouts do not depend on one another: with more than one thread the next two
  // go through the chain at once (the second perhaps in vain) and are then read in band order as
  // before, so the output is the same whatever the thread count (joint, 7 tried: 18.8 s → 13.8 s
  // with the faster distances); their parameterizations run one after the other (CHOLMOD's
  // OpenMP threads crashed when two factorizations ran at once from TBB's)
  auto trials_of = [&](std::vector<Candidate_layout>& L) {
    std::vector<std::optional<Seamless_parameterization>> S(L.size());
    for(std::size_t k = 0; k < L.size(); ++k)
      if(L[k].atlas->is_valid()) S[k] = compute_seamless_parameterization(*L[k].atlas, G, grid_lines, true, snp);
    run_all(L.size(), [&](std::size_t k) {
      if(S[k]) L[k].trial = relaxed_layout(tm, input, *L[k].atlas, *S[k], G, grid_lines, per_chain);
    });
  };
  std::vector<std::optional<Candidate_layout>> ahead(selection.alternatives.size());
  auto candidate_layout = [&](std::size_t i) -> Candidate_layout& {
    if(!ahead[i])
    {
      const std::size_t n = (std::min)(ahead.size() - i, std::size_t(parallel_trials() ? 2 : 1));
      std::vector<Candidate_layout> L(n);
      run_all(n, [&](std::size_t k) {
        L[k].atlas.emplace(simplified_complex(tm, selection.alternatives[i + k].field, static_cast<std::size_t>(std::lround(patches)), snp), d);
      });
      trials_of(L);
      for(std::size_t k = 0; k < n; ++k)
        if(!ahead[i + k]) ahead[i + k] = std::move(L[k]);
    }
    return *ahead[i];
  };
  for(std::size_t i = 0; i < selection.alternatives.size(); ++i)
  {
    const auto& alternative = selection.alternatives[i];
    const bool far = best.distance > (R.alternatives_tried == 0 ? 0.02 : 0.01) * diagonal;
    if(follow_field || !(far || (many_inverted(best) && R.alternatives_tried < 3))) break;
    check_stop(Quadrangulation_stage::extraction, false);
    Candidate_layout& C = candidate_layout(i);
    if(!C.atlas->is_valid()) continue;   // not checked by the selection, and not valid: not tried
    ++R.alternatives_tried;
    if(!C.trial) continue;
    Quasi_dual_atlas& A = *C.atlas;
    Layout_trial& T = *C.trial;
    // no worse in either figure and better in one; or fewer inverted quads and at most 5 %
    // farther (mech-holes-shark: 18 inverted at 1.16 % against 27 at 1.13 %)
    const bool better = (T.distance <= best.distance && T.inverted <= best.inverted &&
                         (T.distance < best.distance || T.inverted < best.inverted)) ||
                        (T.inverted < best.inverted && T.distance <= 1.05 * best.distance);
    if(!better) continue;
    adopt(std::move(T), std::move(A));
    used_field = &alternative.field;
    R.candidate = alternative.chosen;
    R.eigenvalue = alternative.eigenvalue;
    R.e_square = alternative.e_square;
  }
  ahead.clear();   // a layout computed ahead and not read: not kept through the thin-part passes
  // still a part cut off (cow's legs, no candidate keeps them): on a thin tube every extremum
  // meets two saddles, and the removal of such extrema left the tube inside one patch; those
  // within a patch side of the input vertices still over 0.5 % of the diagonal away are kept,
  // and the layout goes through the chain once more
  // (twice at most: the marks grow from what the last pass still cut off)
  std::vector<char> keep;
  for(int pass = 0; pass < 2 && !follow_field && best.distance > 0.02 * diagonal; ++pass)
  {
    check_stop(Quadrangulation_stage::extraction, false);
    const std::vector<char> more =
      near_cut_off_parts(tm, vertex_distances(tm, best.soup), 0.005 * diagonal, std::sqrt(ops.total_area / patches));
    keep.resize(more.size(), 0);
    for(std::size_t v = 0; v < more.size(); ++v) keep[v] = keep[v] || more[v];
    // the marked extrema kept from the removal of valence two, and also from the persistence
    // order (on a thin tube the pairs are low: cow's tail kept 3 of its 26 critical points);
    // the nearer of the two is kept (elephant is better without the second, cow with it)
    bool improved = false;
    const double before = best.distance;
    const std::size_t inverted_before = best.inverted;
    std::vector<Candidate_layout> L(2);   // both at once (in parallel with TBB), then in order
    run_all(2, [&](std::size_t k) {
      L[k].atlas.emplace(simplified_complex(tm, *used_field, static_cast<std::size_t>(std::lround(patches)), snp, keep, k == 1), d);
    });
    trials_of(L);
    for(Candidate_layout& C : L)
    {
      if(!C.trial) continue;
      Quasi_dual_atlas& A = *C.atlas;
      Layout_trial& T = *C.trial;
      // a thin part back is worth an inverted quad per thousand, and any number of them under
      // one in 200 (what sends the layout to the next candidates): cow 8.9 % → 2.35 % with 3 → 11
      // (it hinged on the last bits: with OpenBLAS's rounding instead of netlib's it took the
      // layout 3.8 times as far, 9 inverted quads being over the one-per-thousand budget)
      const std::size_t budget = (std::max)(inverted_before + 1 + T.soup.quads.size() / 1000, T.soup.quads.size() / 200);
      if(!(T.distance < 0.75 * before) || !(T.distance < best.distance) || T.inverted > budget)
        continue;
      adopt(std::move(T), std::move(A));
      R.thin_part_extrema = kept_valence_two_nodes(*used, keep);
      improved = true;
    }
    if(!improved) break;
  }
  R.parameterization_folds = best.folds;
  R.feature_vertices_on_grid_lines = best.feature_vertices_on_grid_lines;
  R.vertex_distance = diagonal > 0 ? best.distance / diagonal : 0.;
  out = std::move(best.soup);
  if(o.primal)
  {
    R.patches = out.side_points.size();   // a primal cell per quasi-dual side
    R.nodes += used->number_of_quads();   // the saddles are nodes too (of valence 4)
    out = primal_quad_soup(out);
  }
  // inverted quads the relaxation left: collapsed, then the points of the poor quads relaxed
  // again, kept if fewer quads are inverted and about as near the input (collapse_and_relax; a
  // second round when that helped, a collapse letting the next quad's corners move; default call: mech-holes-shark 41 → 18
  // inverted, beetle 83 → 49, bunny00 16 → 4, cow 6 → 1; relaxing the whole soup again instead
  // was no better and twice as slow)
  double distance_now = best.distance;
  R.collapsed_quads = collapse_and_relax(out, used->complex(), G, grid_lines, distance_now, [&](const Quad_soup& soup) {
    return (std::max)(largest_vertex_distance(tm, soup), largest_quad_distance(input, soup));
  });
  // then the points drawn to where the quads and the input are farthest apart (a tip, a crease or
  // a pocket the grid cut off or bridged), kept when nearer the input and no more quads inverted
  {
    Quad_soup fitted = out;
    const std::size_t moved = fit_quad_soup_to_input(fitted, used->complex(), G, grid_lines);
    if(moved > 0)
    {
      const double d = (std::max)(largest_vertex_distance(tm, fitted), largest_quad_distance(input, fitted));
      if(d < distance_now && inverted_quads(fitted) <= inverted_quads(out))
      {
        out = std::move(fitted);
        distance_now = d;
        R.fitted_points = moved;
      }
    }
  }
  // still over 0.9 % of the diagonal off (as measured here; CGAL's approximate Hausdorff distance
  // of the output is up to 1.4 times that): the edges farther than 0.6 of that (a fan from a node
  // of high valence cutting under a pocket) turned to another diagonal of their hexagon, the
  // points around relaxed and drawn to the input again; kept when nearer the input with no more
  // quads inverted, up to six rounds while that helps (rotate_and_relax; elephant 1.68 → 0.96 %,
  // 194 → 220 irregular vertices). Not on nearer meshes: rocker-arm went 0.72 → 0.43 % with 14
  // more irregular vertices, and bunny00 (0.86 % here) 0.88 → 0.63 % but its extraction took
  // 2.4 times as long, each round fitting the whole soup again
  if(distance_now > 0.009 * diagonal)
    R.rotated_edges = rotate_and_relax(out, used->complex(), G, grid_lines, distance_now, [&](const Quad_soup& soup) {
      return (std::max)(largest_vertex_distance(tm, soup), largest_quad_distance(input, soup));
    });
  // then measured as a user would (quarter points of the edges and a grid on each half, the
  // quads read along their nearer diagonals): still over 0.95 % off, the edges farther than
  // 0.8 % (and 0.6 of the distance) split by a point of three quads, until under 0.95 %
  // (split_and_relax; cow: the long edges of a node of valence 8 at the muzzle, 1.17 % off
  // between their midpoints and ends, which the distance above does not sample: 2 splits,
  // 0.69 %, 274 → 278 irregular vertices; rotating them instead inverted two quads)
  {
    auto dense_distance = [&](const Quad_soup& soup) {
      Quad_soup turned = soup;
      choose_quad_diagonals(input, turned);
      return (std::max)(largest_vertex_distance(tm, turned), largest_dense_quad_distance(input, turned));
    };
    double dense = dense_distance(out);
    if(dense > 0.0095 * diagonal)
    {
      const std::size_t n = split_and_relax(out, used->complex(), G, grid_lines, dense, dense_distance, 0.008 * diagonal, 0.0095 * diagonal);
      if(n > 0)
      {
        R.split_edges += n;
        distance_now = (std::max)(largest_vertex_distance(tm, out), largest_quad_distance(input, out));
      }
    }
  }
  // last, the quads still inverted untangled by moving the points around them together, kept
  // when fewer are inverted and the distance grows by a fifth at most (default call: gargoyle 3
  // → 0, beetle 24 → 5, face.off 8 → 3, mech-holes-shark 8 → 7, rocker-arm 1 → 0, flatmesh 1 → 0
  // and 1.14 → 0.32 %)
  if(internal::inverted_quads(out) > 0)
  {
    Quad_soup untangled = out;
    const std::size_t moved = untangle_quad_soup(untangled, used->complex(), G, grid_lines);
    if(moved > 0 && internal::inverted_quads(untangled) < internal::inverted_quads(out))
    {
      const double d = (std::max)(largest_vertex_distance(tm, untangled), largest_quad_distance(input, untangled));
      if(d <= 1.2 * distance_now)
      {
        out = std::move(untangled);
        distance_now = d;
        R.untangled_points = moved;
      }
    }
  }
  // the quads still inverted, last, collapsed and relaxed again (collapse_and_relax: each round
  // kept when fewer quads are inverted and the distance grows by a fifth at most): first the
  // inverted ears (a quad with three sides on the border goes with its two corners of one quad;
  // mech-holes-shark: a sliver along a hole's sawtooth rim, its four corners on the rim, that the
  // fit turned over), then up to two rounds of collapses whatever the quads they leave, which the
  // relaxation opens (mech-holes-shark 2 → 0 at its holes' rims, beetle 1 → 0: a quad with a
  // corner of 180° at a border point of one quad, whose collapse onto that point folds a
  // neighbour at first, and a sliver turned over; taken earlier in the pipeline, such collapses
  // cost gargoyle an inverted quad that the untangling had opened)
  for(const Collapses which : {Collapses::ears, Collapses::any})
    if(internal::inverted_quads(out) > 0)
      R.collapsed_quads += collapse_and_relax(out, used->complex(), G, grid_lines, distance_now, [&](const Quad_soup& soup) {
        return (std::max)(largest_vertex_distance(tm, soup), largest_quad_distance(input, soup));
      }, which == Collapses::ears ? 1 : 2, which);
  // each quad read along its diagonal nearer the input (every mesh: elephant 0.853 → 0.807 %,
  // beetle 0.218 → 0.182 %, face.off 0.197 → 0.172 %, nothing else changed)
  {
    choose_quad_diagonals(input, out);
    distance_now = (std::max)(largest_vertex_distance(tm, out), largest_quad_distance(input, out));
  }
  R.vertex_distance = diagonal > 0 ? distance_now / diagonal : 0.;
  R.unlocated_samples = out.unlocated_samples;
  R.output_vertices = out.points.size();
  R.output_faces = out.quads.size();
  R.seconds_extraction = seconds_between(t, Clock::now());
  visitor.finished(Quadrangulation_stage::extraction, R.seconds_extraction);
  R.seconds_total = seconds_between(start, Clock::now());
  return R;
}

// The seconds of P's stages added to R's (not the total, which the caller measures or adds).
inline void add_stage_seconds(Quadrangulation_report& R, const Quadrangulation_report& P)
{
  R.seconds_operators += P.seconds_operators;
  R.seconds_direction_field += P.seconds_direction_field;
  R.seconds_eigenfunctions += P.seconds_eigenfunctions;
  R.seconds_selection += P.seconds_selection;
  R.seconds_constrained += P.seconds_constrained;
  R.seconds_parameterization += P.seconds_parameterization;
  R.seconds_extraction += P.seconds_extraction;
}

// Adds the counts and seconds of a component's report `P` to `R`.
inline void add_component_report(Quadrangulation_report& R, const Quadrangulation_report& P, bool largest)
{
  if(largest)   // the chosen eigenfunction, layout and subdivision of the largest part
  {
    R.subdivision = P.subdivision;
    R.eigenvalue = P.eigenvalue;
    R.e_square = P.e_square;
    R.candidate = P.candidate;
    R.constrained = P.constrained;
    R.constrained_layout = P.constrained_layout;
    R.iterations = P.iterations;
    R.converged = P.converged;
    R.primal_complex = P.primal_complex;
    R.stripe_orientation = P.stripe_orientation;
    R.direction_sizing = P.direction_sizing;
    R.direction_sizing_range = P.direction_sizing_range;
  }
  // weighted by the faces, divided by their total at the end (quadrangulate_components)
  R.field_deviation += P.field_deviation * double(P.output_faces);
  R.target_patches += P.target_patches;
  R.candidates += P.candidates;
  R.valid_candidates += P.valid_candidates;
  R.patches += P.patches;
  R.nodes += P.nodes;
  R.irregular_nodes += P.irregular_nodes;
  R.parameterization_folds += P.parameterization_folds;
  R.unlocated_samples += P.unlocated_samples;
  R.collapsed_quads += P.collapsed_quads;
  R.fitted_points += P.fitted_points;
  R.untangled_points += P.untangled_points;
  R.rotated_edges += P.rotated_edges;
  R.split_edges += P.split_edges;
  R.refinements += P.refinements;
  R.feature_edges += P.feature_edges;
  R.feature_vertices_on_grid_lines += P.feature_vertices_on_grid_lines;
  R.feature_corners += P.feature_corners;
  R.alternatives_tried += P.alternatives_tried;
  R.thin_part_extrema += P.thin_part_extrema;
  R.vertex_distance = (std::max)(R.vertex_distance, P.vertex_distance);
  R.direction_singularities += P.direction_singularities;
  R.orientation_energy += P.orientation_energy;
  R.alignment_energy += P.alignment_energy;
  R.residual_energy += P.residual_energy;
  add_stage_seconds(R, P);
}

// The mean angle in degrees (in [0, 45]) between the quads' edges (each once) and the user's
// direction field modulo 90°: an edge against the field at the input vertex nearest its midpoint,
// both projected into the plane of the input triangle nearest it.
inline double field_deviation(const Canonical_input& in, const Input_triangles& tree, const Quad_soup& soup)
{
  typedef Canonical_kernel::Point_3 Point;
  typedef Canonical_kernel::Vector_3 Vector;
  const Canonical_mesh& tm = in.mesh;
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  edges.reserve(4 * soup.quads.size());
  for(const std::array<std::size_t, 4>& q : soup.quads)
    for(int k = 0; k < 4; ++k) edges.emplace_back((std::min)(q[k], q[(k + 1) % 4]), (std::max)(q[k], q[(k + 1) % 4]));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  auto point = [&](std::size_t i) { return Point(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  const std::vector<Canonical_mesh::Face_index> face_at(faces(tm).begin(), faces(tm).end());   // the tree's order
  double sum = 0;
  std::size_t counted = 0;
  for(const auto& e : edges)
  {
    const Point a = point(e.first), b = point(e.second), m = CGAL::midpoint(a, b);
    const auto hit = tree.closest_point_and_index(m);
    const auto f = face_at[hit.second];
    Canonical_mesh::Vertex_index nearest;
    double best = std::numeric_limits<double>::infinity();
    for(auto v : vertices_around_face(halfedge(f, tm), tm))
      if(CGAL::squared_distance(tm.point(v), m) < best)
      {
        best = CGAL::squared_distance(tm.point(v), m);
        nearest = v;
      }
    Vector n = Polygon_mesh_processing::compute_face_normal(f, tm);
    Vector d = in.direction[nearest], t = b - a;
    d = d - (d * n) * n;
    t = t - (t * n) * n;
    if(!(d.squared_length() > 0) || !(t.squared_length() > 0)) continue;
    const double angle = std::atan2(CGAL::cross_product(d, t) * n, d * t);   // in (−π, π]
    const double quarter = 0.5 * CGAL_PI;
    const double r = std::fmod(std::fmod(angle, quarter) + quarter, quarter);   // in [0, π/2)
    sum += (std::min)(r, quarter - r);
    ++counted;
  }
  return counted == 0 ? 0. : sum / double(counted) * 180. / CGAL_PI;
}

// One component along the user's direction field. The quasi-dual complex's quads follow the
// π/4-rotated field (Huang et al. 2008 §3.4), the primal complex's the field itself, and which one
// a surface's eigenfunctions can bend to the field depends on both: on a torus of revolution with
// the field at 45° to the parallels (torus.off, paper Figure 5c) and the paper's Hessian term, the
// quasi-dual frame is the parallels', where a function of the meridian angle alone has no mixed
// derivative, and the constrained field degenerates into rings (22.8° mean deviation), while the
// primal complex of the product eigenfunctions cos(mφ) g(θ) runs at 45° by itself (8.8°). With
// stripe fields, the two sums f_u ± f_v give two complexes, and which one follows the field
// better is a matter of where the waves' defects fall. So, with a user direction map, the
// result is kept when its edges are within 10° of the field on average, and otherwise the
// variants are computed in turn until one is: the primal complex (closed components, no
// use_quasi_dual_complex given), then with stripes the other sum with each complex; a variant is
// kept when nearer the field, with no more inverted quads and no more than twice as far from the
// surface (or within 1 % of its diagonal); a variant that fails is passed over.
template <class SolverParameters>
Quadrangulation_report quadrangulate_along_field(const Canonical_input& in, const Run_options& o, const SolverParameters& snp,
                                                 Visitor_hooks& visitor, double share, Quad_soup& out)
{
  Quadrangulation_report R = quadrangulate_component(in, o, snp, visitor, share, out);
  if(!in.has_direction || !(o.orientation_weight > 0)) return R;
  const Input_triangles tree(input_triangles(in.mesh));
  R.field_deviation = field_deviation(in, tree, out);
  const bool primal_too = !o.complex_given && !o.primal && CGAL::is_closed(in.mesh);
  Run_options primal = o, other_sum = o;
  primal.primal = true;
  other_sum.other_stripe_sum = true;
  std::vector<Run_options> variants;
  if(primal_too) variants.push_back(primal);
  if(R.stripe_orientation)
  {
    variants.push_back(other_sum);
    if(primal_too)
    {
      primal.other_stripe_sum = true;
      variants.push_back(primal);
    }
  }
  for(const Run_options& v : variants)
  {
    if(R.field_deviation <= 10.) break;
    Quad_soup other;
    Quadrangulation_report P;
    try
    {
      P = quadrangulate_component(in, v, snp, visitor, share, other);
    }
    catch(const Quadrangulation_failure&) { continue; }
    catch(const Invalid_input&) { continue; }   // what the first run accepted, the primal one may not
    P.field_deviation = field_deviation(in, tree, other);
    // nearer the field, without more inverted quads and not much farther from the surface
    const bool better = P.field_deviation < R.field_deviation && inverted_quads(other) <= inverted_quads(out) &&
                        P.vertex_distance <= (std::max)(2. * R.vertex_distance, 0.01);
    // the seconds are those of all runs
    if(better)
    {
      add_stage_seconds(P, R);
      P.seconds_total += R.seconds_total;
      R = P;
      out = std::move(other);
    }
    else
    {
      add_stage_seconds(R, P);
      R.seconds_total += P.seconds_total;
    }
  }
  return R;
}

// quadrangulate_along_field on `part` (refined first when it has fewer than `minimum` vertices);
// when that fails (no candidate with a valid layout: a component of a few dozen vertices has no
// saddle left after the simplification, one with many holes of six edges has border saddles
// that cannot be placed), again on the component cut into four, twice at most, for the size
// asked of the component itself (the default, faces ≈ vertices, counts its own vertices).
// CGAL's cross and u (40 and 86 vertices) and elephant-with-holes (106 holes) failed before.
template <class SolverParameters>
Quadrangulation_report quadrangulate_refining(const Canonical_input& part, std::size_t minimum, const Run_options& o,
                                              const SolverParameters& snp, Visitor_hooks& visitor, double share,
                                              Quad_soup& out, std::vector<std::unique_ptr<Canonical_input>>& holder)
{
  const Canonical_input* current = &refined_enough(part, minimum, holder);
  Run_options asked = o;
  if(o.size == Run_options::default_faces && share > 0)
  {
    asked.size = Run_options::faces;
    asked.size_value = double(num_vertices(current->mesh)) / share;
  }
  for(std::size_t round = 0;; ++round)
  {
    try
    {
      out = Quad_soup();
      Quadrangulation_report R = quadrangulate_along_field(*current, round == 0 ? o : asked, snp, visitor, share, out);
      R.refinements += round;
      return R;
    }
    catch(const Quadrangulation_failure&)
    {
      if(round == 2) throw;
    }
    holder.push_back(std::make_unique<Canonical_input>());
    subdivide_canonical_input(*current, *holder.back());
    current = holder.back().get();
  }
}

// Every component of `in`, one by one (the requested size shared by area), into one soup.
template <class SolverParameters>
Quadrangulation_report quadrangulate_components(const Canonical_input& in, const Run_options& o, const SolverParameters& snp,
                                                Visitor_hooks& visitor, Quad_soup& soup)
{
  typedef std::chrono::steady_clock Clock;
  const auto start = Clock::now();
  std::vector<std::size_t> component(in.mesh.number_of_faces(), 0);
  const std::size_t count =
    in.mesh.is_empty() ? 1
                       : Polygon_mesh_processing::connected_components(
                           in.mesh, CGAL::make_property_map(component),
                           CGAL::parameters::face_index_map(get(boost::face_index, in.mesh)));
  // a component this small is refined first (its smallest layout needs the resolution)
  const std::size_t minimum_vertices = 40;
  std::vector<std::unique_ptr<Canonical_input>> refinements;
  if(count == 1)
  {
    Quadrangulation_report R = quadrangulate_refining(in, minimum_vertices, o, snp, visitor, 1., soup, refinements);
    R.input_vertices = num_vertices(in.mesh);   // the caller's, not the refinement's
    R.input_faces = num_faces(in.mesh);
    return R;
  }

  std::vector<double> area(count, 0.);
  std::vector<std::size_t> faces_in(count, 0);
  for(auto f : in.mesh.faces())
  {
    area[component[std::size_t(f)]] += CGAL::to_double(Polygon_mesh_processing::face_area(f, in.mesh));
    ++faces_in[component[std::size_t(f)]];
  }
  double total = 0;
  for(double a : area) total += a;
  Quadrangulation_report R;
  R.input_vertices = num_vertices(in.mesh);
  R.input_faces = num_faces(in.mesh);
  R.input_euler = static_cast<long>(num_vertices(in.mesh)) - static_cast<long>(num_edges(in.mesh)) +
                  static_cast<long>(num_faces(in.mesh));
  double largest = -1;
  for(std::size_t c = 0; c < count; ++c)
  {
    Canonical_input part;
    restrict_canonical_input(in, component, c, part);
    Quad_soup quads;
    Quadrangulation_report P;
    const std::string which = "component " + std::to_string(c) + " (" + std::to_string(faces_in[c]) + " faces): ";
    try
    {
      P = quadrangulate_refining(part, minimum_vertices, o, snp, visitor, area[c] / total, quads, refinements);
    }
    catch(const Invalid_input& e) { throw Invalid_input(which + e.what()); }
    catch(const Quadrangulation_failure& e) { throw Quadrangulation_failure(which + e.what()); }
    const std::size_t offset = soup.points.size();
    soup.points.insert(soup.points.end(), quads.points.begin(), quads.points.end());
    for(std::array<std::size_t, 4> q : quads.quads)
    {
      for(std::size_t& v : q) v += offset;
      soup.quads.push_back(q);
    }
    for(std::vector<std::size_t> line : quads.side_points)
    {
      for(std::size_t& v : line) v += offset;
      soup.side_points.push_back(std::move(line));
    }
    for(std::size_t v : quads.node_point) soup.node_point.push_back(v + offset);
    add_component_report(R, P, area[c] > largest);
    largest = (std::max)(largest, area[c]);
  }
  R.components = count;
  if(!soup.quads.empty()) R.field_deviation /= double(soup.quads.size());
  R.seconds_total = seconds_between(start, Clock::now());
  return R;
}

} // namespace internal

/// Quadrangulates the triangle mesh `tm` (closed or with border) into `qm` (a model of
/// `MutableFaceGraph`, cleared first; written only when the whole result is valid). Each
/// connected component is quadrangulated on its own, the requested size shared by area; a
/// component of fewer than 40 vertices is first cut into four (at its edge midpoints: the same
/// surface) until it has them, so that its smallest layout can be resolved.
/// The result depends only on the triangles and the maps, in the numbering of the index maps:
/// the same mesh as a `Surface_mesh`, a `Polyhedron_3` or an OpenMesh gives the same output.
///
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{number_of_faces} output quads wanted; default: the number of input
///     vertices (as in Huang et al. 2008, Table 1). At most one of `number_of_faces`,
///     `number_of_patches`, `target_edge_length` may be given.\cgalParamNEnd
///   \cgalParamNBegin{number_of_patches} layout patches wanted (output quads / d²).\cgalParamNEnd
///   \cgalParamNBegin{target_edge_length} output edge length wanted.\cgalParamNEnd
///   \cgalParamNBegin{subdivision} d, quads per patch side; default 0, automatic: 3, or more when
///     the size asked needs more patches than the mesh resolves (one per eight vertices), so that
///     the face count is kept, up to 16 faces per input vertex.\cgalParamNEnd
///   \cgalParamNBegin{number_of_candidate_eigenfunctions} eigenfunctions compared; default 8.\cgalParamNEnd
///   \cgalParamNBegin{sizing_map} vertex → relative edge length (> 0); default 1.\cgalParamNEnd
///   \cgalParamNBegin{direction_map} vertex → `Vector_3`: the quads' edges follow it (projected
///     to the tangent planes, as a cross field); default: the automatic cross field of
///     `compute_direction_field()` (principal curvatures, smoothed, tangent to features).\cgalParamNEnd
///   \cgalParamNBegin{direction_weight_map} vertex → weight ≥ 0 of the orientation there; default:
///     the curvature anisotropy with the automatic field, 1 with a user field.\cgalParamNEnd
///   \cgalParamNBegin{orientation_weight} w1 ≥ 0 (Huang et al. 2008 eq. 13); default 0.5 with a
///     `direction_map`, else 0 (the automatic field is used only when w1 > 0 is asked).\cgalParamNEnd
///   \cgalParamNBegin{use_stripe_orientation} true: the constrained field is the sum of two stripe
///     fields, one varying along each of the frame's axes (`Constrained_eigenproblem_options::stripes`),
///     instead of the paper's Hessian term, whose minimiser may be a single wave; default: true on
///     a component where the `direction_map` has no singularity, else false (and with the
///     automatic field).\cgalParamNEnd
///   \cgalParamNBegin{use_direction_sizing} true: the relative edge lengths are those with which square
///     quads can follow the `direction_map` (`compute_direction_sizing()`: the conformal factor that
///     flattens the surface away from the field's singularities; on a torus of revolution h ∝ the
///     distance to the axis), times the `sizing_map` if one is given; default: true on a component
///     where the `direction_map` has no singularity and no `sizing_map` is given (a field's cones
///     make sizes up to 16 times apart); true without a `direction_map` is `Invalid_input`.\cgalParamNEnd
///   \cgalParamNBegin{alignment_weight} w2 ≥ 0; default 1.0.\cgalParamNEnd
///   \cgalParamNBegin{edge_is_constrained_map} edge → bool: feature edges the layout is aligned
///     to; default: none, or the sharp edges when `feature_angle` is given.\cgalParamNEnd
///   \cgalParamNBegin{feature_angle} dihedral angle (degrees, in [0, 180]) above which an edge is
///     a feature (CGAL's `detect_sharp_edges`); default: no detection.\cgalParamNEnd
///   \cgalParamNBegin{node_vertices} a range of vertices that must be critical points of the
///     field (eq. 16); default: none.\cgalParamNEnd
///   \cgalParamNBegin{triangulate_faces} false (the default): a face of more than three vertices
///     is `Invalid_input`; true: such faces are cut into triangles on the package's own copy (a
///     fan from the corner that gives the fullest triangles; a quad: the better diagonal; ear
///     clipping when no fan faces the face's normal), so that a quad or polygon mesh can be
///     remeshed; a face that gives neither (a bow tie) is still refused. The caller's mesh is read only (the in-place overload replaces it by
///     the quads at the end, as always).\cgalParamNEnd
///   \cgalParamNBegin{per_chain_subdivision} false (the default): every layout quad gets the d × d
///     grid of the paper; true: the quad sides tied through opposite sides and gluing (chains)
///     whose length is over 1.5 d or under d / 1.5 grid steps get that count instead of d (at
///     least 1; the step is the one of the d × d grid's number of quads), so that quads keep one
///     size on long thin layout quads (`chain_counts()`). Not with
///     the primal complex nor with feature lines (their runs are held on the d × d grid's
///     lines): the d × d grid is used then.\cgalParamNEnd
///   \cgalParamNBegin{use_quasi_dual_complex} true (the default): the layout's quads are the
///     quasi-dual complex's (one per saddle, corners at the extrema, Huang et al. 2008 §3.5); false:
///     the primal Morse–Smale cells (corners min, saddle, max, saddle; closed surfaces only, else
///     `Invalid_input`). When not given and a `direction_map` is, a closed component whose
///     quasi-dual result is over 10° off the field on average is also quadrangulated with the
///     primal complex (and, with stripes, with the other sum of the stripe fields), the result kept
///     when it follows the field better (see `Quadrangulation_report::primal_complex`
///     and `field_deviation`; the manual's orientation section).\cgalParamNEnd
///   \cgalParamNBegin{vertex_point_map, vertex_index_map, face_index_map} as in CGAL; the points
///     are read as doubles.\cgalParamNEnd
///   \cgalParamNBegin{sparse_linear_solver, eigen_solver_traits} see Solver_traits.h.\cgalParamNEnd
///   \cgalParamNBegin{layout_polylines} an output iterator that receives the layout's lines on
///     the output's points, each a `std::vector` of the output's point type: the quad sides of the
///     quasi-dual complex, or the primal complex's arcs (saddle → extremum). Written on success only,
///     after `qm`. Default: none.\cgalParamNEnd
///   \cgalParamNBegin{visitor} told when each stage starts and ends, asked whether to stop
///     (see Default_visitor.h; pass `std::ref(v)` to keep its state). Default: none.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// `np_out` may give the output's `vertex_point_map`.
/// \throws Invalid_input for a mesh the checks refuse (empty, not triangle, non-manifold,
///   degenerate, non-finite; the element is named in the index maps' numbering), conflicting or
///   non-positive sizes, a negative subdivision, fewer than 2 candidates, an `edge_length_map`.
/// \throws Quadrangulation_cancelled when the visitor asked to stop; `qm` is then untouched.
/// \throws Quadrangulation_failure when no candidate gives a valid layout, or the quads do not
///   form a polygon mesh. `qm` is then untouched.
template <class TriangleMesh, class QuadMesh, class NPin = parameters::Default_named_parameters,
          class NPout = parameters::Default_named_parameters,
          std::enable_if_t<!internal::is_named_parameters<QuadMesh>::value, int> = 0>
Quadrangulation_report spectral_quadrangulate(const TriangleMesh& tm, QuadMesh& qm,
                                              const NPin& np_in = parameters::default_values(),
                                              const NPout& np_out = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  const auto start = std::chrono::steady_clock::now();
  const internal::Run_options o = internal::read_run_options(np_in);
  internal::Canonical_input in;
  internal::make_canonical_input(tm, np_in, in);

  // only the solvers go on from the caller's pack
  typedef typename internal::Get_sparse_linear_solver<NPin>::type Linear_solver;
  typedef typename internal_np::Lookup_named_param_def<internal_np::eigen_solver_traits_t, NPin, Default_eigen_solver_traits>::type
    Eigen_solver;
  const auto snp = parameters::sparse_linear_solver(choose_parameter<Linear_solver>(get_parameter(np_in, internal_np::sparse_linear_solver)))
                     .eigen_solver_traits(choose_parameter<Eigen_solver>(get_parameter(np_in, internal_np::eigen_solver_traits)));

  // a visitor given by value is copied (the pack holds it const); std::ref(v) keeps the caller's
  typedef typename internal_np::Lookup_named_param_def<internal_np::visitor_t, NPin, Default_visitor>::type Visitor_parameter;
  Visitor_parameter visitor_parameter = choose_parameter<Visitor_parameter>(get_parameter(np_in, internal_np::visitor));
  auto& visitor = internal::unwrap_visitor(visitor_parameter);
  internal::Visitor_hooks hooks;
  hooks.started = [&](Quadrangulation_stage s) { visitor.stage_started(s); };
  hooks.finished = [&](Quadrangulation_stage s, double seconds) { visitor.stage_finished(s, seconds); };
  hooks.should_stop = [&]() { return bool(visitor.should_stop()); };

  Quad_soup soup;
  Quadrangulation_report R = internal::quadrangulate_components(in, o, snp, hooks, soup);
  quad_soup_to_mesh(soup, qm, np_out);
  // the layout's lines (the complex's arcs), on the output's points
  if constexpr(!parameters::is_default_parameter<NPin, internal_np::layout_polylines_t>::value)
  {
    typedef typename GetVertexPointMap<QuadMesh, NPout>::type Out_VPM;
    typedef typename boost::property_traits<Out_VPM>::value_type Out_point;
    auto out = get_parameter(np_in, internal_np::layout_polylines);
    for(const std::vector<std::size_t>& line : soup.side_points)
    {
      std::vector<Out_point> polyline;
      for(std::size_t v : line) polyline.emplace_back(soup.points[v][0], soup.points[v][1], soup.points[v][2]);
      *out++ = std::move(polyline);
    }
  }
  R.output_vertices = num_vertices(qm);
  R.output_faces = num_faces(qm);
  R.seconds_total = internal::seconds_between(start, std::chrono::steady_clock::now());
  return R;
}

/// In place: `mesh` (triangles, closed or with border) is replaced by its quadrangulation; on any
/// exception it is left unchanged. Named parameters as for the two-mesh overload.
template <class PolygonMesh, class NP = parameters::Default_named_parameters,
          std::enable_if_t<internal::is_named_parameters<NP>::value, int> = 0>
Quadrangulation_report spectral_quadrangulate(PolygonMesh& mesh, const NP& np = parameters::default_values())
{
  PolygonMesh quads;
  const Quadrangulation_report R = spectral_quadrangulate(mesh, quads, np);
  mesh = std::move(quads);
  return R;
}

} // namespace Spectral_quadrangulation

using Spectral_quadrangulation::spectral_quadrangulate;

} // namespace CGAL

#endif
