// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The sizing with which square quads can follow a direction field (an extension of H08 §3.3's
// size control). Quads of one size follow a cross field only where the field is integrable; on a
// torus of revolution with the field at 20° to the parallels no quad mesh of one size does (its
// lines are loxodromes). What can always be chosen is the size: square quads of edge h = e^{−u}
// follow the field when the metric e^{2u} g is flat away from the field's singularities, each
// of which is a cone of angle 2π − (π/2)·4·index. That u solves the Poisson equation of the
// prescribed curvature (Ben-Chen et al. 2008, "Conformal flattening by curvature prescription"):
//
//   L u = K̃ − K,   K_i the angle defect at vertex i (0 on the border: free, Neumann),
//                  K̃_i = (π/2) Σ_{faces f ∋ i} q_f / 3,  q_f the field's index around f in quarters,
//
// L the cotan Laplacian (Σ_j w_ij (u_i − u_j)). A vertex where the field has no tangent part is
// a singularity whose index the field does not resolve (a fixed vector's tangent part turns by
// 360° around a pole, 72° an edge at valence 5, past the 45° up to which a cross field's turn
// can be told): it is reported, the faces around it are left out, and no cone is put there. Each component's right side is made to sum to
// zero (Gauss–Bonnet holds for closed components up to the discrete index; a border takes the
// rest), u is centred on its area-weighted mean and h is kept within [1/4, 4] (a cone of index
// ±1/4 makes u logarithmic at its face).
#ifndef CGAL_SPECTRAL_QUADRANGULATION_DIRECTION_SIZING_H
#define CGAL_SPECTRAL_QUADRANGULATION_DIRECTION_SIZING_H

#include <CGAL/Spectral_quadrangulation/Solver_traits.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/number_type_config.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// What `compute_direction_sizing` found.
struct Direction_sizing_report
{
  std::size_t singular_faces = 0;   ///< faces around which the field turns by a non-zero multiple of 90°
  /// vertices where the field has no tangent part (within 3° of the normal, or zero): singular,
  /// their index not resolved (the faces around them are left out, no cone is put there)
  std::size_t singular_vertices = 0;
  int total_index_quarters = 0;     ///< 4 × the field's total index (4χ on a closed surface if consistent)
  double smallest = 1, largest = 1; ///< the range of h written
};

/// Writes to `sizing_map` (vertex → FT) the relative edge length h > 0 with which square quads
/// can follow the cross field `direction_map` (vertex → `Vector_3`, tangent; any of the four
/// directions): h = e^{−u}, u the conformal factor that flattens the surface away from the
/// field's singularities (see the header's comment), centred on each component's area-weighted
/// mean and kept within [1/4, 4]. Pass the result as `sizing_map` together with the same
/// `direction_map` (`spectral_quadrangulate` does so by itself, see `use_direction_sizing`).
/// \tparam TriangleMesh a model of `FaceListGraph`, triangles only
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
///   \cgalParamNBegin{sparse_linear_solver} SPD solver traits; default `Default_sparse_linear_solver`.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_input for a face that is not a triangle or has no area, or a non-finite direction.
template <class TriangleMesh, class DirectionMap, class SizingMap, class NamedParameters = parameters::Default_named_parameters>
Direction_sizing_report compute_direction_sizing(const TriangleMesh& tm, DirectionMap direction_map, SizingMap sizing_map,
                                                 const NamedParameters& np = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  typedef typename boost::graph_traits<TriangleMesh>::face_descriptor Face;
  typedef typename boost::property_traits<SizingMap>::value_type FT;
  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point), get_const_property_map(vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  const std::size_t n = num_vertices(tm);
  Direction_sizing_report report;
  if(n == 0) return report;
  auto point = [&](auto v) {
    const auto& p = get(vpm, v);
    return Eigen::Vector3d(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  };

  std::vector<double> defect(n, 2 * CGAL_PI), area(n, 0.), rhs(n, 0.);
  std::vector<char> border(n, 0);
  for(auto h : halfedges(tm))
    if(is_border(h, tm)) border[get(vim, target(h, tm))] = border[get(vim, source(h, tm))] = 1;
  // where the field has no tangent part (a pole of a fixed vector's projection), the vertex is
  // the singularity (see the header's comment)
  std::vector<Eigen::Vector3d> normal_at(n, Eigen::Vector3d::Zero()), direction_at(n);
  for(Face f : faces(tm))
  {
    std::vector<Eigen::Vector3d> q;
    std::vector<std::size_t> ids;
    for(auto v : CGAL::vertices_around_face(halfedge(f, tm), tm)) { q.push_back(point(v)); ids.push_back(get(vim, v)); }
    if(q.size() != 3) continue;   // reported below
    const Eigen::Vector3d nf = (q[1] - q[0]).cross(q[2] - q[0]);
    for(std::size_t i : ids) normal_at[i] += nf;
  }
  std::vector<char> undefined(n, 0);
  for(auto v : vertices(tm))
  {
    const std::size_t i = get(vim, v);
    const auto& g = get(direction_map, v);
    direction_at[i] = Eigen::Vector3d(CGAL::to_double(g.x()), CGAL::to_double(g.y()), CGAL::to_double(g.z()));
    if(!direction_at[i].allFinite()) throw Invalid_input("compute_direction_sizing: the direction at vertex " + std::to_string(i) + " is not finite");
    const Eigen::Vector3d nv = normal_at[i].normalized();
    const Eigen::Vector3d t = direction_at[i] - direction_at[i].dot(nv) * nv;
    undefined[i] = !(t.norm() > 0.05 * direction_at[i].norm());   // within 3° of the normal
  }
  for(std::size_t i = 0; i < n; ++i) report.singular_vertices += undefined[i];

  std::vector<Eigen::Triplet<double>> entries;
  for(Face f : faces(tm))
  {
    std::array<std::size_t, 3> id{};
    std::array<Eigen::Vector3d, 3> p, d;
    std::size_t k = 0;
    for(auto h : CGAL::halfedges_around_face(halfedge(f, tm), tm))
    {
      if(k == 3) throw Invalid_input("compute_direction_sizing: face " + std::to_string(get(fim, f)) + " is not a triangle");
      const auto v = target(h, tm);
      id[k] = get(vim, v);
      p[k] = point(v);
      d[k] = direction_at[id[k]];
      ++k;
    }
    if(k != 3) throw Invalid_input("compute_direction_sizing: face " + std::to_string(get(fim, f)) + " is not a triangle");
    const Eigen::Vector3d normal = (p[1] - p[0]).cross(p[2] - p[0]);
    const double twice_area = normal.norm();
    if(!(twice_area > 0)) throw Invalid_input("compute_direction_sizing: face " + std::to_string(get(fim, f)) + " has no area");
    for(int c = 0; c < 3; ++c)
    {
      const int a = (c + 1) % 3, b = (c + 2) % 3;   // the corner c, its opposite edge (a, b)
      const Eigen::Vector3d u = p[a] - p[c], w = p[b] - p[c];
      const double cot = u.dot(w) / twice_area;
      entries.emplace_back(Eigen::Index(id[a]), Eigen::Index(id[b]), -0.5 * cot);
      entries.emplace_back(Eigen::Index(id[b]), Eigen::Index(id[a]), -0.5 * cot);
      entries.emplace_back(Eigen::Index(id[a]), Eigen::Index(id[a]), 0.5 * cot);
      entries.emplace_back(Eigen::Index(id[b]), Eigen::Index(id[b]), 0.5 * cot);
      defect[id[c]] -= std::atan2(u.cross(w).norm(), u.dot(w));
      area[id[c]] += twice_area / 6.;
    }
    // the field's turning around f, all three directions seen in f's plane (mod 90°)
    const Eigen::Vector3d e1 = (p[1] - p[0]).normalized(), e2 = (normal / twice_area).cross(e1);
    std::array<double, 3> angle{};
    bool defined = !undefined[id[0]] && !undefined[id[1]] && !undefined[id[2]];
    for(int c = 0; c < 3; ++c)
    {
      const double x = d[c].dot(e1), y = d[c].dot(e2);
      defined = defined && std::hypot(x, y) > 1e-12 * (d[c].norm() + 1e-300);
      angle[c] = std::atan2(y, x);
    }
    if(!defined) continue;
    double turn = 0;
    for(int c = 0; c < 3; ++c)
    {
      const double q = 0.5 * CGAL_PI, step = angle[(c + 1) % 3] - angle[c];
      turn += step - q * std::round(step / q);
    }
    const int quarters = static_cast<int>(std::lround(turn / (0.5 * CGAL_PI)));
    if(quarters == 0) continue;
    ++report.singular_faces;
    report.total_index_quarters += quarters;
    for(int c = 0; c < 3; ++c) rhs[id[c]] += 0.5 * CGAL_PI * quarters / 3.;
  }
  for(std::size_t i = 0; i < n; ++i)
    if(!border[i]) rhs[i] -= defect[i];

  // per component: the right side summing to zero (area-weighted), then u centred
  std::vector<std::size_t> component(num_faces(tm), 0);
  const std::size_t components = Polygon_mesh_processing::connected_components(
    tm, CGAL::make_property_map(component), CGAL::parameters::face_index_map(fim));
  std::vector<std::size_t> of_vertex(n, 0);
  for(Face f : faces(tm))
    for(auto v : CGAL::vertices_around_face(halfedge(f, tm), tm)) of_vertex[get(vim, v)] = component[get(fim, f)];
  std::vector<double> sum(components, 0.), weight(components, 0.);
  for(std::size_t i = 0; i < n; ++i) { sum[of_vertex[i]] += rhs[i]; weight[of_vertex[i]] += area[i]; }
  Eigen::VectorXd b(static_cast<Eigen::Index>(n));
  for(std::size_t i = 0; i < n; ++i)
    b[Eigen::Index(i)] = rhs[i] - (weight[of_vertex[i]] > 0 ? area[i] * sum[of_vertex[i]] / weight[of_vertex[i]] : 0.);
  // L + εM: L's null space (the constants of each component) made definite far below its scale
  double trace = 0, total_area = 0;
  for(const auto& e : entries) if(e.row() == e.col()) trace += e.value();
  for(double a : area) total_area += a;
  const double eps = 1e-9 * trace / (std::max)(total_area, 1e-300);
  for(std::size_t i = 0; i < n; ++i) entries.emplace_back(Eigen::Index(i), Eigen::Index(i), eps * area[i] + 1e-300);
  Eigen::SparseMatrix<double> L(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  L.setFromTriplets(entries.begin(), entries.end());
  auto solver = internal::make_spd_solver(np);
  solver.factor(L, "direction sizing (cotan Laplacian)");
  const Eigen::VectorXd u = solver.solve(b);
  if(!u.allFinite()) throw Quadrangulation_failure("compute_direction_sizing: the Poisson solve failed");

  std::vector<double> mean(components, 0.);
  for(std::size_t i = 0; i < n; ++i) mean[of_vertex[i]] += area[i] * u[Eigen::Index(i)];
  report.smallest = 4;
  report.largest = 0.25;
  for(auto v : vertices(tm))
  {
    const std::size_t i = get(vim, v), c = of_vertex[i];
    const double centre = weight[c] > 0 ? mean[c] / weight[c] : 0.;
    const double h = (std::min)(4., (std::max)(0.25, std::exp(-(u[Eigen::Index(i)] - centre))));
    report.smallest = (std::min)(report.smallest, h);
    report.largest = (std::max)(report.largest, h);
    put(sizing_map, v, FT(h));
  }
  return report;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
