// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 5b: the globally smooth parameterization over a quad layout (ALGORITHMS.md §5.2).
// Every vertex has one uv in a home chart; a face sees it through the transition from that
// chart to its own patch's chart, composed across the sides met walking around the vertex.
// The Dirichlet energy of the piecewise-linear map is minimised in one SPD solve: nodes are
// fixed at their patch corners, feature vertices are interpolated by arc length between the
// nodes of their side (Huang et al. 2008 §4, "edge constraints"), border vertices slide along
// their side (or are fixed by arc length), every other vertex is free, so patch sides are not
// pinned to the jagged mesh paths of the layout. Transitions are isometries, so the minimiser
// does not depend on the home charts (Dong et al. 2006's vertex swapping is only relabelling).
// Over a quasi-dual atlas the layout's sides are not mesh paths, so a feature cannot be tied to
// a side; instead, where the free map runs along a feature, the feature's vertices are held on
// the nearest grid line (internal::feature_grid_line_runs), which the output's edges then follow.
//
// Every face is checked for a positive signed area in its chart; when one fails, the solve is
// repeated with clamped, then uniform weights, and the result says which weights were used and
// how many faces are still flipped: never silent.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_PARAMETERIZATION_H
#define CGAL_SPECTRAL_QUADRANGULATION_PARAMETERIZATION_H

#include <CGAL/Spectral_quadrangulation/Quad_layout.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>
#include <CGAL/Spectral_quadrangulation/Solver_traits.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <Eigen/Sparse>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <set>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// A feature line the parameterization must follow: the vertex path, from the first corner of
/// layout side `side` to its last, maps onto that side of the chart by arc length.
struct Feature_constraint
{
  std::size_t side = Quad_layout::none;
  std::vector<std::size_t> vertices;
};

/// Per-face geometry the parameterization and the extraction need, read once from the mesh.
struct Layout_geometry
{
  std::vector<std::array<double, 3>> cotangent;   // per face, at corner v_k
  std::vector<double> edge_length;                 // per edge of the complex
  std::vector<std::array<double, 3>> point;        // per vertex (empty with a metric only)
};

/// Reads corner cotangents, edge lengths and points through the same index maps the layout's
/// complex was built with.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
///   \cgalParamNBegin{edge_length_map} edge → FT > 0: an intrinsic metric instead of the point
///     distances.\cgalParamNEnd
/// \cgalNamedParamsEnd
template <class TriangleMesh, class NamedParameters = parameters::Default_named_parameters>
Layout_geometry make_layout_geometry(const TriangleMesh& tm, const NamedParameters& np = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const auto eim = internal::edge_index_map_of(tm, np);
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);
  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point), get_const_property_map(vertex_point, tm));
  Layout_geometry G;
  G.cotangent.resize(num_faces(tm));
  G.edge_length.resize(num_edges(tm));
  auto read = [&](const auto& geometry) {
    for(auto f : faces(tm))
    {
      std::array<typename boost::graph_traits<TriangleMesh>::halfedge_descriptor, 3> h;
      int k = 0;
      for(auto g : CGAL::halfedges_around_face(halfedge(f, tm), tm)) h[k++] = g;
      for(k = 0; k < 3; ++k)
      {
        double twice_area, dot;
        geometry.corner(h[(k + 1) % 3], twice_area, dot);     // corner at v_k = source(h_{k+1})
        G.cotangent[get(fim, f)][k] = twice_area > 0 ? dot / twice_area : 0.;
      }
    }
    for(auto e : edges(tm)) G.edge_length[get(eim, e)] = geometry.length(halfedge(e, tm));
  };
  constexpr bool has_metric = !parameters::is_default_parameter<NamedParameters, internal_np::edge_length_map_t>::value;
  if constexpr(has_metric)
    read(internal::Metric_geometry<TriangleMesh, std::decay_t<decltype(get_parameter(np, internal_np::edge_length_map))>>(
      tm, get_parameter(np, internal_np::edge_length_map)));
  else
  {
    const internal::Point_geometry<TriangleMesh, std::decay_t<decltype(vpm)>> geometry(tm, vpm);
    read(geometry);
    G.point.resize(num_vertices(tm));
    for(auto v : vertices(tm)) G.point[get(vim, v)] = geometry.point(v);
  }
  return G;
}

/// Weights of the Dirichlet energy, in the order the remedies try them.
enum class Parameterization_weights { cotangent, clamped_cotangent, uniform };

/// The result: uv of every face corner in its patch's chart (half-edge 3t + k: vertex v_k of
/// face t), each vertex's home chart and the transition from it to every face around it.
struct Seamless_parameterization
{
  std::vector<std::array<double, 2>> corner_uv;
  std::vector<Chart_transition> corner_transition;   // home chart of v_k → chart of face t
  std::vector<std::size_t> home_patch;                // per vertex (nodes: their first face's)
  std::vector<std::array<double, 2>> uv;              // per vertex, in its home chart
  double energy = 0;                                  // Dirichlet energy with the weights used
  std::size_t flipped_faces = 0;                      // signed area ≤ 0 in the chart
  std::size_t degenerate_faces = 0;                   // with two corners on one merged node (Quad_layout clusters)
  std::size_t unconstrained_feature_vertices = 0;     // too far from their side to constrain
  std::size_t feature_vertices_on_grid_lines = 0;     // quasi-dual atlas: feature vertices put on a grid line
  std::size_t feature_runs = 0, feature_runs_dropped = 0;   // of those lines, and let go for folding
  Parameterization_weights weights = Parameterization_weights::cotangent;
  std::size_t unknowns = 0;
  double seconds = 0;

  double signed_area(std::size_t t) const
  {
    const auto& a = corner_uv[3 * t];
    const auto& b = corner_uv[3 * t + 1];
    const auto& c = corner_uv[3 * t + 2];
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
  }
};

namespace internal {

// One vertex's home position: u = a + B s, s its 0, 1 or 2 unknowns.
struct Vertex_dofs
{
  int count = 2;
  std::array<double, 2> a{{0., 0.}};
  std::array<std::array<double, 2>, 2> B{{{{1., 0.}}, {{0., 1.}}}};   // columns
  std::size_t offset = 0;
  bool untangling_slides = false;   // count 1: the untangling may move it along its line
};

} // namespace internal

namespace internal {

// A parameterization of V vertices and F faces before its solve: identity transitions, no home.
inline Seamless_parameterization unsolved_parameterization(std::size_t V, std::size_t F)
{
  Seamless_parameterization S;
  S.corner_uv.assign(3 * F, {0., 0.});
  S.corner_transition.assign(3 * F, Chart_transition());
  S.home_patch.assign(V, no_cell);
  S.uv.assign(V, {0., 0.});
  return S;
}

// The Dirichlet system of §5.2 over the free coordinates of the vertices (S.corner_transition
// set, dofs describing each vertex's constraint), solved with the remedies of §5.3 in order;
// fills corner_uv, energy, weights, flipped and degenerate faces, unknowns and the home uvs.
template <class IsNode, class NodeUV, class IsFlat, class NamedParameters>
void solve_seamless_system(const Triangle_complex& C, const Triangle_halfedges& HE, const Layout_geometry& geometry,
                           std::vector<Vertex_dofs>& dofs, const IsNode& is_node, const NodeUV& node_uv,
                           const IsFlat& is_flat, Seamless_parameterization& S, const NamedParameters& np)
{
  const std::size_t V = C.number_of_vertices(), F = C.number_of_faces(), none = Triangle_halfedges::none;
  std::size_t n = 0;
  for(std::size_t v = 0; v < V; ++v) { dofs[v].offset = n; n += static_cast<std::size_t>(dofs[v].count); }
  S.unknowns = n;

  // û = c + G s for the corner at half-edge h (G: 2 × count)
  auto corner_affine = [&](std::size_t h, std::array<double, 2>& c, std::array<std::array<double, 2>, 2>& G) {
    const std::size_t v = C.face_vertices[h / 3][h % 3];
    if(is_node(v)) { c = node_uv(h); return; }
    const Chart_transition& phi = S.corner_transition[h];
    c = phi(dofs[v].a);
    for(int j = 0; j < dofs[v].count; ++j) G[j] = Chart_transition::rotate(phi.r, dofs[v].B[j]);
  };

  // edge weights: ½ (cot α + cot β)
  std::vector<double> cot_weight(C.number_of_edges(), 0.);
  for(std::size_t t = 0; t < F; ++t)
    for(std::size_t k = 0; k < 3; ++k)
      cot_weight[C.face_edges[t][k]] += 0.5 * geometry.cotangent[t][(k + 1) % 3];   // edge k is opposite v_{k+1}
  double mean_abs = 0;
  for(double w : cot_weight) mean_abs += std::abs(w);
  mean_abs = cot_weight.empty() ? 1. : mean_abs / static_cast<double>(cot_weight.size());

  auto solver = internal::make_spd_solver(np);
  Seamless_parameterization best;
  for(Parameterization_weights weights : {Parameterization_weights::cotangent, Parameterization_weights::clamped_cotangent,
                                          Parameterization_weights::uniform})
  {
    std::vector<double> w(cot_weight);
    for(double& x : w)
      x = weights == Parameterization_weights::uniform ? 1.
        : weights == Parameterization_weights::clamped_cotangent ? (std::max)(x, 1e-2 * mean_abs) : x;
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    for(std::size_t e = 0; e < C.number_of_edges(); ++e)
    {
      const std::size_t t = C.edge_faces[e][0];
      std::size_t k = 0;
      while(C.face_edges[t][k] != e) ++k;
      const std::size_t hi = 3 * t + (k + 2) % 3, hj = 3 * t + k;   // corners at v_{k−1} and v_k
      const std::size_t vi = C.face_vertices[t][(k + 2) % 3], vj = C.face_vertices[t][k];
      std::array<double, 2> ci, cj;
      std::array<std::array<double, 2>, 2> Gi{}, Gj{};
      corner_affine(hi, ci, Gi);
      corner_affine(hj, cj, Gj);
      const int ni = is_node(vi) ? 0 : dofs[vi].count, nj = is_node(vj) ? 0 : dofs[vj].count;
      const double d[2] = {ci[0] - cj[0], ci[1] - cj[1]};
      // r = Gi si − Gj sj + d; E += w |r|²
      auto dot = [](const std::array<double, 2>& x, const std::array<double, 2>& y) { return x[0] * y[0] + x[1] * y[1]; };
      for(int a = 0; a < ni; ++a)
      {
        const auto ia = static_cast<Eigen::Index>(dofs[vi].offset + a);
        b[ia] -= w[e] * (Gi[a][0] * d[0] + Gi[a][1] * d[1]);
        for(int c = 0; c < ni; ++c)
          triplets.emplace_back(ia, static_cast<Eigen::Index>(dofs[vi].offset + c), w[e] * dot(Gi[a], Gi[c]));
        for(int c = 0; c < nj; ++c)
          triplets.emplace_back(ia, static_cast<Eigen::Index>(dofs[vj].offset + c), -w[e] * dot(Gi[a], Gj[c]));
      }
      for(int a = 0; a < nj; ++a)
      {
        const auto ja = static_cast<Eigen::Index>(dofs[vj].offset + a);
        b[ja] += w[e] * (Gj[a][0] * d[0] + Gj[a][1] * d[1]);
        for(int c = 0; c < nj; ++c)
          triplets.emplace_back(ja, static_cast<Eigen::Index>(dofs[vj].offset + c), w[e] * dot(Gj[a], Gj[c]));
        for(int c = 0; c < ni; ++c)
          triplets.emplace_back(ja, static_cast<Eigen::Index>(dofs[vi].offset + c), -w[e] * dot(Gj[a], Gi[c]));
      }
    }
    Eigen::VectorXd s;
    if(n > 0)
    {
      Eigen::SparseMatrix<double> A(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
      A.setFromTriplets(triplets.begin(), triplets.end());
      solver.factor(A, "parameterization system");
      s = solver.solve(b);
    }
    // corner uvs, energy, signed areas
    S.weights = weights;
    S.energy = 0;
    for(std::size_t h = 0; h < 3 * F; ++h)
    {
      std::array<double, 2> c;
      std::array<std::array<double, 2>, 2> G{};
      corner_affine(h, c, G);
      const std::size_t v = C.face_vertices[h / 3][h % 3];
      const int nv = is_node(v) ? 0 : dofs[v].count;
      for(int a = 0; a < nv; ++a)
      {
        const double x = s[static_cast<Eigen::Index>(dofs[v].offset + a)];
        c[0] += G[a][0] * x;
        c[1] += G[a][1] * x;
      }
      S.corner_uv[h] = c;
    }
    for(std::size_t e = 0; e < C.number_of_edges(); ++e)
    {
      const std::size_t t = C.edge_faces[e][0];
      std::size_t k = 0;
      while(C.face_edges[t][k] != e) ++k;
      const auto& p = S.corner_uv[3 * t + (k + 2) % 3];
      const auto& q = S.corner_uv[3 * t + k];
      S.energy += w[e] * ((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]));
    }
    S.flipped_faces = S.degenerate_faces = 0;
    for(std::size_t t = 0; t < F; ++t)
    {
      if(is_flat(t)) ++S.degenerate_faces;
      else if(!(S.signed_area(t) > 0)) ++S.flipped_faces;
    }
    if(S.flipped_faces == 0) break;
    // keep the remedy that folds least (the later ones are not always better)
    if(weights == Parameterization_weights::cotangent || S.flipped_faces < best.flipped_faces) best = S;
    if(weights == Parameterization_weights::uniform && best.flipped_faces < S.flipped_faces) S = best;
  }
  for(std::size_t v = 0; v < V; ++v)
  {
    if(HE.vertex_corner[v] == none) continue;
    // the home uv: the corner of a face in the home chart, mapped back
    const std::size_t h = HE.vertex_corner[v];
    S.uv[v] = S.corner_transition[h].inverse()(S.corner_uv[h]);
  }
}

// Untangling (ALGORITHMS.md §5.3, after the remedies of the weights). The signed area of a
// face is linear in the home uv u of each of its vertices, A_t(u) = g_t · u + c_t, so each free
// vertex of a folded face (and of its ring, for room) moves, within a box of its mean distance
// to its neighbours, to where the smallest area of its faces is largest, or, where no position
// unfolds them all, to where their folded area Σ max(0, −A_t) is least; both optima lie at
// vertices of the arrangement of the lines involved, which are tried. Sweeps while the folds
// shrink; nodes and constrained vertices stay, but those held on a feature's grid line slide
// along it. Returns the folds left.
template <class IsNode>
std::size_t untangle(const Triangle_complex& C, const Triangle_halfedges& HE, const std::vector<Vertex_dofs>& dofs,
                     const IsNode& is_node, Seamless_parameterization& S, int sweeps = 30)
{
  const std::size_t V = C.number_of_vertices(), F = C.number_of_faces();
  auto folded = [&](std::size_t t) { return !(S.signed_area(t) > 0); };
  std::vector<std::size_t> fan;
  std::vector<std::array<double, 3>> rows;   // g0, g1, c
  std::size_t folds = 0;
  for(std::size_t t = 0; t < F; ++t) folds += folded(t);
  Seamless_parameterization best_state;
  for(int sweep = 0; sweep < sweeps && folds > 0; ++sweep)
  {
    best_state = S;
    std::vector<unsigned char> active(V, 0);
    for(std::size_t t = 0; t < F; ++t)
      if(folded(t))
        for(std::size_t v : C.face_vertices[t])
        {
          active[v] = 1;
          for(std::size_t e : C.vertex_edges[v]) active[C.other_vertex(e, v)] = 1;
        }
    for(std::size_t v = 0; v < V; ++v)
    {
      if(!active[v] || is_node(v) || dofs[v].count == 0 || (dofs[v].count == 1 && !dofs[v].untangling_slides) ||
         HE.vertex_corner[v] == Triangle_halfedges::none)
        continue;
      fan.clear();
      HE.for_each_incoming(v, [&](std::size_t h) { fan.push_back(h); });
      const std::array<double, 2> u0 = S.corner_transition[fan[0]].inverse()(S.corner_uv[fan[0]]);
      rows.clear();
      double reach = 0;
      for(std::size_t h : fan)
      {
        const auto& p = S.corner_uv[Triangle_halfedges::next(h)];
        const auto& q = S.corner_uv[Triangle_halfedges::prev(h)];
        // A(x) = ½ p × q + ½ x0 (p1 − q1) + ½ x1 (q0 − p0), with x = R^r u + τ
        const std::array<double, 2> gx{0.5 * (p[1] - q[1]), 0.5 * (q[0] - p[0])};
        const Chart_transition& T = S.corner_transition[h];
        const std::array<double, 2> g = Chart_transition::rotate(-T.r, gx);
        rows.push_back({g[0], g[1], 0.5 * (p[0] * q[1] - p[1] * q[0]) + gx[0] * T.t[0] + gx[1] * T.t[1]});
        const auto& x = S.corner_uv[h];
        reach += std::hypot(p[0] - x[0], p[1] - x[1]);
      }
      reach /= static_cast<double>(fan.size());
      auto area = [&](const std::array<double, 3>& r, const std::array<double, 2>& u) { return r[0] * u[0] + r[1] * u[1] + r[2]; };
      if(dofs[v].count == 1)
      {
        // a vertex held on a feature's grid line slides along it,
        // u = u0 + s B with |s| ≤ reach: the areas are linear in s, and the optima lie at the
        // ends, where two areas are equal or where one vanishes
        const std::array<double, 2>& B = dofs[v].B[0];
        std::vector<std::array<double, 2>> lin;   // A_i(s) = α s + β
        for(const auto& r : rows) lin.push_back({r[0] * B[0] + r[1] * B[1], area(r, u0)});
        std::vector<double> tries{0., -reach, reach};
        for(std::size_t i = 0; i < lin.size(); ++i)
        {
          if(lin[i][0] != 0) tries.push_back(-lin[i][1] / lin[i][0]);
          for(std::size_t j = i + 1; j < lin.size(); ++j)
            if(lin[i][0] != lin[j][0]) tries.push_back((lin[j][1] - lin[i][1]) / (lin[i][0] - lin[j][0]));
        }
        auto smallest = [&](double x) {
          double m = std::numeric_limits<double>::infinity();
          for(const auto& l : lin) m = (std::min)(m, l[0] * x + l[1]);
          return m;
        };
        auto unfolded = [&](double x) {
          double sum = 0;
          for(const auto& l : lin) sum += (std::min)(0., l[0] * x + l[1]);
          return sum;
        };
        double best_s = 0, best = smallest(0.);
        for(double x : tries)
          if(std::abs(x) <= reach && smallest(x) > best) { best = smallest(x); best_s = x; }
        if(!(best > 0))
        {
          best_s = 0;
          best = unfolded(0.);
          for(double x : tries)
            if(std::abs(x) <= reach && unfolded(x) > best) { best = unfolded(x); best_s = x; }
        }
        if(best_s == 0) continue;
        const std::array<double, 2> u{u0[0] + best_s * B[0], u0[1] + best_s * B[1]};
        for(std::size_t h : fan) S.corner_uv[h] = S.corner_transition[h](u);
        S.uv[v] = u;
        continue;
      }
      const double lo0 = u0[0] - reach, hi0 = u0[0] + reach, lo1 = u0[1] - reach, hi1 = u0[1] + reach;
      auto in_box = [&](const std::array<double, 2>& u) {
        return u[0] >= lo0 - 1e-12 && u[0] <= hi0 + 1e-12 && u[1] >= lo1 - 1e-12 && u[1] <= hi1 + 1e-12;
      };
      // candidates: box corners, lines L_i (given as a·u = b) against box sides and each other
      auto search = [&](const std::vector<std::array<double, 3>>& lines, auto objective) {
        std::array<double, 2> best_u = u0;
        double best = objective(u0);
        auto consider = [&](const std::array<double, 2>& u) {
          if(!in_box(u)) return;
          const double f = objective(u);
          if(f > best) { best = f; best_u = u; }
        };
        for(double x : {lo0, hi0})
          for(double y : {lo1, hi1}) consider({x, y});
        for(std::size_t i = 0; i < lines.size(); ++i)
        {
          const double a = lines[i][0], b = lines[i][1], r = lines[i][2];
          if(std::abs(b) > 1e-300) for(double x : {lo0, hi0}) consider({x, (r - a * x) / b});
          if(std::abs(a) > 1e-300) for(double y : {lo1, hi1}) consider({(r - b * y) / a, y});
          for(std::size_t j = i + 1; j < lines.size(); ++j)
          {
            const double a2 = lines[j][0], b2 = lines[j][1], r2 = lines[j][2];
            const double det = a * b2 - b * a2;
            if(std::abs(det) > 1e-300) consider({(r * b2 - b * r2) / det, (a * r2 - r * a2) / det});
          }
        }
        return std::make_pair(best_u, best);
      };
      // max-min: optima where two areas are equal (A_i = A_j) and a third or a box side binds
      std::vector<std::array<double, 3>> lines;
      for(std::size_t i = 0; i < rows.size(); ++i)
        for(std::size_t j = i + 1; j < rows.size(); ++j)
          lines.push_back({rows[i][0] - rows[j][0], rows[i][1] - rows[j][1], rows[j][2] - rows[i][2]});
      auto min_area = [&](const std::array<double, 2>& u) {
        double m = std::numeric_limits<double>::infinity();
        for(const auto& r : rows) m = (std::min)(m, area(r, u));
        return m;
      };
      auto [u, m] = search(lines, min_area);
      if(!(m > 0))
      {
        lines.clear();
        for(const auto& r : rows) lines.push_back({r[0], r[1], -r[2]});   // A_i = 0
        auto unfolded = [&](const std::array<double, 2>& x) {
          double sum = 0;
          for(const auto& r : rows) sum += (std::min)(0., area(r, x));
          return sum;
        };
        u = search(lines, unfolded).first;
      }
      if(u == u0) continue;
      for(std::size_t h : fan) S.corner_uv[h] = S.corner_transition[h](u);
      S.uv[v] = u;
    }
    std::size_t now = 0;
    for(std::size_t t = 0; t < F; ++t) now += folded(t);
    if(now >= folds) { if(now > folds) S = best_state; break; }
    folds = now;
  }
  return folds;
}

} // namespace internal

/// Computes the seamless parameterization of `layout` (valid, with its subdivision set).
/// `geometry` comes from make_layout_geometry() on the same mesh and index maps.
/// \param layout the quad layout
/// \param geometry the mesh's points and edge lengths
/// \param features vertices held on their layout side (feature lines)
/// \param fix_border true: border vertices are fixed by arc length; false: they slide.
/// \param np optional named parameters:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{sparse_linear_solver} a model of `SparseLinearAlgebraWithFactorTraits_d`;
///     default `Default_sparse_linear_solver`.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_input if the layout is not valid or a feature constraint does not match it.
template <class NamedParameters = parameters::Default_named_parameters>
Seamless_parameterization compute_seamless_parameterization(const Quad_layout& layout, const Layout_geometry& geometry,
                                                            const std::vector<Feature_constraint>& features = {},
                                                            bool fix_border = false,
                                                            const NamedParameters& np = parameters::default_values())
{
  const auto clock_start = std::chrono::steady_clock::now();
  if(!layout.is_valid()) internal::throw_invalid_input(layout.error());
  const internal::Triangle_complex& C = layout.complex();
  const Triangle_halfedges& HE = layout.halfedges();
  const std::size_t V = C.number_of_vertices(), F = C.number_of_faces(), none = Quad_layout::none;
  Seamless_parameterization S = internal::unsolved_parameterization(V, F);

  // constraints: features (fixed by arc length) and border sides (fixed or sliding)
  std::vector<internal::Vertex_dofs> dofs(V);
  std::vector<std::size_t> wanted_home(V, none), constraint_side(V, none);
  auto fix_on_side = [&](std::size_t side, const std::vector<std::size_t>& path, std::vector<double> length) {
    const Quad_layout::Side& s = layout.side(side);
    const auto A = layout.corner_uv(s.patch, s.index), B = layout.corner_uv(s.patch, s.index + 1);
    double total = 0;
    for(double l : length) total += l;
    double run = 0;
    for(std::size_t i = 1; i + 1 < path.size(); ++i)
    {
      run += length[i - 1];
      const double tau = total > 0 ? run / total : double(i) / double(path.size() - 1);
      const std::size_t v = path[i];
      if(layout.is_node(v)) continue;
      dofs[v].count = 0;
      dofs[v].a = {A[0] + tau * (B[0] - A[0]), A[1] + tau * (B[1] - A[1])};
      wanted_home[v] = s.patch;
      constraint_side[v] = side;
    }
  };
  auto edge_between = [&](std::size_t a, std::size_t b) {
    for(std::size_t e : C.vertex_edges[a])
      if(C.other_vertex(e, a) == b) return e;
    return none;
  };
  for(std::size_t s = 0; s < layout.number_of_sides(); ++s)
  {
    const Quad_layout::Side& side = layout.side(s);
    if(side.twin != none) continue;
    if(fix_border)
    {
      std::vector<std::size_t> path{C.face_vertices[side.halfedges.front() / 3][(side.halfedges.front() + 2) % 3]};
      std::vector<double> length;
      for(std::size_t h : side.halfedges)
      {
        path.push_back(C.face_vertices[h / 3][h % 3]);
        length.push_back(geometry.edge_length[C.face_edges[h / 3][h % 3]]);
      }
      fix_on_side(s, path, length);
    }
    else
    {
      const double W = layout.patch(side.patch).width, H = layout.patch(side.patch).height;
      for(std::size_t i = 0; i + 1 < side.halfedges.size(); ++i)
      {
        const std::size_t h = side.halfedges[i], v = C.face_vertices[h / 3][h % 3];
        internal::Vertex_dofs& d = dofs[v];
        d.count = 1;
        const bool along_u = side.index % 2 == 0;
        d.B[0] = along_u ? std::array<double, 2>{1., 0.} : std::array<double, 2>{0., 1.};
        d.a = side.index == 0 ? std::array<double, 2>{0., 0.}
            : side.index == 1 ? std::array<double, 2>{W, 0.}
            : side.index == 2 ? std::array<double, 2>{0., H}
                              : std::array<double, 2>{0., 0.};
        wanted_home[v] = side.patch;
      }
    }
  }
  for(const Feature_constraint& fc : features)
  {
    if(fc.side >= layout.number_of_sides() || fc.vertices.size() < 2)
      internal::throw_invalid_input("feature constraint on a side that does not exist");
    const Quad_layout::Side& side = layout.side(fc.side);
    const Quad_layout::Patch& P = layout.patch(side.patch);
    if(fc.vertices.front() != P.corners[side.index] || fc.vertices.back() != P.corners[(side.index + 1) % 4])
      internal::throw_invalid_input("feature constraint of side " + std::to_string(fc.side) +
                                    " does not run between the side's corners");
    std::vector<double> length;
    for(std::size_t i = 0; i + 1 < fc.vertices.size(); ++i)
    {
      const std::size_t e = edge_between(fc.vertices[i], fc.vertices[i + 1]);
      if(e == none) internal::throw_invalid_input("feature constraint: vertices " + std::to_string(fc.vertices[i]) +
                                                  " and " + std::to_string(fc.vertices[i + 1]) + " are not adjacent");
      length.push_back(geometry.edge_length[e]);
    }
    fix_on_side(fc.side, fc.vertices, length);
  }

  // transitions around every vertex, rooted at its home chart
  std::vector<std::size_t> fan;
  std::vector<Chart_transition> T;
  for(std::size_t v = 0; v < V; ++v)
  {
    if(HE.vertex_corner[v] == none) continue;
    fan.clear();
    const bool border = HE.for_each_incoming(v, [&](std::size_t h) { fan.push_back(h); });
    T.assign(1, Chart_transition());
    auto step = [&](std::size_t i, const Chart_transition& Ti) {
      const std::size_t h_next = HE.opposite[Triangle_halfedges::next(fan[i])];
      const std::size_t s = layout.halfedge_side(h_next);
      return s == none ? Ti : layout.side(s).from_twin * Ti;
    };
    for(std::size_t i = 0; i + 1 < fan.size(); ++i) T.push_back(step(i, T[i]));
    if(!border && !layout.is_node(v))
    {
      const Chart_transition loop = step(fan.size() - 1, T.back());
      if(!loop.is_identity())
        throw Quadrangulation_failure("parameterization: the transitions do not close up around vertex " + std::to_string(v));
    }
    std::size_t root = 0;
    if(wanted_home[v] != none)
    {
      root = fan.size();
      for(std::size_t i = 0; i < fan.size() && root == fan.size(); ++i)
        if(layout.face_patch(fan[i] / 3) == wanted_home[v]) root = i;
      const std::size_t twin = constraint_side[v] == none ? none : layout.side(constraint_side[v]).twin;
      if(root == fan.size() && twin != none)
      {
        // a feature vertex on the neighbour's side of its side: the constraint in that chart
        for(std::size_t i = 0; i < fan.size() && root == fan.size(); ++i)
          if(layout.face_patch(fan[i] / 3) == layout.side(twin).patch) root = i;
        if(root != fan.size()) dofs[v].a = layout.side(constraint_side[v]).from_twin.inverse()(dofs[v].a);
      }
      if(root == fan.size())
      {
        // a feature vertex on neither side of its side: leave it free, and say so
        ++S.unconstrained_feature_vertices;
        dofs[v] = internal::Vertex_dofs();
        root = 0;
      }
    }
    const Chart_transition to_root = T[root].inverse();
    S.home_patch[v] = layout.face_patch(fan[root] / 3);
    for(std::size_t i = 0; i < fan.size(); ++i) S.corner_transition[fan[i]] = T[i] * to_root;
    if(layout.is_node(v)) dofs[v].count = 0;
  }

  // nodes: fixed per face corner at their patch corner
  auto node_uv = [&](std::size_t h) {
    const std::size_t p = layout.face_patch(h / 3), v = layout.node_of(C.face_vertices[h / 3][h % 3]);
    const Quad_layout::Patch& P = layout.patch(p);
    for(int k = 0; k < 4; ++k)
      if(P.corners[k] == v) return layout.corner_uv(p, k);
    throw Quadrangulation_failure("parameterization: node " + std::to_string(v) + " is not a corner of patch " +
                                  std::to_string(p));
  };

  internal::solve_seamless_system(C, HE, geometry, dofs, [&](std::size_t v) { return layout.is_node(v); }, node_uv,
    [&](std::size_t t) {
      // two corners on one merged node: flat by construction, not a fold
      const auto& fv = C.face_vertices[t];
      bool flat = false;
      for(int a = 0; a < 3; ++a)
        flat = flat || (layout.is_node(fv[a]) && layout.is_node(fv[(a + 1) % 3]) && layout.node_of(fv[a]) == layout.node_of(fv[(a + 1) % 3]));
      return flat;
    }, S, np);
  S.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return S;
}


namespace internal {

// The neighbours of the nodes `which` of a quasi-dual atlas, put on the node's cone map: a node met
// by n quad corners spans n·90° in the charts, so neighbour y_i goes at the angle its geometric
// angle around the node takes once scaled by n·90° / (angle sum), and at its distance times the
// chart units per length (d over the mean quad side). The angles start from a flag of the
// node's first face, placed at the middle of its quadrant's half-corner. Why: when the
// separatrices reaching an extremum merge before it, the faces around it lie in one cell only
// and the transitions (rotations, known mod 360°) cannot say how many times the harmonic map
// must wind around the node; placing its ring so makes the winding the layout's. Nodes and
// constrained vertices stay; a vertex next to two such nodes goes with the first.
inline void place_node_rings(const Quasi_dual_atlas& atlas, const Layout_geometry& geometry,
                             const std::vector<unsigned char>& which, const std::vector<Vertex_dofs>& dofs,
                             Seamless_parameterization& S)
{
  const Triangle_complex& C = atlas.complex();
  const Triangle_halfedges& HE = atlas.halfedges();
  const std::size_t none = Quasi_dual_atlas::none;
  double area = 0;
  for(std::size_t t = 0; t < C.number_of_faces(); ++t)
  {
    // twice the area from the two edges at corner 0 and the cotangent there
    const double a = geometry.edge_length[C.face_edges[t][0]], b = geometry.edge_length[C.face_edges[t][1]];
    const double c0 = geometry.cotangent[t][0];
    area += 0.5 * a * b / std::sqrt(1. + c0 * c0);
  }
  const double quad_side = std::sqrt(area / static_cast<double>((std::max)(std::size_t(1), atlas.number_of_quads())));
  const double units = quad_side > 0 ? atlas.subdivision() / quad_side : 1.;
  std::vector<unsigned char> placed(C.number_of_vertices(), 0);
  std::vector<std::pair<std::size_t, std::array<double, 2>>> moved;
  std::vector<std::size_t> fan;
  for(std::size_t n = 0; n < atlas.number_of_nodes(); ++n)
  {
    if(!which[n] || atlas.node(n).on_border) continue;
    const std::size_t m = atlas.node(n).vertex;
    fan.clear();
    HE.for_each_incoming(m, [&](std::size_t h) { fan.push_back(h); });   // clockwise
    std::vector<double> gamma(fan.size());
    double total = 0;
    for(std::size_t i = 0; i < fan.size(); ++i)
    {
      gamma[i] = std::atan2(1., geometry.cotangent[fan[i] / 3][fan[i] % 3]);
      total += gamma[i];
    }
    if(!(total > 0)) continue;
    const double scale = atlas.node_valence(n) * 0.5 * CGAL_PI / total;
    // The offset: every flag at the node says where its quadrant's half-corner lies in its
    // chart (brought into the first face's chart); their circular mean against the scaled
    // geometric angles of the flags' middles.
    double sx = 0, sy = 0, alpha_f = 0;
    Chart_transition Tf;          // chart of fan[0]'s face → chart of fan[i]'s face
    for(std::size_t i = 0; i < fan.size(); ++i)
    {
      const std::size_t t = fan[i] / 3, k = fan[i] % 3;
      // the two flags of face t at the node: at e_k (next to the source, CCW half) and e_{k+1}
      for(int half = 0; half < 2; ++half)
      {
        const std::size_t fl = half == 0 ? 6 * t + 2 * k : 6 * t + 2 * ((k + 1) % 3) + 1;
        const std::size_t slot = atlas.flag_quadrant(fl);
        const int j = static_cast<int>(slot % 4);
        const int q = ((j % 2 == 1) != atlas.node(n).maximum) ? j : (j + 1) % 4;
        const int r = atlas.flag_chart_rotation(fl) - Tf.r;          // into the first face's chart
        const double target = (q + r) * 0.5 * CGAL_PI + (j == q ? 0.125 : 0.375) * CGAL_PI;
        const double geometric = -scale * (alpha_f + (half == 0 ? 0.25 : 0.75) * gamma[i]);
        sx += std::cos(target - geometric);
        sy += std::sin(target - geometric);
      }
      alpha_f += gamma[i];
      Tf = atlas.transition_into(HE.opposite[Triangle_halfedges::next(fan[i])]) * Tf;
    }
    const double phi0 = std::atan2(sy, sx);
    const std::array<double, 2> p_m = atlas.node_uv(fan[0]);
    Chart_transition T;          // chart of fan[0]'s face → chart of fan[i]'s face
    double alpha = 0;
    for(std::size_t i = 0; i < fan.size(); ++i)
    {
      const std::size_t h = fan[i], y_corner = Triangle_halfedges::prev(h);
      const std::size_t y = C.face_vertices[h / 3][y_corner % 3];
      const double phi = phi0 - scale * alpha;
      const double rho = units * geometry.edge_length[C.face_edges[h / 3][h % 3]];
      if(!atlas.is_node(y) && !placed[y] && dofs[y].count == 2)
      {
        const std::array<double, 2> x0{p_m[0] + rho * std::cos(phi), p_m[1] + rho * std::sin(phi)};
        moved.push_back({y, S.corner_transition[y_corner].inverse()(T(x0))});
        placed[y] = 1;
      }
      alpha += gamma[i];
      T = atlas.transition_into(HE.opposite[Triangle_halfedges::next(h)]) * T;
    }
  }
  for(const auto& [y, u] : moved)
  {
    S.uv[y] = u;
    HE.for_each_incoming(y, [&](std::size_t h) { S.corner_uv[h] = S.corner_transition[h](u); });
  }
}

} // namespace internal

namespace internal {

// A piece of a feature polyline put on a grid line: its vertices, the transition from each
// one's home chart into the first one's (the reference chart), and the line there: coordinate
// `axis` equals `value`, an integer (transitions translate by multiples of d, so integer lines
// are grid lines in every chart).
struct Grid_line_run
{
  std::vector<std::size_t> vertices;
  std::vector<Chart_transition> to_reference;
  std::vector<std::array<double, 2>> uv;   // in the reference chart, before the constraint
  std::vector<unsigned char> node;         // a node of the atlas: fixed already, its line the run's
  int axis = 0;
  double value = 0;
  double mean = 0;                         // of the coordinate `axis` before the constraint
};

// The transition from the home chart of w into that of v, read in a face holding the edge
// (v, w); `faces` is how many faces hold it (1 on the border, 0 when there is no such edge).
inline Chart_transition home_transition(const Triangle_complex& C, const Triangle_halfedges& HE,
                                        const Seamless_parameterization& S, std::size_t v, std::size_t w,
                                        std::size_t& faces)
{
  Chart_transition T;
  faces = 0;
  HE.for_each_incoming(v, [&](std::size_t h) {
    const std::size_t t = h / 3;
    for(std::size_t j = 0; j < 3; ++j)
      if(C.face_vertices[t][j] == w && faces++ == 0) T = S.corner_transition[h].inverse() * S.corner_transition[3 * t + j];
  });
  return T;
}

// Splits the feature polylines into runs that lie along a grid line in the harmonic map `S`:
// pieces of interior vertices joined by interior edges, cut greedily where the coordinate
// across the run spreads by more than half a grid step; a run shorter than half a step is left
// free. A node (at integer coordinates already) in a run gives it its line; the alignment term
// puts many nodes on the features. Why: the layout only roughly follows the features (the
// alignment term of the eigenproblem pulls arcs towards them, it cannot put them on them), but
// the grid lines between the layout's sides can be put on them exactly by the parameterization.
inline std::vector<Grid_line_run> feature_grid_line_runs(const Quasi_dual_atlas& atlas,
                                                         const std::vector<std::vector<std::size_t>>& polylines,
                                                         const Seamless_parameterization& S,
                                                         const std::vector<Vertex_dofs>& dofs)
{
  const Triangle_complex& C = atlas.complex();
  const Triangle_halfedges& HE = atlas.halfedges();
  const std::size_t V = C.number_of_vertices();
  const double spread = 0.75, shortest = 0.25;   // grid steps (fandisk: wider spreads fold more)
  std::vector<Grid_line_run> runs;
  auto cut = [&](const std::vector<std::size_t>& piece, const std::vector<Chart_transition>& M) {
    const std::size_t n = piece.size();
    std::vector<std::array<double, 2>> X(n);
    for(std::size_t i = 0; i < n; ++i) X[i] = M[i](S.uv[piece[i]]);
    for(std::size_t i0 = 0; i0 + 1 < n;)
    {
      std::array<std::size_t, 2> end{i0, i0};
      for(int a = 0; a < 2; ++a)
      {
        double lo = X[i0][a], hi = lo;
        while(end[a] + 1 < n && (std::max)(hi, X[end[a] + 1][a]) - (std::min)(lo, X[end[a] + 1][a]) <= spread)
        {
          ++end[a];
          lo = (std::min)(lo, X[end[a]][a]);
          hi = (std::max)(hi, X[end[a]][a]);
        }
      }
      auto length = [&](int a) { return std::abs(X[end[a]][1 - a] - X[i0][1 - a]); };
      const int a = length(0) >= length(1) ? 0 : 1;
      const std::size_t j = end[a];
      if(j == i0) { ++i0; continue; }
      if(length(a) >= shortest)
      {
        Grid_line_run r;
        r.axis = a;
        double mean = 0;
        bool through_node = false;
        for(std::size_t k = i0; k <= j; ++k)
        {
          r.vertices.push_back(piece[k]);
          r.to_reference.push_back(M[k]);
          r.uv.push_back(X[k]);
          r.node.push_back(atlas.is_node(piece[k]) ? 1 : 0);
          mean += X[k][a];
          if(r.node.back()) { through_node = true; r.value = std::round(X[k][a]); }
        }
        r.mean = mean / static_cast<double>(j - i0 + 1);
        if(!through_node) r.value = std::round(r.mean);
        runs.push_back(std::move(r));
      }
      i0 = j;
    }
  };
  for(const std::vector<std::size_t>& line : polylines)
  {
    std::vector<std::size_t> piece;
    std::vector<Chart_transition> M;   // home chart of piece[i] → home chart of piece[0]
    auto flush = [&]() {
      if(piece.size() >= 2) cut(piece, M);
      piece.clear();
      M.clear();
    };
    for(std::size_t v : line)
    {
      const bool free = v < V && HE.vertex_corner[v] != Triangle_halfedges::none &&
                        (atlas.is_node(v) ? !atlas.node(atlas.node_of(v)).on_border : dofs[v].count == 2);
      if(!free) { flush(); continue; }
      if(!piece.empty())
      {
        std::size_t faces = 0;
        const Chart_transition T = home_transition(C, HE, S, piece.back(), v, faces);
        if(faces == 2)
        {
          M.push_back(M.back() * T);
          piece.push_back(v);
          continue;
        }
        flush();
      }
      piece.push_back(v);
      M.push_back(Chart_transition());
    }
    flush();
  }
  return runs;
}

// Puts the vertices of the runs not dropped on their grid lines, longest runs first: one run
// makes a vertex slide along its line, two crossing runs fix it where they cross; a vertex
// keeps the first of two parallel lines. A run is dropped when one of its vertices has a mesh
// neighbour, other than its neighbours along the run, on the same line: two features one
// triangle apart (or a feature turning back on itself) would squash the triangles between them
// flat; so is a run with a node beside it on its line, unless the next nearest line is free.
// Returns the number of vertices constrained.
template <class IsNode>
std::size_t constrain_to_grid_lines(const Triangle_complex& C, const Triangle_halfedges& HE, const IsNode& is_node,
                                           const Seamless_parameterization& S, const std::vector<Grid_line_run>& runs,
                                           std::vector<unsigned char>& dropped, std::vector<Vertex_dofs>& dofs)
{
  typedef std::array<std::array<double, 2>, 2> Line;   // (point, direction) in the home chart
  std::vector<std::vector<Line>> taken(dofs.size());
  auto same_line = [](const Line& a, const Line& b) {
    const double cross = a[1][0] * b[1][1] - a[1][1] * b[1][0];
    const double off = (b[0][0] - a[0][0]) * a[1][1] - (b[0][1] - a[0][1]) * a[1][0];
    return std::abs(cross) < 0.5 && std::abs(off) < 1e-9;
  };
  std::vector<std::size_t> order(runs.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return runs[a].vertices.size() > runs[b].vertices.size(); });
  std::size_t constrained = 0;
  for(std::size_t r : order)
  {
    if(dropped[r]) continue;
    const Grid_line_run& run = runs[r];
    const std::size_t n = run.vertices.size();
    const bool through_node = std::find(run.node.begin(), run.node.end(), 1) != run.node.end();
    std::array<double, 2> along{0., 0.};
    along[1 - run.axis] = 1.;
    std::vector<std::pair<std::size_t, std::size_t>> position;   // (vertex, k), sorted
    for(std::size_t k = 0; k < n; ++k) position.emplace_back(run.vertices[k], k);
    std::sort(position.begin(), position.end());
    std::vector<Line> line(n);
    // whether the run on the line `value` meets a neighbour on that line
    auto conflicts = [&](double value) {
      for(std::size_t k = 0; k < n; ++k)
      {
        const Chart_transition N = run.to_reference[k].inverse();
        std::array<double, 2> p = run.uv[k];
        p[run.axis] = value;
        line[k] = {N(p), Chart_transition::rotate(N.r, along)};
      }
      for(std::size_t k = 0; k < n; ++k)
        for(std::size_t e : C.vertex_edges[run.vertices[k]])
        {
          const std::size_t v = run.vertices[k], w = C.other_vertex(e, v);
          if((k > 0 && w == run.vertices[k - 1]) || (k + 1 < n && w == run.vertices[k + 1])) continue;
          std::size_t faces = 0;
          const Chart_transition T = home_transition(C, HE, S, v, w, faces);   // home(w) → home(v)
          if(faces == 0) continue;
          auto in_v = [&](const Line& l) { return Line{T(l[0]), Chart_transition::rotate(T.r, l[1])}; };
          for(const Line& l : taken[w])
            if(same_line(line[k], in_v(l))) return true;
          const auto it = std::lower_bound(position.begin(), position.end(), std::make_pair(w, std::size_t(0)));
          if(it != position.end() && it->first == w && same_line(line[k], in_v(line[it->second]))) return true;
          if(is_node(w))
          {
            const std::array<double, 2> q = T(S.uv[w]);
            const Line& l = line[k];
            if(std::abs((q[0] - l[0][0]) * l[1][1] - (q[1] - l[0][1]) * l[1][0]) < 1e-9) return true;
          }
        }
      return false;
    };
    const bool conflict = conflicts(run.value) && (through_node || conflicts(run.value + (run.mean > run.value ? 1. : -1.)));
    if(conflict) { dropped[r] = 1; continue; }
    for(std::size_t k = 0; k < n; ++k)
    {
      const std::size_t v = run.vertices[k];
      std::vector<Line>& lines = taken[v];
      if(run.node[k] || lines.size() >= 2) continue;
      if(lines.empty())
      {
        dofs[v].count = 1;
        dofs[v].a = line[k][0];
        dofs[v].B[0] = line[k][1];
        dofs[v].untangling_slides = true;
        lines.push_back(line[k]);
        ++constrained;
        continue;
      }
      const auto& [q, e] = lines.front();
      const auto& [point, direction] = line[k];
      const double cross = e[0] * direction[1] - e[1] * direction[0];
      if(std::abs(cross) < 0.5) continue;   // parallel: the first line stays
      // where the two lines cross: q + s e on the new line
      const double s = ((point[0] - q[0]) * direction[1] - (point[1] - q[1]) * direction[0]) / cross;
      dofs[v].count = 0;
      dofs[v].a = {q[0] + s * e[0], q[1] + s * e[1]};
      lines.push_back(line[k]);
    }
  }
  return constrained;
}

} // namespace internal

/// The seamless parameterization over a quasi-dual atlas: every vertex free but the nodes, fixed
/// at their corners, and the border vertices, which slide along their border side (and stay
/// where two sides meet); `home_patch` holds quads of the atlas.
/// Folds of the harmonic map are then untangled (internal::untangle). With `place_node_rings`,
/// the neighbours of a node still folded at are first put on the node's cone map (see
/// internal::place_node_rings): where separatrices merge before their extremum the harmonic map
/// may wind around the node once too few times, which no local move repairs.
/// Vertices of `feature_polylines` (vertex paths, e.g. Feature_lines::polylines) are then put on
/// the grid line nearest to where the harmonic map put them, along runs where the map keeps them
/// within half a grid step of one line; runs next to a face left folded are let go again. The
/// extracted quads then have edges on those features.
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{sparse_linear_solver} a model of `SparseLinearAlgebraWithFactorTraits_d`;
///     default `Default_sparse_linear_solver`.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_input if the atlas is not valid.
/// \throws Quadrangulation_failure if the transitions do not close up around a vertex that is
///   not a node (an inconsistent atlas).
template <class NamedParameters = parameters::Default_named_parameters>
Seamless_parameterization compute_seamless_parameterization(const Quasi_dual_atlas& atlas, const Layout_geometry& geometry,
                                                            const std::vector<std::vector<std::size_t>>& feature_polylines,
                                                            bool place_node_rings = true,
                                                            const NamedParameters& np = parameters::default_values())
{
  const auto clock_start = std::chrono::steady_clock::now();
  if(!atlas.is_valid()) internal::throw_invalid_input(atlas.error());
  const internal::Triangle_complex& C = atlas.complex();
  const Triangle_halfedges& HE = atlas.halfedges();
  const std::size_t V = C.number_of_vertices(), F = C.number_of_faces(), none = Quasi_dual_atlas::none;
  Seamless_parameterization S = internal::unsolved_parameterization(V, F);
  std::vector<internal::Vertex_dofs> dofs(V);
  std::vector<std::size_t> fan;
  for(std::size_t v = 0; v < V; ++v)
  {
    if(HE.vertex_corner[v] == none) { dofs[v].count = 0; continue; }
    fan.clear();
    HE.for_each_incoming(v, [&](std::size_t h) { fan.push_back(h); });
    Chart_transition T;
    for(std::size_t i = 0; i < fan.size(); ++i)
    {
      S.corner_transition[fan[i]] = T;
      T = atlas.transition_into(HE.opposite[Triangle_halfedges::next(fan[i])]) * T;
    }
    const bool border = HE.opposite[fan[0]] == none;
    if(!atlas.is_node(v) && !border && !T.is_identity())
      throw Quadrangulation_failure("parameterization: the atlas's transitions do not close up around vertex " + std::to_string(v));
    S.home_patch[v] = atlas.face_quad(fan[0] / 3);
    if(atlas.is_node(v)) { dofs[v].count = 0; continue; }
    if(!border) continue;
    // a border vertex slides along the border side its two border edges lie on (in the home
    // chart, the first face's), or stays where two sides meet
    const std::size_t h0 = fan.front(), h1 = fan.back();
    const std::size_t fl0 = 6 * (h0 / 3) + 2 * (h0 % 3), fl1 = 6 * (h1 / 3) + 2 * ((h1 % 3 + 1) % 3) + 1;
    std::array<std::array<double, 2>, 2> point, direction;
    for(int i = 0; i < 2; ++i)
    {
      const std::array<double, 3>& line = atlas.border_line(i == 0 ? fl0 : fl1);
      if(line[2] == 0) throw Quadrangulation_failure("parameterization: no border side at vertex " + std::to_string(v));
      const Chart_transition back = S.corner_transition[i == 0 ? h0 : h1].inverse();
      const int axis = static_cast<int>(line[0]);
      std::array<double, 2> p{0., 0.}, q{0., 0.};
      p[axis] = q[axis] = line[1];
      q[1 - axis] = 1.;
      point[i] = back(p);
      const auto b = back(q);
      direction[i] = {b[0] - point[i][0], b[1] - point[i][1]};
    }
    const double cross = direction[0][0] * direction[1][1] - direction[0][1] * direction[1][0];
    if(std::abs(cross) < 0.5)
    {
      const double off = (point[1][0] - point[0][0]) * direction[0][1] - (point[1][1] - point[0][1]) * direction[0][0];
      if(std::abs(off) > 1e-9)
        throw Quadrangulation_failure("parameterization: two border sides meet at vertex " + std::to_string(v));
      dofs[v].count = 1;
      dofs[v].a = point[0];
      dofs[v].B[0] = direction[0];
    }
    else
    {
      // where the two lines cross: point[0] + s direction[0] on line 1
      const double s = ((point[1][0] - point[0][0]) * direction[1][1] - (point[1][1] - point[0][1]) * direction[1][0]) / cross;
      dofs[v].count = 0;
      dofs[v].a = {point[0][0] + s * direction[0][0], point[0][1] + s * direction[0][1]};
    }
  }
  auto solve = [&]() {
    internal::solve_seamless_system(C, HE, geometry, dofs, [&](std::size_t v) { return atlas.is_node(v); },
                                    [&](std::size_t h) { return atlas.node_uv(h); }, [](std::size_t) { return false; }, S, np);
  };
  solve();
  // Border corners (angle sum off π by more than 45°) that are not nodes: each is pinned to the
  // grid line nearest to where it slid, so that a grid point lands on it and the output keeps
  // the corner (a side of the layout may then bend there); not onto a node's line, nor two
  // corners of one side onto the same line.
  {
    std::vector<double> angle_sum(V, 0.);
    for(std::size_t t = 0; t < F; ++t)
      for(std::size_t k = 0; k < 3; ++k) angle_sum[C.face_vertices[t][k]] += std::atan2(1., geometry.cotangent[t][k]);
    const double d = atlas.subdivision();
    std::set<std::array<long, 4>> taken;   // home chart, side direction, side line, grid line
    bool pinned = false;
    for(std::size_t v = 0; v < V; ++v)
    {
      if(dofs[v].count != 1 || std::abs(angle_sum[v] - CGAL_PI) < 0.25 * CGAL_PI) continue;
      const int free = std::abs(dofs[v].B[0][0]) > 0.5 ? 0 : 1;   // the coordinate along the side
      const long line = std::lround(S.uv[v][free]);
      const long along = ((line % long(d)) + long(d)) % long(d);
      if(along == 0 || !taken.insert({long(S.home_patch[v]), long(free), std::lround(dofs[v].a[1 - free]), line}).second) continue;
      std::array<double, 2> u = S.uv[v];
      u[free] = double(line);
      u[1 - free] = dofs[v].a[1 - free];
      dofs[v].count = 0;
      dofs[v].a = u;
      pinned = true;
    }
    if(pinned) solve();
  }
  auto untangle = [&]() {
    if(S.flipped_faces > 0)
      S.flipped_faces = internal::untangle(C, HE, dofs, [&](std::size_t v) { return atlas.is_node(v); }, S);
  };
  // Feature lines onto grid lines. The harmonic map folds some faces anyway (the untangling's
  // work); while more faces than the free map's stay folded after the untangling, the runs at
  // them or one ring away are let go (four rounds at most); if still more than one face in a
  // thousand does, the features stay free.
  if(!feature_polylines.empty())
  {
    const std::vector<internal::Grid_line_run> runs = internal::feature_grid_line_runs(atlas, feature_polylines, S, dofs);
    if(!runs.empty())
    {
      const std::vector<internal::Vertex_dofs> free_dofs = dofs;
      untangle();
      const Seamless_parameterization free_map = S;
      std::vector<unsigned char> dropped(runs.size(), 0);
      for(int round = 0; round < 4; ++round)
      {
        dofs = free_dofs;
        S.feature_vertices_on_grid_lines =
          internal::constrain_to_grid_lines(C, HE, [&](std::size_t v) { return atlas.is_node(v); }, free_map, runs, dropped, dofs);
        solve();
        untangle();
        if(S.flipped_faces <= free_map.flipped_faces) break;
        std::vector<unsigned char> at_fold(V, 0);
        for(std::size_t t = 0; t < F; ++t)
          if(!(S.signed_area(t) > 0))
            for(std::size_t v : C.face_vertices[t])
            {
              at_fold[v] = 1;
              for(std::size_t e : C.vertex_edges[v]) at_fold[C.other_vertex(e, v)] = 1;
            }
        bool changed = false;
        for(std::size_t r = 0; r < runs.size(); ++r)
          if(!dropped[r])
            for(std::size_t v : runs[r].vertices)
              if(at_fold[v]) { dropped[r] = 1; changed = true; break; }
        if(!changed) break;
      }
      if(S.flipped_faces > free_map.flipped_faces + F / 1000)
      {
        dofs = free_dofs;
        S = free_map;
        S.feature_vertices_on_grid_lines = 0;
      }
      S.feature_runs = runs.size();
      S.feature_runs_dropped = static_cast<std::size_t>(std::count(dropped.begin(), dropped.end(), 1));
    }
  }
  untangle();
  if(place_node_rings && S.flipped_faces > 0)
  {
    // nodes still folded at: the map winds around them the wrong number of times, which no
    // local move repairs; their rings go onto the cone map, then the untangling runs again
    std::vector<unsigned char> bad(atlas.number_of_nodes(), 0);
    std::size_t bad_count = 0;
    for(std::size_t n = 0; n < atlas.number_of_nodes(); ++n)
    {
      HE.for_each_incoming(atlas.node(n).vertex, [&](std::size_t h) { bad[n] = bad[n] || !(S.signed_area(h / 3) > 0); });
      bad_count += bad[n];
    }
    if(bad_count > 0)
    {
      const Seamless_parameterization before = S;   // kept if the placement does not help
      internal::place_node_rings(atlas, geometry, bad, dofs, S);
      S.flipped_faces = 0;
      for(std::size_t t = 0; t < F; ++t) S.flipped_faces += !(S.signed_area(t) > 0);
      untangle();
      if(S.flipped_faces > before.flipped_faces) S = before;
    }
  }
  S.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return S;
}

/// The same without feature lines.
template <class NamedParameters = parameters::Default_named_parameters>
Seamless_parameterization compute_seamless_parameterization(const Quasi_dual_atlas& atlas, const Layout_geometry& geometry,
                                                            bool place_node_rings = true,
                                                            const NamedParameters& np = parameters::default_values())
{
  return compute_seamless_parameterization(atlas, geometry, std::vector<std::vector<std::size_t>>(), place_node_rings, np);
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
