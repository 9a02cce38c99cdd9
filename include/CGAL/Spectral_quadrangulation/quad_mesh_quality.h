// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 7, public: quality figures of any polygon mesh, for judging a quadrangulation (ours or
// a peer's): faces by degree, irregular vertices inside and on the border, corner angles,
// edge-length spread, scaled Jacobians (≤ 0 means a flipped or degenerate corner), Euler
// characteristic, manifold and closed flags; with a reference triangle mesh, the two-sided
// Hausdorff and mean distances to it, relative to its bounding-box diagonal.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_QUAD_MESH_QUALITY_H
#define CGAL_SPECTRAL_QUADRANGULATION_QUAD_MESH_QUALITY_H

#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/internal/Closest_points.h>
#include <CGAL/Spectral_quadrangulation/internal/run_all.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/number_utils.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <iterator>
#include <map>
#include <utility>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Quality figures of a polygon mesh; angles in degrees.
struct Quad_mesh_quality
{
  std::size_t vertices = 0, edges = 0, faces = 0;
  std::map<std::size_t, std::size_t> faces_by_degree;   ///< degree → number of faces
  std::size_t quads = 0;
  /// Interior vertices of valence ≠ 4; border vertices of valence ≠ 3 (smooth border) or ≠ 2
  /// (border corner: incident face angles summing to at most 135°).
  std::size_t irregular_interior = 0, irregular_boundary = 0;
  double angle_deviation_mean = 0, angle_deviation_p95 = 0;   ///< |θ − 90°| over quad corners
  double angle_min = 0, angle_max = 0;                        ///< over quad corners
  double edge_length_cv = 0;                                  ///< standard deviation / mean
  double scaled_jacobian_min = 0, scaled_jacobian_p5 = 0, scaled_jacobian_mean = 0;   ///< over quads
  std::size_t inverted_quads = 0;                             ///< quads with a corner Jacobian ≤ 0 (with a reference: or facing against it)
  long euler_characteristic = 0;
  bool manifold = true, closed = true;
  /// Two-sided distances to the reference mesh / its bounding-box diagonal (NaN without one).
  double hausdorff_relative = std::numeric_limits<double>::quiet_NaN();
  double mean_distance_relative = std::numeric_limits<double>::quiet_NaN();
};

namespace internal {

inline double percentile(std::vector<double> v, double q)
{
  if(v.empty()) return 0.;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = (std::min)(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

typedef CGAL::Exact_predicates_inexact_constructions_kernel Distance_kernel;
typedef CGAL::Surface_mesh<Distance_kernel::Point_3> Distance_mesh;

/// A triangulated copy of any polygon mesh, for distance queries.
template <class PolygonMesh, class VertexPointMap>
Distance_mesh triangulated_copy(const PolygonMesh& pm, const VertexPointMap& vpm)
{
  // a fan of triangles per face, each triangle with its own three vertices: nothing can fail
  // on folded or degenerate faces (CGAL's triangulate_faces refuses some), and triangles of
  // zero area, which carry no samples and no distance of their own, are left out
  Distance_mesh out;
  std::vector<Distance_kernel::Point_3> corner;
  for(auto f : faces(pm))
  {
    corner.clear();
    for(auto v : CGAL::vertices_around_face(halfedge(f, pm), pm))
    {
      const auto& p = get(vpm, v);
      corner.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    }
    for(std::size_t i = 1; i + 1 < corner.size(); ++i)
    {
      if(CGAL::collinear(corner[0], corner[i], corner[i + 1])) continue;
      out.add_face(out.add_vertex(corner[0]), out.add_vertex(corner[i]), out.add_vertex(corner[i + 1]));
    }
  }
  return out;
}

/// Maximum and mean distance from points sampled on `from` (fixed points: the same on every call) to `to`.
inline std::pair<double, double> one_sided_distance(const Distance_mesh& from, const Distance_mesh& to)
{
  // samples of `from`, the same on every call (CGAL 5.5's random points in a triangle ignore
  // random_seed, so sample_triangle_mesh's figures changed from call to call): its vertices, its
  // edges at their quarter points, and about 20 points a face spread by area (each face its share,
  // the fractions carried on), placed in it by a Kronecker sequence folded into the triangle
  typedef Distance_kernel::Point_3 Point;
  std::vector<Point> samples;
  for(auto v : vertices(from)) samples.push_back(from.point(v));
  for(auto e : edges(from))
  {
    const Point& p = from.point(source(halfedge(e, from), from));
    const Point& q = from.point(target(halfedge(e, from), from));
    for(double t : {0.25, 0.5, 0.75}) samples.push_back(CGAL::barycenter(p, 1. - t, q, t));
  }
  std::vector<std::array<Point, 3>> triangles_from;
  std::vector<double> area;
  double total = 0;
  for(auto f : faces(from))
  {
    const auto h = halfedge(f, from);
    triangles_from.push_back({from.point(source(h, from)), from.point(target(h, from)), from.point(target(next(h, from), from))});
    area.push_back(std::sqrt(CGAL::to_double(CGAL::squared_area(triangles_from.back()[0], triangles_from.back()[1], triangles_from.back()[2]))));
    total += area.back();
  }
  const double n = double((std::max)(std::size_t(20000), 20 * triangles_from.size()));
  const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;   // the plastic number's R2 sequence
  double carry = 0;
  std::size_t index = 0;
  for(std::size_t t = 0; t < triangles_from.size() && total > 0; ++t)
  {
    const double share = n * area[t] / total + carry;
    const std::size_t k = static_cast<std::size_t>(share);
    carry = share - double(k);
    for(std::size_t i = 0; i < k; ++i, ++index)
    {
      double u = std::fmod(0.5 + a1 * double(index), 1.), v = std::fmod(0.5 + a2 * double(index), 1.);
      if(u + v > 1) { u = 1 - u; v = 1 - v; }
      const auto& T = triangles_from[t];
      samples.push_back(CGAL::barycenter(T[0], 1. - u - v, T[1], u, T[2], v));
    }
  }
  // the triangles of `to` copied out and searched in double arithmetic, the samples in parallel
  // with TBB, the figures summed in order (a tree over the face graph in Epick took two thirds
  // of the quadrangulate tool's run on bunny00)
  std::vector<Distance_kernel::Triangle_3> triangles;
  triangles.reserve(num_faces(to));
  for(auto f : faces(to))
  {
    const auto h = halfedge(f, to);
    triangles.emplace_back(to.point(source(h, to)), to.point(target(h, to)), to.point(target(next(h, to), to)));
  }
  if(triangles.empty() || samples.empty()) return {0., 0.};
  const Closest_points<Distance_kernel::Triangle_3> tree(triangles);
  std::vector<double> d(samples.size());
  auto measure = [&](std::size_t i) { d[i] = std::sqrt(tree.squared_distance(samples[i])); };
  run_all(samples.size(), measure);
  double max_d = 0, sum = 0;
  for(double x : d)
  {
    max_d = (std::max)(max_d, x);
    sum += x;
  }
  return {max_d, sum / static_cast<double>(samples.size())};
}

// The figures of compute_quad_mesh_quality(); `facing(corners)` gives the surface's normal at a
// face (a zero vector when it is not known), and a quad whose normal points against it is inverted.
template <class PolygonMesh, class NamedParameters, class Facing>
Quad_mesh_quality quad_mesh_quality(const PolygonMesh& pm, const NamedParameters& np, const Facing& facing)
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  typedef std::array<double, 3> P3;
  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point),
                                    CGAL::get_const_property_map(CGAL::vertex_point, pm));
  const auto vim = CGAL::get_initialized_vertex_index_map(pm, np);
  auto point = [&](typename boost::graph_traits<PolygonMesh>::vertex_descriptor v) {
    const auto& p = get(vpm, v);
    return P3{CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
  };
  auto sub = [](const P3& a, const P3& b) { return P3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto dot = [](const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  auto cross = [](const P3& a, const P3& b) {
    return P3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto norm = [&](const P3& a) { return std::sqrt(dot(a, a)); };
  const double rad_to_deg = 180. / CGAL_PI;

  Quad_mesh_quality q;
  q.vertices = num_vertices(pm);
  q.edges = num_edges(pm);
  q.faces = num_faces(pm);
  q.euler_characteristic = static_cast<long>(q.vertices) - static_cast<long>(q.edges) + static_cast<long>(q.faces);

  // corner angle sums per vertex (to tell border corners), corner figures per quad
  std::vector<double> angle_sum(q.vertices, 0.), deviations, angles, jacobians;
  for(auto f : faces(pm))
  {
    std::vector<P3> c;
    std::vector<std::size_t> ids;
    for(auto h : CGAL::halfedges_around_face(halfedge(f, pm), pm))
    {
      c.push_back(point(target(h, pm)));
      ids.push_back(get(vim, target(h, pm)));
    }
    const std::size_t d = c.size();
    ++q.faces_by_degree[d];
    P3 normal{0., 0., 0.};                       // Newell's normal, for non-planar faces too
    for(std::size_t k = 0; k < d; ++k)
    {
      const P3 x = cross(c[k], c[(k + 1) % d]);
      normal = P3{normal[0] + x[0], normal[1] + x[1], normal[2] + x[2]};
    }
    const double nn = norm(normal);
    double face_jacobian = std::numeric_limits<double>::infinity();
    for(std::size_t k = 0; k < d; ++k)
    {
      const P3 a = sub(c[(k + 1) % d], c[k]), b = sub(c[(k + d - 1) % d], c[k]);
      const double la = norm(a), lb = norm(b);
      const double angle = (la > 0 && lb > 0) ? std::atan2(norm(cross(a, b)), dot(a, b)) : 0.;
      angle_sum[ids[k]] += angle;
      if(d != 4) continue;
      angles.push_back(angle * rad_to_deg);
      deviations.push_back(std::abs(angle * rad_to_deg - 90.));
      const double j = (la > 0 && lb > 0 && nn > 0) ? dot(cross(a, b), normal) / (la * lb * nn) : 0.;
      face_jacobian = (std::min)(face_jacobian, j);
    }
    if(d == 4)
    {
      ++q.quads;
      // a quad turned over as a whole has positive corners about its own normal: only the
      // surface it lies on tells (rocker-arm's default output had 12 such, none seen before)
      if(dot(normal, facing(c)) < 0) face_jacobian = -std::abs(face_jacobian);
      jacobians.push_back(face_jacobian);
      if(!(face_jacobian > 0)) ++q.inverted_quads;
    }
  }
  if(!angles.empty())
  {
    q.angle_min = *std::min_element(angles.begin(), angles.end());
    q.angle_max = *std::max_element(angles.begin(), angles.end());
    double sum = 0;
    for(double x : deviations) sum += x;
    q.angle_deviation_mean = sum / static_cast<double>(deviations.size());
    q.angle_deviation_p95 = internal::percentile(deviations, 0.95);
    q.scaled_jacobian_min = *std::min_element(jacobians.begin(), jacobians.end());
    q.scaled_jacobian_p5 = internal::percentile(jacobians, 0.05);
    double js = 0;
    for(double x : jacobians) js += x;
    q.scaled_jacobian_mean = js / static_cast<double>(jacobians.size());
  }

  // edge lengths
  double sum = 0, sum2 = 0;
  for(auto e : edges(pm))
  {
    const double l = norm(sub(point(target(halfedge(e, pm), pm)), point(source(halfedge(e, pm), pm))));
    sum += l;
    sum2 += l * l;
  }
  if(q.edges > 0)
  {
    const double mean = sum / static_cast<double>(q.edges);
    const double var = (std::max)(0., sum2 / static_cast<double>(q.edges) - mean * mean);
    q.edge_length_cv = mean > 0 ? std::sqrt(var) / mean : 0.;
  }

  // valences, border, manifoldness (one fan per vertex)
  const std::vector<std::size_t> incoming = internal::incoming_halfedges(pm, vim);
  for(auto v : vertices(pm))
  {
    if(halfedge(v, pm) == boost::graph_traits<PolygonMesh>::null_halfedge()) { q.manifold = false; continue; }
    const internal::Vertex_fan fan = internal::walk_fan(v, pm);
    const std::size_t valence = fan.size;
    if(!fan.manifold(incoming[get(vim, v)])) q.manifold = false;
    if(fan.border == 0)
    {
      if(valence != 4) ++q.irregular_interior;
    }
    else
    {
      q.closed = false;
      const bool corner = angle_sum[get(vim, v)] * rad_to_deg <= 135.;
      if(valence != (corner ? 2u : 3u)) ++q.irregular_boundary;
    }
  }
  return q;
}

} // namespace internal

/// Computes the quality figures of `pm` (any `FaceListGraph`, any face degrees).
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class PolygonMesh, class NamedParameters = parameters::Default_named_parameters>
Quad_mesh_quality compute_quad_mesh_quality(const PolygonMesh& pm,
                                            const NamedParameters& np = parameters::default_values())
{
  return internal::quad_mesh_quality(pm, np, [](const std::vector<std::array<double, 3>>&) { return std::array<double, 3>{0., 0., 0.}; });
}

/// The quality figures of `pm` (as compute_quad_mesh_quality()) and its two-sided Hausdorff and
/// mean distances to the polygon mesh `reference` (sampled on both: vertices, edges at their
/// quarter points, at least 20000 and about 20 points a face spread by area; the same figures on
/// every call), relative to the reference's bounding-box diagonal. `np` applies to `pm`; `reference` uses its points.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points of `pm`; default: its `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class PolygonMesh, class ReferenceMesh, class NamedParameters = parameters::Default_named_parameters>
Quad_mesh_quality compute_quad_mesh_quality_with_reference(const PolygonMesh& pm, const ReferenceMesh& reference,
                                                           const NamedParameters& np = parameters::default_values())
{
  if(num_faces(pm) == 0 || num_faces(reference) == 0) return compute_quad_mesh_quality(pm, np);
  const auto vpm = parameters::choose_parameter(parameters::get_parameter(np, internal_np::vertex_point),
                                                CGAL::get_const_property_map(CGAL::vertex_point, pm));
  const internal::Distance_mesh a = internal::triangulated_copy(pm, vpm);
  const internal::Distance_mesh b =
    internal::triangulated_copy(reference, CGAL::get_const_property_map(CGAL::vertex_point, reference));
  if(num_faces(a) == 0 || num_faces(b) == 0) return compute_quad_mesh_quality(pm, np);   // nothing of positive area to sample
  // the reference's normals nearest a face's corners orient its scaled Jacobians (the corners, not
  // the centroid: on a tube as thin as the quads the centroid is nearest the far wall)
  typedef CGAL::AABB_face_graph_triangle_primitive<internal::Distance_mesh> Primitive;
  typedef CGAL::AABB_tree<CGAL::AABB_traits<internal::Distance_kernel, Primitive>> Tree;
  Tree tree(faces(b).first, faces(b).second, b);
  tree.accelerate_distance_queries();
  Quad_mesh_quality q = internal::quad_mesh_quality(pm, np, [&](const std::vector<std::array<double, 3>>& corners) {
    std::array<double, 3> sum{0., 0., 0.};
    for(const auto& c : corners)
    {
      const auto hit = tree.closest_point_and_primitive(internal::Distance_kernel::Point_3(c[0], c[1], c[2]));
      const auto h = halfedge(hit.second, b);
      auto n = CGAL::cross_product(b.point(target(h, b)) - b.point(source(h, b)),
                                   b.point(target(next(h, b), b)) - b.point(source(h, b)));
      const double length = std::sqrt(CGAL::to_double(n.squared_length()));
      if(!(length > 0)) continue;
      for(int k = 0; k < 3; ++k) sum[k] += CGAL::to_double(n[k]) / length;
    }
    return sum;
  });
  const CGAL::Bbox_3 box = CGAL::Polygon_mesh_processing::bbox(b);
  const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                                    CGAL::square(box.zmax() - box.zmin()));
  if(!(diagonal > 0)) return q;
  const auto ab = internal::one_sided_distance(a, b), ba = internal::one_sided_distance(b, a);
  q.hausdorff_relative = (std::max)(ab.first, ba.first) / diagonal;
  q.mean_distance_relative = 0.5 * (ab.second + ba.second) / diagonal;
  return q;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
