// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 6: pure-quad extraction (ALGORITHMS.md §6.1). Patch p's chart is the integer rectangle
// [0, W_p] × [0, H_p]; its grid points are located among the triangles of p and of the
// neighbours across its sides (mapped by the side transitions), and placed on the surface by
// barycentric interpolation. One output vertex per node, per side sample (computed once, from
// one of the two glued sides) and per interior sample, so neighbouring patches share their
// border vertices: the quad mesh is conforming and watertight by construction.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_QUAD_EXTRACTION_H
#define CGAL_SPECTRAL_QUADRANGULATION_QUAD_EXTRACTION_H

#include <CGAL/Spectral_quadrangulation/Quad_layout.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/internal/Closest_points.h>
#include <CGAL/Spectral_quadrangulation/internal/run_all.h>
#include <CGAL/Spectral_quadrangulation/parameterization.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <type_traits>
#include <map>
#include <set>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// The extracted quad mesh as a soup, with where each piece came from.
struct Quad_soup
{
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::size_t, 4>> quads;   // counter-clockwise, as the input's faces
  std::vector<std::size_t> quad_patch;             // layout patch of each quad
  std::vector<std::size_t> node_point;             // output point of each layout node (layout.nodes() order)
  /// Output points along each layout side, from its first corner to its last.
  std::vector<std::vector<std::size_t>> side_points;
  /// From an atlas: the line of `side_points` along side j of each quad (either way round).
  std::vector<std::array<std::size_t, 4>> quad_side_lines;
  /// For an atlas with an even subdivision: output points from each quad's centre to each of its
  /// corners (the primal complex's arcs); empty otherwise.
  std::vector<std::vector<std::size_t>> diagonal_points;
  /// Grid points found in no triangle (placed on the nearest one); 0 on a valid parameterization.
  std::size_t unlocated_samples = 0;
  /// The input surface's normal at each quad (by relax_quad_soup(); empty before): a quad facing
  /// against it is inverted, whatever its corners.
  std::vector<std::array<double, 3>> quad_normal;
  double seconds = 0;
};

namespace internal {

// Barycentric coordinates of x in triangle (a, b, c) of a chart.
inline std::array<double, 3> barycentric(const std::array<double, 2>& a, const std::array<double, 2>& b,
                                         const std::array<double, 2>& c, const std::array<double, 2>& x)
{
  const double d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  if(!(std::abs(d) > 0)) return {-1., -1., -1.};
  const double l1 = ((x[0] - a[0]) * (c[1] - a[1]) - (x[1] - a[1]) * (c[0] - a[0])) / d;
  const double l2 = ((b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0])) / d;
  return {1. - l1 - l2, l1, l2};
}

} // namespace internal

/// Extracts the quads of `layout` (with its subdivision) from the parameterization `uv`;
/// `geometry.point` gives the vertex positions. The soup is valid when `uv` has no flipped face.
inline Quad_soup extract_quad_soup(const Quad_layout& layout, const Seamless_parameterization& uv,
                                   const Layout_geometry& geometry)
{
  const auto clock_start = std::chrono::steady_clock::now();
  if(!layout.is_valid()) internal::throw_invalid_input(layout.error());
  const internal::Triangle_complex& C = layout.complex();
  const std::size_t none = Quad_layout::none;
  if(geometry.point.size() != C.number_of_vertices())
    internal::throw_invalid_input("quad extraction needs vertex positions (an intrinsic metric has none)");
  Quad_soup Q;

  // output points: nodes, then side samples of canonical sides, then patch interiors
  std::vector<std::size_t> node_id(C.number_of_vertices(), none);
  for(std::size_t v : layout.nodes())
  {
    node_id[v] = Q.points.size();
    Q.node_point.push_back(Q.points.size());
    Q.points.push_back(geometry.point[v]);
  }
  const std::size_t S = layout.number_of_sides(), P = layout.number_of_patches();
  auto side_count = [&](std::size_t s) { return layout.chain_count(layout.side(s).chain); };
  auto canonical = [&](std::size_t s) { const std::size_t t = layout.side(s).twin; return t != none && t < s ? t : s; };
  std::vector<std::size_t> side_offset(S, none), interior_offset(P, none);
  for(std::size_t s = 0; s < S; ++s)
    if(canonical(s) == s)
    {
      side_offset[s] = Q.points.size();
      Q.points.resize(Q.points.size() + static_cast<std::size_t>(side_count(s) - 1));
    }
  for(std::size_t p = 0; p < P; ++p)
  {
    interior_offset[p] = Q.points.size();
    const auto& pa = layout.patch(p);
    Q.points.resize(Q.points.size() + static_cast<std::size_t>((pa.width - 1) * (pa.height - 1)));
  }

  // the output point of grid point (i, j) of patch p, and whether p computes it
  auto grid_point = [&](std::size_t p, int i, int j, bool& owned) -> std::size_t {
    const Quad_layout::Patch& pa = layout.patch(p);
    const int W = pa.width, H = pa.height;
    owned = false;
    if((i == 0 || i == W) && (j == 0 || j == H))
      return node_id[pa.corners[i == 0 ? (j == 0 ? 0 : 3) : (j == 0 ? 1 : 2)]];
    int side, k;
    if(j == 0) { side = 0; k = i; }
    else if(i == W) { side = 1; k = j; }
    else if(j == H) { side = 2; k = W - i; }
    else if(i == 0) { side = 3; k = H - j; }
    else
    {
      owned = true;
      return interior_offset[p] + static_cast<std::size_t>((j - 1) * (W - 1) + (i - 1));
    }
    const std::size_t s = pa.sides[side], c = canonical(s);
    const int n = side_count(s);
    owned = c == s;
    return side_offset[c] + static_cast<std::size_t>((c == s ? k : n - k) - 1);
  };

  Q.side_points.assign(S, {});
  for(std::size_t s = 0; s < S; ++s)
  {
    const Quad_layout::Side& side = layout.side(s);
    const Quad_layout::Patch& pa = layout.patch(side.patch);
    const std::size_t c = canonical(s);
    const int n = side_count(s);
    Q.side_points[s].push_back(node_id[pa.corners[side.index]]);
    for(int k = 1; k < n; ++k) Q.side_points[s].push_back(side_offset[c] + static_cast<std::size_t>((c == s ? k : n - k) - 1));
    Q.side_points[s].push_back(node_id[pa.corners[(side.index + 1) % 4]]);
  }

  // per patch: candidate triangles in its chart, bucketed by unit cell, then its grid points
  struct Candidate { std::size_t face; std::array<std::array<double, 2>, 3> uv; };
  std::vector<Candidate> candidates;
  std::vector<std::vector<std::size_t>> bucket;
  for(std::size_t p = 0; p < P; ++p)
  {
    const Quad_layout::Patch& pa = layout.patch(p);
    const int W = pa.width, H = pa.height;
    candidates.clear();
    auto add = [&](std::size_t t, const Chart_transition* phi) {
      Candidate c{t, {}};
      double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
      for(int k = 0; k < 3; ++k)
      {
        c.uv[k] = phi ? (*phi)(uv.corner_uv[3 * t + k]) : uv.corner_uv[3 * t + k];
        for(int d = 0; d < 2; ++d) { lo[d] = (std::min)(lo[d], c.uv[k][d]); hi[d] = (std::max)(hi[d], c.uv[k][d]); }
      }
      const double eps = 1e-9;
      if(hi[0] < -eps || hi[1] < -eps || lo[0] > W + eps || lo[1] > H + eps) return;
      candidates.push_back(c);
    };
    for(std::size_t t : pa.faces) add(t, nullptr);
    for(int a = 0; a < 4; ++a)
    {
      const Quad_layout::Side& side = layout.side(pa.sides[a]);
      if(side.twin == none) continue;
      for(std::size_t t : layout.patch(layout.side(side.twin).patch).faces) add(t, &side.from_twin);
    }
    bucket.assign(static_cast<std::size_t>(W * H), {});
    for(std::size_t c = 0; c < candidates.size(); ++c)
    {
      double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
      for(const auto& x : candidates[c].uv)
        for(int d = 0; d < 2; ++d) { lo[d] = (std::min)(lo[d], x[d]); hi[d] = (std::max)(hi[d], x[d]); }
      const int i0 = (std::max)(0, static_cast<int>(std::floor(lo[0] - 1e-9))), i1 = (std::min)(W - 1, static_cast<int>(std::floor(hi[0] + 1e-9)));
      const int j0 = (std::max)(0, static_cast<int>(std::floor(lo[1] - 1e-9))), j1 = (std::min)(H - 1, static_cast<int>(std::floor(hi[1] + 1e-9)));
      for(int j = j0; j <= j1; ++j)
        for(int i = i0; i <= i1; ++i) bucket[static_cast<std::size_t>(j * W + i)].push_back(c);
    }
    auto place = [&](const std::array<double, 2>& g, int gi, int gj) {
      std::size_t best = none;
      double best_score = -std::numeric_limits<double>::infinity();
      std::array<double, 3> best_beta{};
      auto test = [&](std::size_t c) {
        const auto& x = candidates[c].uv;
        const auto beta = internal::barycentric(x[0], x[1], x[2], g);
        const double score = (std::min)({beta[0], beta[1], beta[2]});
        if(score > best_score) { best_score = score; best = c; best_beta = beta; }
      };
      for(int j = (std::max)(0, gj - 1); j <= (std::min)(H - 1, gj); ++j)
        for(int i = (std::max)(0, gi - 1); i <= (std::min)(W - 1, gi); ++i)
          for(std::size_t c : bucket[static_cast<std::size_t>(j * W + i)]) test(c);
      if(best_score < -1e-9)
      {
        ++Q.unlocated_samples;
        for(std::size_t c = 0; c < candidates.size(); ++c) test(c);
      }
      std::array<double, 3> out{{0., 0., 0.}};
      if(best == none) return out;
      double sum = 0;
      for(double& b : best_beta) { b = (std::max)(b, 0.); sum += b; }
      for(int k = 0; k < 3; ++k)
      {
        const auto& x = geometry.point[C.face_vertices[candidates[best].face][k]];
        for(int d = 0; d < 3; ++d) out[d] += best_beta[k] / sum * x[d];
      }
      return out;
    };
    for(int j = 0; j <= H; ++j)
      for(int i = 0; i <= W; ++i)
      {
        bool owned;
        const std::size_t id = grid_point(p, i, j, owned);
        if(owned) Q.points[id] = place({double(i), double(j)}, i, j);
      }
    for(int j = 0; j < H; ++j)
      for(int i = 0; i < W; ++i)
      {
        bool owned;
        Q.quads.push_back({grid_point(p, i, j, owned), grid_point(p, i + 1, j, owned), grid_point(p, i + 1, j + 1, owned),
                           grid_point(p, i, j + 1, owned)});
        Q.quad_patch.push_back(p);
      }
  }
  Q.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return Q;
}

namespace internal {

// The soup's border points onto the input border, in order. Each is first put at the closest
// point of the input border; the points between two consecutive layout nodes of a soup border
// loop are then spread at equal arc length along the input border between the nodes' places,
// the input border's sharp corners there each taking the nearest of them.
// Why: a fold of the map along the border (sliding border vertices are not kept in order) made
// the projected points go back and forth, and the quads then missed a strip of the surface
// along the border (face.off: 14 % Hausdorff distance).
inline void place_border_points(Quad_soup& S, const Triangle_complex& C, const Layout_geometry& geometry)
{
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  const std::size_t N = S.points.size();
  // the input border as loops of directed edges (their face on the left), with arc lengths
  std::vector<std::size_t> next_vertex(geometry.point.size(), none);
  for(std::size_t e = 0; e < C.number_of_edges(); ++e)
  {
    if(C.edge_faces[e][1] != no_cell) continue;
    std::size_t a = C.edge_vertices[e][0], b = C.edge_vertices[e][1];
    const auto& fv = C.face_vertices[C.edge_faces[e][0]];
    for(int i = 0; i < 3; ++i)
      if(fv[i] == b && fv[(i + 1) % 3] == a) std::swap(a, b);   // the face runs b → a: its border runs a → b
    next_vertex[a] = b;
  }
  struct Loop
  {
    std::vector<std::size_t> vertex;
    std::vector<double> arc;      // arc length at each vertex
    std::vector<double> corner;   // arc lengths of the sharp corners (turn > 45°), increasing
    std::vector<char> convex;     // whether each corner turns towards the surface (a left turn)
    double length = 0;
  };
  std::vector<Loop> loops;
  std::vector<unsigned char> seen(geometry.point.size(), 0);
  auto distance = [](const std::array<double, 3>& x, const std::array<double, 3>& y) {
    return std::sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + (x[2] - y[2]) * (x[2] - y[2]));
  };
  for(std::size_t v = 0; v < next_vertex.size(); ++v)
  {
    if(next_vertex[v] == none || seen[v]) continue;
    Loop L;
    for(std::size_t w = v; w != none && !seen[w]; w = next_vertex[w])
    {
      seen[w] = 1;
      L.vertex.push_back(w);
      L.arc.push_back(L.length);
      if(next_vertex[w] != none) L.length += distance(geometry.point[w], geometry.point[next_vertex[w]]);
    }
    const std::size_t m = L.vertex.size();
    // the turn at vertex i between the chords from k steps before and to k steps after it
    auto turns_over = [&](std::size_t i, std::size_t k, double angle) {
      const auto& p = geometry.point[L.vertex[(i + m - k % m) % m]];
      const auto& x = geometry.point[L.vertex[i]];
      const auto& q = geometry.point[L.vertex[(i + k) % m]];
      double dot = 0, a2 = 0, b2 = 0;
      for(int c = 0; c < 3; ++c)
      {
        dot += (x[c] - p[c]) * (q[c] - x[c]);
        a2 += (x[c] - p[c]) * (x[c] - p[c]);
        b2 += (q[c] - x[c]) * (q[c] - x[c]);
      }
      return a2 > 0 && b2 > 0 && dot < std::cos(angle) * std::sqrt(a2 * b2);
    };
    // whether the border turns towards the surface at vertex i (about the normal of its faces)
    auto turns_left = [&](std::size_t i, std::size_t k) {
      const std::size_t v = L.vertex[i];
      const auto& p = geometry.point[L.vertex[(i + m - k % m) % m]];
      const auto& x = geometry.point[v];
      const auto& q = geometry.point[L.vertex[(i + k) % m]];
      std::array<double, 3> n{0., 0., 0.};
      for(std::size_t f : C.vertex_faces[v])
      {
        const auto& a = geometry.point[C.face_vertices[f][0]];
        const auto& b = geometry.point[C.face_vertices[f][1]];
        const auto& c = geometry.point[C.face_vertices[f][2]];
        for(int j = 0; j < 3; ++j)
        {
          const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
          n[j] += (b[j1] - a[j1]) * (c[j2] - a[j2]) - (b[j2] - a[j2]) * (c[j1] - a[j1]);
        }
      }
      double turn = 0;
      for(int j = 0; j < 3; ++j)
      {
        const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
        turn += n[j] * ((x[j1] - p[j1]) * (q[j2] - x[j2]) - (x[j2] - p[j2]) * (q[j1] - x[j1]));
      }
      return turn > 0;
    };
    // a sharp turn that the chords two and three steps away see too: not a tooth of a jagged
    // border (a hemisphere cut along its mesh edges has hundreds, which took all the points
    // next to a node, leaving one edge for the rest of the side)
    for(std::size_t i = 0; i < m && m > 2; ++i)
      if(turns_over(i, 1, CGAL_PI / 4) && (m < 8 || (turns_over(i, 2, CGAL_PI / 6) && turns_over(i, 3, CGAL_PI / 6))))
      {
        L.corner.push_back(L.arc[i]);
        L.convex.push_back(turns_left(i, m < 8 ? 1 : 2));
      }
    if(L.length > 0) loops.push_back(std::move(L));
  }
  if(loops.empty()) return;
  auto point_at = [&](const Loop& L, double t) {
    t = std::fmod(t, L.length);
    if(t < 0) t += L.length;
    const std::size_t i = std::size_t(std::upper_bound(L.arc.begin(), L.arc.end(), t) - L.arc.begin()) - 1;
    const auto& x = geometry.point[L.vertex[i]];
    const auto& y = geometry.point[L.vertex[(i + 1) % L.vertex.size()]];
    const double l = (i + 1 < L.arc.size() ? L.arc[i + 1] : L.length) - L.arc[i];
    const double u = l > 0 ? (t - L.arc[i]) / l : 0.;
    return std::array<double, 3>{x[0] + u * (y[0] - x[0]), x[1] + u * (y[1] - x[1]), x[2] + u * (y[2] - x[2])};
  };
  struct Place
  {
    std::size_t loop = 0;
    double t = 0;   // arc length along it
  };
  auto closest_place = [&](const std::array<double, 3>& x) {
    Place best;
    double best_d = std::numeric_limits<double>::infinity();
    for(std::size_t l = 0; l < loops.size(); ++l)
    {
      const Loop& L = loops[l];
      for(std::size_t i = 0; i < L.vertex.size(); ++i)
      {
        const auto& a = geometry.point[L.vertex[i]];
        const auto& b = geometry.point[L.vertex[(i + 1) % L.vertex.size()]];
        double uu = 0, uw = 0;
        for(int c = 0; c < 3; ++c)
        {
          uu += (b[c] - a[c]) * (b[c] - a[c]);
          uw += (b[c] - a[c]) * (x[c] - a[c]);
        }
        const double u = uu > 0 ? (std::min)(1., (std::max)(0., uw / uu)) : 0.;
        double dd = 0;
        for(int c = 0; c < 3; ++c) dd += (a[c] + u * (b[c] - a[c]) - x[c]) * (a[c] + u * (b[c] - a[c]) - x[c]);
        if(dd < best_d)
        {
          best_d = dd;
          best.loop = l;
          best.t = L.arc[i] + u * std::sqrt(uu);
        }
      }
    }
    return best;
  };

  // the soup's border loops, directed with their quad on the left (as the input's)
  std::map<std::pair<std::size_t, std::size_t>, int> uses;
  for(const auto& q : S.quads)
    for(int a = 0; a < 4; ++a) ++uses[std::minmax(q[a], q[(a + 1) % 4])];
  std::vector<std::size_t> soup_next(N, none);
  for(const auto& q : S.quads)
    for(int a = 0; a < 4; ++a)
      if(uses[std::minmax(q[a], q[(a + 1) % 4])] == 1) soup_next[q[a]] = q[(a + 1) % 4];
  std::vector<unsigned char> is_node(N, 0), done(N, 0);
  std::vector<unsigned> quads_at(N, 0);
  for(const auto& q : S.quads)
    for(std::size_t g : q) ++quads_at[g];
  for(std::size_t g : S.node_point)
    if(g < N) is_node[g] = 1;
  for(std::size_t start = 0; start < N; ++start)
  {
    if(soup_next[start] == none || done[start]) continue;
    std::vector<std::size_t> ring;
    for(std::size_t g = start; g != none && !done[g]; g = soup_next[g])
    {
      done[g] = 1;
      ring.push_back(g);
    }
    std::vector<Place> place(ring.size());
    std::vector<std::array<double, 3>> extracted(ring.size());
    for(std::size_t i = 0; i < ring.size(); ++i)
    {
      extracted[i] = S.points[ring[i]];
      place[i] = closest_place(S.points[ring[i]]);
      S.points[ring[i]] = point_at(loops[place[i].loop], place[i].t);
    }
    std::vector<std::size_t> anchors;
    for(std::size_t i = 0; i < ring.size(); ++i)
      if(is_node[ring[i]]) anchors.push_back(i);
    if(anchors.empty()) anchors.push_back(0);
    const std::size_t R = ring.size();
    // a node whose closest place is not between those of the nodes before and after it on the
    // ring (a maximum moved onto the border sits off it, and its closest place may fall beyond
    // its neighbour: the ring then folds there and the quads between fold with it) goes between
    // them, as far along as it is along the ring; of two such neighbours the one farther off the
    // border moves (the random fields of atlas/fine_random_fields_with_border: five quads folded
    // at a square's corner). Not when most nodes are out of order (a ring against its loop).
    if(anchors.size() >= 3)
    {
      const std::size_t A = anchors.size();
      auto forward = [&](const Loop& L, double a, double b) {
        const double g = std::fmod(b - a, L.length);
        return g < 0 ? g + L.length : g;
      };
      std::vector<char> out_of_order(A, 0);
      std::vector<double> off(A, 0);
      std::size_t count = 0;
      for(std::size_t a = 0; a < A; ++a)
      {
        const std::size_t p = anchors[(a + A - 1) % A], i = anchors[a], n = anchors[(a + 1) % A];
        if(place[p].loop != place[i].loop || place[n].loop != place[i].loop) continue;
        const Loop& L = loops[place[i].loop];
        const double through = forward(L, place[p].t, place[i].t) + forward(L, place[i].t, place[n].t);
        out_of_order[a] = through > forward(L, place[p].t, place[n].t) + 1e-9 * L.length;
        off[a] = distance(extracted[i], S.points[ring[i]]);
        count += out_of_order[a];
      }
      if(2 * count < A)
        for(std::size_t a = 0; a < A; ++a)
        {
          const std::size_t ap = (a + A - 1) % A, an = (a + 1) % A;
          if(!out_of_order[a] || (out_of_order[ap] && off[ap] > off[a]) || (out_of_order[an] && off[an] >= off[a])) continue;
          const std::size_t p = anchors[ap], i = anchors[a], n = anchors[an];
          const Loop& L = loops[place[i].loop];
          const double steps = double((i + R - p) % R), all = double((n + R - p) % R);
          place[i].t = place[p].t + forward(L, place[p].t, place[n].t) * steps / all;
          S.points[ring[i]] = point_at(L, place[i].t);
          out_of_order[a] = 0;
        }
    }
    // a node of one quad (a convex corner of the layout) moves onto the nearest sharp corner of
    // the border no farther than its farther neighbour on the border: left in the side next to
    // the node, the corner bends it and the node's corner is 180° (a node three steps from a
    // square's corner made such a quad; the random fields of atlas/fine_random_fields_with_border:
    // 17 inverted quads → 14)
    auto arc_gap = [&](const Loop& L, double a, double b) {
      const double g = std::fmod(std::abs(a - b), L.length);
      return (std::min)(g, L.length - g);
    };
    auto on_arc = [&](const Loop& L, double c, double a, double b) {   // c on the shorter arc from a to b
      return arc_gap(L, c, a) + arc_gap(L, c, b) <= arc_gap(L, a, b) * (1 + 1e-9) + 1e-12 * L.length;
    };
    for(std::size_t i : anchors)
    {
      if(R < 3 || !is_node[ring[i]] || quads_at[ring[i]] != 1) continue;
      const Place& before = place[(i + R - 1) % R];
      const Place& after = place[(i + 1) % R];
      const Loop& L = loops[place[i].loop];
      if(before.loop != place[i].loop || after.loop != place[i].loop) continue;
      const double reach = (std::max)(arc_gap(L, place[i].t, before.t), arc_gap(L, place[i].t, after.t));
      double nearest = reach * (1 + 1e-9);
      const double t = place[i].t;
      for(double c : L.corner)
        if(arc_gap(L, c, t) < nearest) { nearest = arc_gap(L, c, t); place[i].t = c; }
      // none that near: the only corner between the node's neighbour nodes, if it is convex and
      // within three points of the node (a node two points from a square's corner made a quad of
      // three points on one line, which no move opens; not onto the concave corners of holes:
      // mech-holes-shark, two more quads inverted)
      if(place[i].t == t)
      {
        std::size_t corners = 0;
        double onto = t;
        for(std::size_t step : {R - 1, std::size_t(1)})
        {
          std::size_t j = i, within = i, k = 0;
          for(std::size_t next = (i + step) % R; next != i && place[next].loop == place[i].loop; next = (next + step) % R)
          {
            j = next;
            if(++k <= 3) within = j;
            if(is_node[ring[j]]) break;
          }
          for(std::size_t c = 0; c < L.corner.size(); ++c)
            if(j != i && on_arc(L, L.corner[c], t, place[j].t))
            {
              ++corners;
              if(L.convex[c] && on_arc(L, L.corner[c], t, place[within].t)) onto = L.corner[c];
            }
        }
        if(corners == 1) place[i].t = onto;
      }
      S.points[ring[i]] = point_at(L, place[i].t);
    }
    // nodes that land on one place (points beyond a convex corner of the input border all have
    // its vertex as closest point) would squeeze the points between them into it: beetle had
    // two nodes and the two points between them at one corner, three border edges of length 0.
    // Such a node is no anchor: it is spread with the points between its neighbours.
    if(anchors.size() > 1)
    {
      std::vector<std::size_t> kept{anchors[0]};
      for(std::size_t a = 1; a <= anchors.size(); ++a)
      {
        const std::size_t i0 = kept.back(), i1 = anchors[a % anchors.size()];
        if(a == anchors.size() && kept.size() == 1) break;   // the first node is kept anyway
        const std::size_t between = (i1 + R - i0) % R;   // edges from i0 to i1 along the ring
        const bool same_loop = place[i0].loop == place[i1].loop;
        const Loop& L = loops[place[i0].loop];
        const bool squeezed =
          same_loop && arc_gap(L, place[i0].t, place[i1].t) < 0.05 * double(between) * L.length / double(R);
        if(a == anchors.size())
        {
          if(squeezed) kept.pop_back();   // the last kept node squeezed against the first
        }
        else if(!squeezed)
          kept.push_back(i1);
      }
      anchors.swap(kept);
    }
    // the soup's ring and the input's loop run the same way (their faces on the left) when the
    // closest places of all its points go once round one loop in order (no point behind the one
    // before it: their forward gaps add up to the loop once; a fold or a ring run the other way
    // adds a whole loop per step back); each gap is then spread forward. The shorter way between
    // two nodes sent the points of a gap over half the loop back over the other gap's (a small
    // hole with two nodes had no area left; CGAL's blob 14.6 % → 2.6 % of the diagonal,
    // tetra_intersected_by_triangle 13.4 % → 4.3 %); a ring with a fold keeps the shorter way.
    bool in_order = anchors.size() > 1;
    {
      double around = 0;
      const std::size_t loop = place[0].loop;
      const double length = loops[loop].length;
      for(std::size_t i = 0; i < R && in_order; ++i)
      {
        const Place &p0 = place[i], &p1 = place[(i + 1) % R];
        if(p0.loop != loop || p1.loop != loop) in_order = false;
        else around += std::fmod(std::fmod(p1.t - p0.t, length) + length, length);
      }
      in_order = in_order && std::abs(around - length) < 1e-9 * length;
    }
    for(std::size_t a = 0; a < anchors.size(); ++a)
    {
      const std::size_t i0 = anchors[a], i1 = anchors[(a + 1) % anchors.size()];
      const std::size_t count = (i1 + R - i0 - 1) % R;   // points strictly between (all others for one anchor)
      if(count == 0 || place[i0].loop != place[i1].loop) continue;
      const Loop& L = loops[place[i0].loop];
      // forward when in order, else the shorter way between the two nodes (nodes out of order,
      // at a fold, stay local); the whole loop for a single node
      double span = place[i1].t - place[i0].t;
      if(anchors.size() == 1) span = L.length;
      else if(in_order) span = std::fmod(std::fmod(span, L.length) + L.length, L.length);
      else if(span > 0.5 * L.length) span -= L.length;
      else if(span < -0.5 * L.length) span += L.length;
      // evenly spread, but the border's sharp corners between the two nodes each take the
      // nearest point (in order), the others spread evenly between those fixed
      const double length = std::abs(span), sign = span >= 0 ? 1. : -1.;
      std::vector<double> u(count + 2, -1.);
      u[0] = 0;
      u[count + 1] = length;
      std::vector<double> inside;   // the corners' distances from the first node, along the way
      for(double c : L.corner)
      {
        double w = std::fmod(sign * (c - place[i0].t), L.length);
        if(w < 0) w += L.length;
        if(w > 1e-9 * L.length && w < length - 1e-9 * L.length) inside.push_back(w);   // not on a node
      }
      std::sort(inside.begin(), inside.end());
      std::size_t last = 0;
      for(double w : inside)
      {
        // a corner nearest a node still takes the point next to it: cutting the corner is worse
        if(last + 1 > count) break;
        const std::size_t k = (std::min)(count, (std::max)(last + 1, std::size_t(std::lround(w / length * double(count + 1)))));
        u[k] = w;
        last = k;
      }
      for(std::size_t k = 1, fixed = 0; k <= count + 1; ++k)   // the gaps filled linearly
      {
        if(u[k] < 0) continue;
        for(std::size_t j = fixed + 1; j < k; ++j) u[j] = u[fixed] + (u[k] - u[fixed]) * double(j - fixed) / double(k - fixed);
        fixed = k;
      }
      for(std::size_t k = 1; k <= count; ++k) S.points[ring[(i0 + k) % R]] = point_at(L, place[i0].t + sign * u[k]);
    }
    // the points of a gap whose nodes are on two input loops (a ring round two small holes the
    // layout did not tell apart: elephant-with-holes) kept their closest places, and those
    // beyond one convex corner met there: such a point keeps where the extraction put it (on
    // the surface, off its border) rather than be a second point at one place
    for(std::size_t i = 0; i < R; ++i)
    {
      const std::size_t before = (i + R - 1) % R, after = (i + 1) % R;
      if(is_node[ring[i]] || R < 3) continue;
      const double scale = distance(extracted[before], extracted[after]);
      if(distance(S.points[ring[i]], S.points[ring[before]]) <= 1e-9 * scale ||
         distance(S.points[ring[i]], S.points[ring[after]]) <= 1e-9 * scale)
        S.points[ring[i]] = extracted[i];
    }
  }
}

} // namespace internal

/// Extracts the quads of a quasi-dual atlas from its parameterization: the integer grid of every
/// quad's chart [0, d]², each grid point located in the triangle that covers it. A triangle's
/// chart may reach past its quad's square (empty cells have none of their own): its points are
/// named by walking from the quad's centre across the sides they lie beyond. Nodes, side points
/// and interior points get one output point each, so the quad mesh is the atlas's layout
/// subdivided d × d, conforming and closed by construction; `side_points` holds every quad side once. Points
/// no triangle covers get the mean of their neighbours' positions; points on the soup's border
/// go to the closest point of the input border.
/// With `counts` (per quad: the grid's columns along sides 0 and 2, rows along sides 1 and 3, the
/// same on glued sides, see chain_counts()), quad k's grid is n_u × n_v instead: its points are
/// (i d / n_u, j d / n_v) of the chart, each located in the triangles over the quads a triangle
/// reaches (walks from its centroid to its corners and edge midpoints); no primal arcs then.
inline Quad_soup extract_quad_soup(const Quasi_dual_atlas& atlas, const Seamless_parameterization& uv,
                                   const Layout_geometry& geometry,
                                   const std::vector<std::array<int, 2>>* counts = nullptr)
{
  const auto clock_start = std::chrono::steady_clock::now();
  if(!atlas.is_valid()) internal::throw_invalid_input(atlas.error());
  if(geometry.point.empty()) internal::throw_invalid_input("quad extraction needs the vertex positions");
  const std::size_t none = Quasi_dual_atlas::none, Q = atlas.number_of_quads();
  const int d = atlas.subdivision();
  if(counts && counts->size() != Q) internal::throw_invalid_input("extract_quad_soup: one count pair a quad is needed");
  // quad k's grid: n_u(k) × n_v(k) cells, its points (i, j) at (i d / n_u, j d / n_v) of the chart
  auto n_u = [&](std::size_t k) { return counts ? (*counts)[k][0] : d; };
  auto n_v = [&](std::size_t k) { return counts ? (*counts)[k][1] : d; };
  std::vector<std::size_t> offset(Q + 1, 0);
  for(std::size_t k = 0; k < Q; ++k)
  {
    if(n_u(k) < 1 || n_v(k) < 1) internal::throw_invalid_input("extract_quad_soup: the counts must be at least 1");
    offset[k + 1] = offset[k] + std::size_t(n_u(k) + 1) * std::size_t(n_v(k) + 1);
  }
  auto key = [&](std::size_t k, long i, long j) {
    return offset[k] + static_cast<std::size_t>(j) * std::size_t(n_u(k) + 1) + static_cast<std::size_t>(i);
  };
  // the grid point of quad k at chart point x (on the grid)
  auto key_at = [&](std::size_t k, const std::array<double, 2>& x) {
    return key(k, std::lround(x[0] * n_u(k) / d), std::lround(x[1] * n_v(k) / d));
  };
  auto side_count = [&](std::size_t k, int j) { return j % 2 == 0 ? n_u(k) : n_v(k); };
  Quad_soup S;
  std::vector<std::size_t> id(offset[Q], none);
  std::size_t next = 0;
  S.node_point.resize(atlas.number_of_nodes());
  for(std::size_t n = 0; n < atlas.number_of_nodes(); ++n) S.node_point[n] = next++;
  for(std::size_t k = 0; k < Q; ++k)
    for(int j = 0; j < 4; ++j)
    {
      const auto c = atlas.corner_uv(j);
      id[key_at(k, c)] = S.node_point[atlas.quad(k).corners[j]];
    }
  for(std::size_t k = 0; k < Q; ++k)
    for(int j = 0; j < 4; ++j)
    {
      const auto c = atlas.corner_uv(j);
      const auto dir = Chart_transition::rotate(j, {1., 0.});
      const Quasi_dual_atlas::Quad& q = atlas.quad(k);
      const Chart_transition to_neighbor = q.from_neighbor[j].inverse();
      const int n = side_count(k, j);
      const double step = double(d) / n;
      for(int s = 1; s < n; ++s)
      {
        const std::array<double, 2> x{c[0] + s * step * dir[0], c[1] + s * step * dir[1]};
        std::size_t& mine = id[key_at(k, x)];
        if(mine != none) continue;
        if(q.neighbor[j] == none) { mine = next++; continue; }   // a border side
        const auto y = to_neighbor(x);
        std::size_t& theirs = id[key_at(q.neighbor[j], y)];
        if(theirs == none) theirs = next++;
        mine = theirs;
      }
    }
  for(std::size_t k = 0; k < Q; ++k)
    for(int j = 1; j < n_v(k); ++j)
      for(int i = 1; i < n_u(k); ++i) id[key(k, i, j)] = next++;

  // walk the segment s → p (s in quad k's square) across the sides p lies beyond
  auto walk = [&](std::size_t& k, std::array<double, 2> s, std::array<double, 2>& p, Chart_transition& T) {
    const double eps = 1e-9 * d, D = d;
    for(std::size_t step = 0; step < 4 * Q + 16; ++step)
    {
      if(p[0] >= -eps && p[0] <= D + eps && p[1] >= -eps && p[1] <= D + eps) return true;
      double best = 2.;
      int side = -1;
      auto consider = [&](int j, double num, double den) {
        if(den == 0) return;
        const double t = num / den;
        if(t < best) { best = t; side = j; }
      };
      if(p[1] < 0) consider(0, 0 - s[1], p[1] - s[1]);
      if(p[0] > D) consider(1, D - s[0], p[0] - s[0]);
      if(p[1] > D) consider(2, D - s[1], p[1] - s[1]);
      if(p[0] < 0) consider(3, 0 - s[0], p[0] - s[0]);
      if(side < 0) return false;
      best = (std::max)(0., best);
      const std::array<double, 2> x{s[0] + best * (p[0] - s[0]), s[1] + best * (p[1] - s[1])};
      const Quasi_dual_atlas::Quad& q = atlas.quad(k);
      if(q.neighbor[side] == none) return false;   // beyond the border
      const Chart_transition M = q.from_neighbor[side].inverse();
      s = M(x);
      p = M(p);
      T = M * T;
      k = q.neighbor[side];
    }
    return false;
  };

  const internal::Triangle_complex& C = atlas.complex();
  const Triangle_halfedges& HE = atlas.halfedges();
  const std::size_t F = C.number_of_faces();
  // Each face's quad: the one whose square holds its centroid. Faces whose centroid lies in
  // their own chart's square are known; the others are reached from a known neighbour by the
  // short walk between the two centroids (a walk from far away could pass a node on the wrong
  // side), breadth first.
  auto centroid_of = [&](std::size_t t, const Chart_transition& T) {
    std::array<double, 2> c{0., 0.};
    for(int i = 0; i < 3; ++i)
    {
      const auto x = T(uv.corner_uv[3 * t + i]);
      c[0] += x[0] / 3;
      c[1] += x[1] / 3;
    }
    return c;
  };
  std::vector<std::size_t> face_chart(F, none), queue;
  std::vector<Chart_transition> to_chart(F);   // chart of face_quad(t) → chart face_chart[t]
  auto inside = [&](const std::array<double, 2>& c) { return c[0] >= 0 && c[0] <= d && c[1] >= 0 && c[1] <= d; };
  for(std::size_t t = 0; t < F; ++t)
    if(inside(centroid_of(t, Chart_transition()))) { face_chart[t] = atlas.face_quad(t); queue.push_back(t); }
  for(std::size_t pass = 0; pass < 2; ++pass)
  {
    for(std::size_t head = 0; head < queue.size(); ++head)
    {
      const std::size_t t = queue[head];
      const std::array<double, 2> ct = centroid_of(t, to_chart[t]);
      for(std::size_t k = 0; k < 3; ++k)
      {
        const std::size_t o = HE.opposite[3 * t + k];
        if(o == none || face_chart[o / 3] != none) continue;
        const std::size_t u = o / 3;
        Chart_transition T = to_chart[t] * atlas.transition_into(3 * t + k);   // chart of u → t's quad
        std::size_t q = face_chart[t];
        std::array<double, 2> cu = centroid_of(u, T);
        Chart_transition M;
        if(!walk(q, ct, cu, M)) continue;
        face_chart[u] = q;
        to_chart[u] = M * T;
        queue.push_back(u);
      }
    }
    // faces no search reached (none known around them): from their own quad's centre
    if(pass == 0)
      for(std::size_t t = 0; t < F; ++t)
      {
        if(face_chart[t] != none) continue;
        std::size_t q = atlas.face_quad(t);
        std::array<double, 2> c = centroid_of(t, Chart_transition());
        Chart_transition M;
        if(!walk(q, {0.5 * d, 0.5 * d}, c, M)) continue;
        face_chart[t] = q;
        to_chart[t] = M;
        queue.push_back(t);
      }
  }
  std::vector<double> score(next, -std::numeric_limits<double>::infinity());
  S.points.assign(next, {0., 0., 0.});
  for(std::size_t t = 0; t < F; ++t)
  {
    if(face_chart[t] == none) continue;
    std::array<std::array<double, 2>, 3> a{uv.corner_uv[3 * t], uv.corner_uv[3 * t + 1], uv.corner_uv[3 * t + 2]};
    const std::size_t k = face_chart[t];
    for(auto& x : a) x = to_chart[t](x);
    const std::array<double, 2> centroid{(a[0][0] + a[1][0] + a[2][0]) / 3, (a[0][1] + a[1][1] + a[2][1]) / 3};
    const double lo_u = (std::min)({a[0][0], a[1][0], a[2][0]}), hi_u = (std::max)({a[0][0], a[1][0], a[2][0]});
    const double lo_v = (std::min)({a[0][1], a[1][1], a[2][1]}), hi_v = (std::max)({a[0][1], a[1][1], a[2][1]});
    if(!(hi_u - lo_u < 4. * d + 4) || !(hi_v - lo_v < 4. * d + 4)) continue;   // a wild triangle: leave it
    if(counts)
    {
      // the quads the triangle reaches: its own and those its corners and edge midpoints lie in
      std::vector<std::pair<std::size_t, Chart_transition>> reached{{k, Chart_transition()}};
      for(int c = 0; c < 6; ++c)
      {
        std::array<double, 2> p = c < 3 ? a[c] : std::array<double, 2>{0.5 * (a[c - 3][0] + a[(c - 2) % 3][0]), 0.5 * (a[c - 3][1] + a[(c - 2) % 3][1])};
        std::size_t kp = k;
        Chart_transition Tp;
        if(!walk(kp, centroid, p, Tp)) continue;
        bool seen = false;
        for(const auto& r : reached) seen = seen || r.first == kp;
        if(!seen) reached.emplace_back(kp, Tp);
      }
      const auto& fv = C.face_vertices[t];
      for(const auto& r : reached)
      {
        const std::size_t kp = r.first;
        std::array<std::array<double, 2>, 3> b;
        for(int c = 0; c < 3; ++c) b[c] = r.second(a[c]);
        const double nu = n_u(kp), nv = n_v(kp);
        const double u0 = (std::max)(0., (std::min)({b[0][0], b[1][0], b[2][0]})), u1 = (std::min)(double(d), (std::max)({b[0][0], b[1][0], b[2][0]}));
        const double v0 = (std::max)(0., (std::min)({b[0][1], b[1][1], b[2][1]})), v1 = (std::min)(double(d), (std::max)({b[0][1], b[1][1], b[2][1]}));
        for(long j = static_cast<long>(std::ceil(v0 * nv / d - 1e-9)); j <= static_cast<long>(std::floor(v1 * nv / d + 1e-9)); ++j)
          for(long i = static_cast<long>(std::ceil(u0 * nu / d - 1e-9)); i <= static_cast<long>(std::floor(u1 * nu / d + 1e-9)); ++i)
          {
            const std::array<double, 2> x{double(i) * d / nu, double(j) * d / nv};
            const auto l = internal::barycentric(b[0], b[1], b[2], x);
            const double m = (std::min)({l[0], l[1], l[2]});
            if(m < -1e-9) continue;
            const std::size_t g = id[key(kp, i, j)];
            if(m <= score[g]) continue;
            score[g] = m;
            for(int c = 0; c < 3; ++c)
              S.points[g][c] = l[0] * geometry.point[fv[0]][c] + l[1] * geometry.point[fv[1]][c] + l[2] * geometry.point[fv[2]][c];
          }
      }
      continue;
    }
    for(long j = static_cast<long>(std::ceil(lo_v - 1e-9)); j <= static_cast<long>(std::floor(hi_v + 1e-9)); ++j)
      for(long i = static_cast<long>(std::ceil(lo_u - 1e-9)); i <= static_cast<long>(std::floor(hi_u + 1e-9)); ++i)
      {
        const std::array<double, 2> x{double(i), double(j)};
        const auto l = internal::barycentric(a[0], a[1], a[2], x);
        const double m = (std::min)({l[0], l[1], l[2]});
        if(m < -1e-9) continue;
        std::size_t kp = k;
        std::array<double, 2> p = x;
        Chart_transition Tp;
        if(!walk(kp, centroid, p, Tp)) continue;
        const long pi = std::lround(p[0]), pj = std::lround(p[1]);
        if(pi < 0 || pj < 0 || pi > d || pj > d) continue;
        const std::size_t g = id[key(kp, pi, pj)];
        if(m <= score[g]) continue;
        score[g] = m;
        const auto& fv = C.face_vertices[t];
        for(int c = 0; c < 3; ++c)
          S.points[g][c] = l[0] * geometry.point[fv[0]][c] + l[1] * geometry.point[fv[1]][c] + l[2] * geometry.point[fv[2]][c];
      }
  }
  for(std::size_t k = 0; k < Q; ++k)
    for(int j = 0; j < n_v(k); ++j)
      for(int i = 0; i < n_u(k); ++i)
      {
        S.quads.push_back({id[key(k, i, j)], id[key(k, i + 1, j)], id[key(k, i + 1, j + 1)], id[key(k, i, j + 1)]});
        S.quad_patch.push_back(k);
      }
  // the layout's lines: every quad side once (a glued pair gives the same points, either way
  // round), and for an even d the four half-diagonals centre → corner (the primal complex's arcs)
  {
    std::map<std::vector<std::size_t>, std::size_t> seen;
    S.quad_side_lines.resize(Q);
    for(std::size_t k = 0; k < Q; ++k)
      for(int j = 0; j < 4; ++j)
      {
        const auto c = atlas.corner_uv(j);
        const auto dir = Chart_transition::rotate(j, {1., 0.});
        const int n = side_count(k, j);
        const double step = double(d) / n;
        std::vector<std::size_t> line;
        for(int s = 0; s <= n; ++s) line.push_back(id[key_at(k, {c[0] + s * step * dir[0], c[1] + s * step * dir[1]})]);
        std::vector<std::size_t> canonical = line;
        if(canonical.back() < canonical.front() || (canonical.back() == canonical.front() && canonical.size() > 2 &&
                                                     canonical[canonical.size() - 2] < canonical[1]))
          std::reverse(canonical.begin(), canonical.end());
        const auto it = seen.emplace(canonical, S.side_points.size());
        if(it.second) S.side_points.push_back(line);
        S.quad_side_lines[k][j] = it.first->second;
      }
    if(d % 2 == 0 && !counts)
      for(std::size_t k = 0; k < Q; ++k)
        for(int j = 0; j < 4; ++j)
        {
          const auto c = atlas.corner_uv(j);
          std::vector<std::size_t> line;
          for(int s = 0; s <= d / 2; ++s)
          {
            const long i = std::lround(0.5 * d + s * (c[0] - 0.5 * d) / (0.5 * d));
            const long jj = std::lround(0.5 * d + s * (c[1] - 0.5 * d) / (0.5 * d));
            line.push_back(id[key(k, i, jj)]);
          }
          S.diagonal_points.push_back(line);
        }
  }
  // points no triangle covered: the mean of their covered neighbours, never silent
  std::vector<unsigned char> located(next, 0);
  for(std::size_t g = 0; g < next; ++g) located[g] = std::isfinite(score[g]);
  for(std::size_t g = 0; g < next; ++g) S.unlocated_samples += !located[g];
  for(int round = 0; round < 64; ++round)
  {
    std::vector<std::array<double, 3>> sum(next, {0., 0., 0.});
    std::vector<int> count(next, 0);
    for(const auto& q : S.quads)
      for(int a = 0; a < 4; ++a)
        for(int b : {1, 3})
        {
          const std::size_t x = q[a], y = q[(a + b) % 4];
          if(located[x] || !located[y]) continue;
          for(int c = 0; c < 3; ++c) sum[x][c] += S.points[y][c];
          ++count[x];
        }
    bool changed = false;
    for(std::size_t g = 0; g < next; ++g)
      if(!located[g] && count[g] > 0)
      {
        for(int c = 0; c < 3; ++c) S.points[g][c] = sum[g][c] / count[g];
        located[g] = 1;
        changed = true;
      }
    if(!changed) break;
  }
  if(C.number_of_edges() > 0) internal::place_border_points(S, C, geometry);
  S.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return S;
}

/// Per-chain grid counts for extract_quad_soup() (ALGORITHMS.md §6.1), so that quads keep about
/// one size on long thin quads of the layout: the sides tied through opposite sides of a quad and
/// through gluing form chains, L the mean length of a chain's sides measured along the side lines
/// of `uniform` (the d × d extraction of the same atlas) and h the grid step for which the quads'
/// count is the d × d grid's (Σ_k L_u L_v = Q d² h²). A chain keeps d unless L / h is over 1.5 d
/// or under d / 1.5, and gets max(1, round(L / h)) then: the layouts are nearly square, and
/// counts of d ± 1 on chains through quads of very different lengths gave more inverted quads
/// than they saved (face.off 28 → 66 with every chain counted, 63 with this rule). Per quad:
/// {columns along sides 0 and 2, rows along sides 1 and 3}.
inline std::vector<std::array<int, 2>> chain_counts(const Quasi_dual_atlas& atlas, const Quad_soup& uniform)
{
  const std::size_t Q = atlas.number_of_quads(), none = Quasi_dual_atlas::none;
  const int d = atlas.subdivision();
  if(uniform.quad_side_lines.size() != Q) internal::throw_invalid_input("chain_counts: the soup is not this atlas's extraction");
  std::vector<std::size_t> parent(4 * Q);
  for(std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](std::size_t i) {
    while(parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  auto unite = [&](std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if(a != b) parent[(std::max)(a, b)] = (std::min)(a, b);
  };
  for(std::size_t k = 0; k < Q; ++k)
  {
    unite(4 * k, 4 * k + 2);
    unite(4 * k + 1, 4 * k + 3);
    const Quasi_dual_atlas::Quad& q = atlas.quad(k);
    for(int j = 0; j < 4; ++j)
      if(q.neighbor[j] != none) unite(4 * k + std::size_t(j), 4 * q.neighbor[j] + std::size_t(q.neighbor_side[j]));
  }
  std::vector<double> length(4 * Q, 0.), members(4 * Q, 0.);
  for(std::size_t k = 0; k < Q; ++k)
    for(int j = 0; j < 4; ++j)
    {
      const std::vector<std::size_t>& line = uniform.side_points[uniform.quad_side_lines[k][j]];
      double L = 0;
      for(std::size_t i = 1; i < line.size(); ++i)
      {
        const auto& a = uniform.points[line[i - 1]];
        const auto& b = uniform.points[line[i]];
        L += std::sqrt(CGAL::square(a[0] - b[0]) + CGAL::square(a[1] - b[1]) + CGAL::square(a[2] - b[2]));
      }
      length[find(4 * k + std::size_t(j))] += L;
      members[find(4 * k + std::size_t(j))] += 1;
    }
  auto mean = [&](std::size_t side) { const std::size_t r = find(side); return length[r] / members[r]; };
  double area = 0;
  for(std::size_t k = 0; k < Q; ++k) area += mean(4 * k) * mean(4 * k + 1);
  std::vector<std::array<int, 2>> counts(Q, {d, d});
  if(!(area > 0) || !std::isfinite(area)) return counts;
  const double h = std::sqrt(area / (double(Q) * d * d));
  for(std::size_t k = 0; k < Q; ++k)
    for(int a = 0; a < 2; ++a)
    {
      const double want = mean(4 * k + std::size_t(a)) / h;
      if(want > 1.5 * d || want < d / 1.5) counts[k][a] = (std::max)(1, static_cast<int>(std::lround(want)));
    }
  return counts;
}

/// The primal complex's quads from the grid of a quasi-dual atlas with an even subdivision 2p.
/// Why it works: the primal complex's arcs run from each saddle (a quasi-dual quad's centre) to
/// its four extrema (the quad's corners), so its cells are the diamonds around the quasi-dual
/// sides, and their p × p grid is the diagonal lattice of the 2p × 2p grid. The grid's points
/// are coloured by the parity of i + j (consistent across charts: the transitions are rotations
/// by quarter turns and even translations); the even points are the primal mesh's points and
/// every odd point, met by four quads, becomes the quad of its four neighbours. On a closed
/// surface that is conforming and closed like the quasi-dual grid; an odd point on the border
/// would give a triangle, so a soup with a border is refused. The nodes keep their points, the
/// layout lines become the half-diagonals (the primal arcs).
inline Quad_soup primal_quad_soup(const Quad_soup& fine)
{
  const std::size_t none = std::numeric_limits<std::size_t>::max(), n = fine.points.size();
  if(fine.diagonal_points.empty() && !fine.quads.empty())
    internal::throw_invalid_input("the primal grid needs a quasi-dual atlas with an even subdivision");
  std::vector<std::vector<std::size_t>> around(n);   // quads at each point
  for(std::size_t q = 0; q < fine.quads.size(); ++q)
    for(int i = 0; i < 4; ++i) around[fine.quads[q][i]].push_back(q);
  // two-colouring by the quad edges, seeded at the nodes (even)
  std::vector<int> colour(n, -1);
  std::vector<std::size_t> queue;
  auto paint = [&](std::size_t v, int c) {
    if(colour[v] == -1) { colour[v] = c; queue.push_back(v); }
    else if(colour[v] != c) throw Quadrangulation_failure("the quasi-dual grid is not two-coloured: no primal grid");
  };
  for(std::size_t v : fine.node_point) paint(v, 0);
  for(std::size_t seed = 0;; ++seed)
  {
    for(std::size_t head = 0; head < queue.size(); ++head)
    {
      const std::size_t v = queue[head];
      for(std::size_t q : around[v])
        for(int i = 0; i < 4; ++i)
          if(fine.quads[q][i] == v)
          {
            paint(fine.quads[q][(i + 1) % 4], 1 - colour[v]);
            paint(fine.quads[q][(i + 3) % 4], 1 - colour[v]);
          }
    }
    while(seed < n && colour[seed] != -1) ++seed;
    if(seed >= n) break;
    paint(seed, 0);
  }
  Quad_soup P;
  std::vector<std::size_t> id(n, none);
  for(std::size_t v = 0; v < n; ++v)
    if(colour[v] == 0) { id[v] = P.points.size(); P.points.push_back(fine.points[v]); }
  for(std::size_t v = 0; v < n; ++v)
  {
    if(colour[v] != 1) continue;
    // the quads (v, a, x, b) around v in counter-clockwise order: the next one starts at b
    std::vector<std::pair<std::size_t, std::size_t>> ab;
    for(std::size_t q : around[v])
      for(int i = 0; i < 4; ++i)
        if(fine.quads[q][i] == v) ab.emplace_back(fine.quads[q][(i + 1) % 4], fine.quads[q][(i + 3) % 4]);
    if(ab.size() != 4)
      throw Invalid_input("the primal grid needs a closed quad grid (a point of the grid is met by " +
                          std::to_string(ab.size()) + " quads, not 4)");
    std::array<std::size_t, 4> quad;
    std::size_t a = ab[0].first;
    for(int k = 0; k < 4; ++k)
    {
      auto it = std::find_if(ab.begin(), ab.end(), [&](const auto& e) { return e.first == a; });
      if(it == ab.end()) throw Quadrangulation_failure("the quads around a grid point do not form a fan: no primal grid");
      quad[k] = id[a];
      a = it->second;
    }
    if(a != ab[0].first) throw Quadrangulation_failure("the quads around a grid point do not form a fan: no primal grid");
    P.quads.push_back(quad);
  }
  for(std::size_t v : fine.node_point) P.node_point.push_back(id[v]);
  for(const auto& line : fine.diagonal_points)
  {
    std::vector<std::size_t> mapped;
    for(std::size_t v : line) mapped.push_back(id[v]);
    P.side_points.push_back(mapped);
  }
  P.unlocated_samples = fine.unlocated_samples;
  P.seconds = fine.seconds;
  return P;
}

namespace internal {

// The smallest scaled Jacobian of quad k of `soup`: its corners' cross products against the
// normal of its diagonals, over the lengths (−1 for a degenerate corner); ≤ 0 means inverted.
inline double quad_scaled_jacobian(const Quad_soup& soup, std::size_t k)
{
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  typedef K::Vector_3 Vec;
  auto at = [&](std::size_t i) { return K::Point_3(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  double worst = 1;
  const auto& q = soup.quads[k];
  const Vec n = CGAL::cross_product(at(q[2]) - at(q[0]), at(q[3]) - at(q[1]));
  for(int c = 0; c < 4; ++c)
  {
    const Vec a = at(q[(c + 1) % 4]) - at(q[c]), b = at(q[(c + 3) % 4]) - at(q[c]);
    const double len = std::sqrt(a.squared_length() * b.squared_length() * n.squared_length());
    worst = (std::min)(worst, len > 0 ? CGAL::cross_product(a, b) * n / len : -1.);
  }
  // turned over as a whole (every corner positive about its own normal): negative
  if(soup.quad_normal.size() == soup.quads.size())
  {
    const auto& r = soup.quad_normal[k];
    if(n.x() * r[0] + n.y() * r[1] + n.z() * r[2] < 0) worst = -std::abs(worst);
  }
  return worst;
}

// The points of `soup` lying on an edge of `feature_polylines` (vertex paths over `geometry.point`)
// that is not in `border_edges`, to rounding: where the parameterization put a grid line on a feature.
inline std::vector<char> points_on_interior_features(const Quad_soup& soup, const Layout_geometry& geometry,
                                                     const std::vector<std::vector<std::size_t>>& feature_polylines,
                                                     const std::set<std::pair<std::size_t, std::size_t>>& border_edges)
{
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  auto point = [&](std::size_t v) { const auto& x = geometry.point[v]; return K::Point_3(x[0], x[1], x[2]); };
  std::vector<char> on_feature(soup.points.size(), 0);
  std::vector<K::Segment_3> features;
  for(const auto& line : feature_polylines)
    for(std::size_t i = 0; i + 1 < line.size(); ++i)
      if(line[i] < geometry.point.size() && line[i + 1] < geometry.point.size() && line[i] != line[i + 1] &&
         !border_edges.count(std::minmax(line[i], line[i + 1])))
        features.emplace_back(point(line[i]), point(line[i + 1]));
  if(features.empty()) return on_feature;
  const Closest_points<K::Segment_3> feature_tree(features);
  double length = 0;
  for(const auto& x : features) length += std::sqrt(x.squared_length());
  const double tolerance = 1e-9 * length / static_cast<double>(features.size());
  for(std::size_t i = 0; i < soup.points.size(); ++i)
  {
    const K::Point_3 p(soup.points[i][0], soup.points[i][1], soup.points[i][2]);
    on_feature[i] = feature_tree.squared_distance(p) <= tolerance * tolerance;
  }
  return on_feature;
}

// Whether y, the new place of a border point now at x, stays a tenth of the mean distance from x
// to its border neighbours away from each of them (the relaxation's and the fit's slides: the
// scaled Jacobian a move is judged by does not see a short edge; beyond a convex corner of the
// input border every point's closest place is the corner, and slides there put two points 1e-7
// apart, a quad of no area: beetle, four border edges).
template <class Point, class Neighbours>
bool apart_from_border_neighbours(const Point& x, const Point& y, const Neighbours& neighbours)
{
  if(neighbours.empty()) return true;
  double gap = 0;
  for(const Point& b : neighbours) gap += std::sqrt(CGAL::squared_distance(b, x));
  gap *= 0.1 / double(neighbours.size());
  for(const Point& b : neighbours)
    if(CGAL::squared_distance(y, b) < gap * gap) return false;
  return true;
}

// The number of inverted quads of `soup` (scaled Jacobian ≤ 0).
inline std::size_t inverted_quads(const Quad_soup& soup)
{
  std::size_t count = 0;
  for(std::size_t k = 0; k < soup.quads.size(); ++k) count += !(quad_scaled_jacobian(soup, k) > 0);
  return count;
}

} // namespace internal

/// Relaxes an extracted soup on the input surface: `iterations` rounds in which every point
/// moves half-way to the mean of its quad-edge neighbours within its tangent plane and then
/// back onto the closest point of the input triangles (`geometry.point` over `complex`), unless
/// that lowers the smallest scaled Jacobian of its quads below min(its value, ½). Why:
/// the grid of a fold-free parameterization can still give a quad with a reflex corner where
/// the map is strongly sheared, mostly at the nodes; relaxing evens the quads out. The
/// connectivity is untouched; the points stay on the input surface. A point on the soup's border
/// whose quads are poor (smallest scaled Jacobian under ½) slides half-way to its two border
/// neighbours' mean, back onto the input border, when that improves them; the soup border's
/// corners (turns over 30°) stay. Then up to `repair_rounds` more rounds over the points of the
/// quads whose scaled Jacobian is under 0.3 or whose longest side is over three times their
/// shortest, and of the quads around them (where the quads at a point are otherwise fine, it keeps
/// to triangles within 26° of its own: sharp edges stay sharp), and up to half as many
/// last rounds over the corners of the quads still inverted, which search around each point (a
/// pattern search of its tangent plane, or further slides along the border) for the position
/// whose worst quad is best, without leaving its sheet of the surface or going more than half its
/// mean edge from where the extraction put it. A quad's scaled Jacobian is taken about its own
/// normal and is negative when the quad faces against the input there (the normals of the
/// triangles nearest its corners; `Quad_soup::quad_normal`): a quad turned over as a whole
/// counts as inverted. Points lying on an
/// interior edge of `feature_polylines` (vertex paths of `complex`: where the parameterization put
/// a grid line on a feature) stay, unless a quad at them is inverted. With `movable` (a flag per
/// point, empty: all) only the flagged points move, and the repair and search rounds look only
/// at quads with a flagged corner (the repairs after collapse_inverted_quads()).
inline void relax_quad_soup(Quad_soup& soup, const internal::Triangle_complex& complex, const Layout_geometry& geometry,
                            int iterations = 3, int repair_rounds = 17,
                            const std::vector<std::vector<std::size_t>>& feature_polylines = {},
                            const std::vector<char>& movable = {})
{
  if(geometry.point.empty() || soup.points.empty() || iterations + repair_rounds <= 0) return;
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  typedef K::Point_3 P;
  typedef K::Vector_3 Vec;
  std::vector<K::Triangle_3> triangles;
  triangles.reserve(complex.number_of_faces());
  auto point = [&](std::size_t v) { const auto& x = geometry.point[v]; return P(x[0], x[1], x[2]); };
  for(const auto& f : complex.face_vertices) triangles.emplace_back(point(f[0]), point(f[1]), point(f[2]));
  typedef std::vector<K::Triangle_3>::const_iterator Iterator;
  typedef CGAL::AABB_triangle_primitive<K, Iterator> Primitive;
  typedef CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>> Tree;
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  std::vector<std::vector<std::size_t>> neighbours(soup.points.size());
  for(const auto& q : soup.quads)
    for(int a = 0; a < 4; ++a)
    {
      neighbours[q[a]].push_back(q[(a + 1) % 4]);
      neighbours[q[(a + 1) % 4]].push_back(q[a]);
    }
  for(auto& n : neighbours)
  {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  // points on the soup's border slide along the input border, between their two border
  // neighbours; those where the soup's border turns by more than 30° (corners) stay
  std::map<std::pair<std::size_t, std::size_t>, int> edge_uses;
  for(const auto& q : soup.quads)
    for(int a = 0; a < 4; ++a) ++edge_uses[std::minmax(q[a], q[(a + 1) % 4])];
  std::vector<std::vector<std::size_t>> along(soup.points.size());
  for(const auto& [edge, uses] : edge_uses)
    if(uses == 1)
    {
      neighbours[edge.first].clear(), neighbours[edge.second].clear();
      along[edge.first].push_back(edge.second);
      along[edge.second].push_back(edge.first);
    }
  // the input's border edges (used by one triangle): the border points slide along them, and
  // feature edges on them are not kept as grid lines by the relaxation
  std::set<std::pair<std::size_t, std::size_t>> border_edges;
  {
    std::map<std::pair<std::size_t, std::size_t>, int> uses;
    for(const auto& f : complex.face_vertices)
      for(int a = 0; a < 3; ++a) ++uses[std::minmax(f[a], f[(a + 1) % 3])];
    for(const auto& [edge, n] : uses)
      if(n == 1) border_edges.insert(edge);
  }
  std::vector<K::Segment_3> border;
  for(const auto& edge : border_edges) border.emplace_back(point(edge.first), point(edge.second));
  typedef std::vector<K::Segment_3>::const_iterator Segment_iterator;
  typedef CGAL::AABB_segment_primitive<K, Segment_iterator> Segment_primitive;
  typedef CGAL::AABB_tree<CGAL::AABB_traits<K, Segment_primitive>> Segment_tree;
  Segment_tree border_tree(border.begin(), border.end());
  if(!border.empty()) border_tree.accelerate_distance_queries();
  // points on interior feature edges (to rounding: the grid line runs along them) stay
  const std::vector<char> on_feature = internal::points_on_interior_features(soup, geometry, feature_polylines, border_edges);
  std::vector<std::vector<std::size_t>> quads_at(soup.points.size());
  for(std::size_t k = 0; k < soup.quads.size(); ++k)
    for(std::size_t v : soup.quads[k]) quads_at[v].push_back(k);
  auto at = [&](std::size_t i) { return P(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  // the input's normal at each quad (the sum of those nearest its corners: on a tube as thin as
  // the quads, the point nearest the centroid is on the far wall), renewed for the quads
  // whose points moved: a quad turned over has positive corners about its own normal, and only
  // this tells (such quads were left: rocker-arm 12 inverted quads → 1, face.off 47 → 28,
  // elephant 4 → 0, fandisk 2 → 0)
  soup.quad_normal.assign(soup.quads.size(), {0., 0., 0.});
  std::vector<Vec> point_normal(soup.points.size(), Vec(0, 0, 0));   // unit, of the nearest triangle
  std::vector<char> moved(soup.points.size(), 1);
  auto renew_moved_normals = [&] {
    internal::run_all(soup.points.size(), [&](std::size_t i) {   // each point's own: any thread order
      if(!moved[i]) return;
      const auto hit = tree.closest_point_and_primitive(at(i));
      const Vec m = CGAL::normal(hit.second->vertex(0), hit.second->vertex(1), hit.second->vertex(2));
      const double length = std::sqrt(m.squared_length());
      point_normal[i] = length > 0 ? m / length : Vec(0, 0, 0);
    });
    for(std::size_t k = 0; k < soup.quads.size(); ++k)
    {
      const auto& q = soup.quads[k];
      if(!(moved[q[0]] || moved[q[1]] || moved[q[2]] || moved[q[3]])) continue;
      const Vec sum = point_normal[q[0]] + point_normal[q[1]] + point_normal[q[2]] + point_normal[q[3]];
      soup.quad_normal[k] = {sum.x(), sum.y(), sum.z()};
    }
    std::fill(moved.begin(), moved.end(), 0);
  };
  renew_moved_normals();
  auto quad_jacobian = [&](std::size_t k) { return internal::quad_scaled_jacobian(soup, k); };
  auto worst_jacobian = [&](std::size_t i) {
    double worst = 1;
    for(std::size_t k : quads_at[i]) worst = (std::min)(worst, quad_jacobian(k));
    return worst;
  };
  // points visited in the order of their first positions, not of their numbering, so that the
  // result does not depend on how the layout numbered its quads
  std::vector<std::size_t> order(soup.points.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return soup.points[a] < soup.points[b]; });
  // after the rounds over every point, repair rounds over the points of poor quads (scaled
  // Jacobian under 0.3) and the ring around them: most inverted and spiky quads are near
  // high-valence nodes, and untangling them takes more rounds than evening out the rest
  // (torus.off: Hausdorff 1.27 % → 0.97 %, knot1: 4 inverted quads → 0)
  std::vector<char> active(soup.points.size(), 1);
  const std::vector<std::array<double, 3>> initial = soup.points;
  // a quad whose longest side is over three times its shortest is repaired too: at a node of
  // high valence the first grid ring can be far in some directions, and the long edges then cut
  // under the surface (knot1: Hausdorff 2.9 % → 1.2 %, torus.off 1.0 % → 0.7 %)
  auto stretched = [&](std::size_t k) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for(int a = 0; a < 4; ++a)
    {
      const double l = (at(soup.quads[k][(a + 1) % 4]) - at(soup.quads[k][a])).squared_length();
      lo = (std::min)(lo, l), hi = (std::max)(hi, l);
    }
    return hi > 9 * lo;
  };
  // then, as many more as half the repair rounds, for what stays inverted, with the searches
  const int search_rounds = (repair_rounds + 1) / 2;
  for(int it = 0; it < iterations + repair_rounds + search_rounds; ++it)
  {
    // the searches below are a last resort, after the repair rounds and only at the points of
    // inverted quads: earlier, their max–min positions (barely valid) keep the smoothing from
    // evening the quads out (default call: mech-holes-shark 63 → 30 inverted quads, flatmesh
    // 13 → 2, face.off 33 → 10, cow 2 → 1; nothing else changes on issue 6's list)
    const bool late = it >= iterations + repair_rounds;
    renew_moved_normals();
    if(it >= iterations)
    {
      std::fill(active.begin(), active.end(), 0);
      bool poor = false;
      for(std::size_t k = 0; k < soup.quads.size(); ++k)
        if((movable.empty() || movable[soup.quads[k][0]] || movable[soup.quads[k][1]] || movable[soup.quads[k][2]] ||
            movable[soup.quads[k][3]]) &&
           (late ? !(quad_jacobian(k) > 0) : (quad_jacobian(k) < 0.3 || stretched(k))))
        {
          poor = true;
          for(std::size_t v : soup.quads[k]) active[v] = 1;
        }
      if(!poor) break;
      std::vector<char> ring(active);   // and the ring of quads around them
      for(const auto& q : soup.quads)
        if(!late && (active[q[0]] || active[q[1]] || active[q[2]] || active[q[3]]))
          for(std::size_t v : q) ring[v] = 1;
      active.swap(ring);
    }
    for(std::size_t i : order)
    {
      if(!active[i] || (!movable.empty() && !movable[i]) || (on_feature[i] && worst_jacobian(i) > 0)) continue;
      if(along[i].size() == 2 && !border.empty())
      {
        const P p = at(i), a = at(along[i][0]), b = at(along[i][1]);
        const Vec u = a - p, v = b - p;
        const double uv = std::sqrt(u.squared_length() * v.squared_length());
        if(!(uv > 0) || u * v > -std::cos(CGAL_PI / 6) * uv) continue;   // a corner
        const double before = worst_jacobian(i);
        if(before >= 0.5) continue;
        const std::array<double, 3> old = soup.points[i];
        double best = before;
        std::array<double, 3> chosen = old;
        const std::array<P, 2> ends{a, b};
        auto consider = [&](const P& y) {
          const P x = border_tree.closest_point(y);
          // not onto another border loop across a slot, nor onto a neighbour
          if((x - y).squared_length() > 0.25 * (y - p).squared_length()) return;
          if(!internal::apart_from_border_neighbours(p, x, ends)) return;
          soup.points[i] = {x.x(), x.y(), x.z()};
          const double w = worst_jacobian(i);
          if(w > best) { best = w; chosen = soup.points[i]; }
        };
        consider(p + 0.25 * (u + v));
        // an inverted quad at it: slide further, towards either neighbour (a border node met by
        // many quads leaves folded fans that the half-way step does not open)
        if(late && best <= 0)
          for(double t : {0.1, 0.2, 0.35})
          {
            consider(p + t * u);
            consider(p + t * v);
          }
        soup.points[i] = chosen;
        moved[i] = moved[i] || chosen != old;
        continue;
      }
      if(neighbours[i].empty()) continue;
      const P p = at(i);
      // the normal of its nearest triangle, renewed at the round's start (it has not moved since)
      const Vec n = point_normal[i];
      if(!(n.squared_length() > 0)) continue;
      Vec mean(0, 0, 0);
      for(std::size_t j : neighbours[i]) mean = mean + (at(j) - p);
      mean = mean / static_cast<double>(neighbours[i].size());
      const Vec tangent = mean - (mean * n) * n;
      const double before = worst_jacobian(i);
      const std::array<double, 3> old = soup.points[i];
      // half-way to the neighbours' mean; where a quad at the point is inverted, also the whole
      // way, a quarter, and the mean of the quads' centres, whichever leaves the best quads
      std::vector<P> tries{tree.closest_point(p + 0.5 * tangent)};
      if(before <= 0)
      {
        tries.push_back(tree.closest_point(p + tangent));
        tries.push_back(tree.closest_point(p + 0.25 * tangent));
        Vec centres(0, 0, 0);
        for(std::size_t k : quads_at[i])
          for(std::size_t v : soup.quads[k]) centres = centres + 0.25 * (at(v) - p);
        centres = centres / static_cast<double>(quads_at[i].size());
        tries.push_back(tree.closest_point(p + (centres - (centres * n) * n)));
      }
      double best = -std::numeric_limits<double>::infinity();
      std::array<double, 3> chosen = old;
      // a point repaired for its long edges only keeps to its face's side of a crease (the
      // moves would round fandisk's and rocker-arm's sharp edges off: 1.3 % → 1.65 %)
      const bool stretch_only = it >= iterations && before > 0.3;
      auto consider = [&](const P& x) {
        soup.points[i] = {x.x(), x.y(), x.z()};
        if(stretch_only)
        {
          const auto onto = tree.closest_point_and_primitive(x);
          const Vec m = CGAL::normal(onto.second->vertex(0), onto.second->vertex(1), onto.second->vertex(2));
          if(!(m * n > 0.9 * std::sqrt(m.squared_length()))) return;
        }
        const double w = worst_jacobian(i);
        if(w > best) { best = w; chosen = soup.points[i]; }
      };
      for(const P& x : tries) consider(x);
      // still inverted: a pattern search of the tangent plane for the position that makes the
      // worst quad at the point best (max–min), on circles of shrinking radius around the best
      // so far (the smoothing steps above only look along the neighbours' mean)
      if(late && before <= 0 && !(best > 0))
      {
        const Vec any = std::abs(n.x()) < 0.6 ? Vec(1, 0, 0) : Vec(0, 1, 0);
        Vec e1 = CGAL::cross_product(n, any);
        e1 = e1 / std::sqrt(e1.squared_length());
        const Vec e2 = CGAL::cross_product(n, e1);
        // and not far from where the extraction put it, nor onto a face turned away from its
        // first one (step by step, the search could walk round a sharp edge: mech-holes-shark)
        const P start(initial[i][0], initial[i][1], initial[i][2]);
        const auto first = tree.closest_point_and_primitive(start);
        Vec start_normal = CGAL::normal(first.second->vertex(0), first.second->vertex(1), first.second->vertex(2));
        start_normal = start_normal / std::sqrt((std::max)(start_normal.squared_length(), 1e-300));
        double reach = 0;
        for(std::size_t j : neighbours[i]) reach += std::sqrt((at(j) - p).squared_length());
        reach /= static_cast<double>(neighbours[i].size());
        for(double r : {0.5, 0.25, 0.125, 0.0625})
        {
          const P centre(chosen[0], chosen[1], chosen[2]);
          for(int k = 0; k < 12; ++k)
          {
            const double a = CGAL_PI * k / 6;
            const P y = centre + r * reach * (std::cos(a) * e1 + std::sin(a) * e2);
            // only onto the same sheet: near the tangent plane's point, on a triangle facing
            // the same way (thin walls: the closest point may be on the other side)
            const auto onto = tree.closest_point_and_primitive(y);
            const Vec m = CGAL::normal(onto.second->vertex(0), onto.second->vertex(1), onto.second->vertex(2));
            if((onto.first - y).squared_length() > CGAL::square(0.5 * r * reach) ||
               !(m * n > 0.9 * std::sqrt(m.squared_length())) || !(m * start_normal > 0.9 * std::sqrt(m.squared_length())) ||
               (onto.first - start).squared_length() > 0.25 * reach * reach)
              continue;
            consider(onto.first);
          }
        }
      }
      // a move that makes a quad at the point worse is not taken
      soup.points[i] = best < (std::min)(before, 0.5) ? old : chosen;
      moved[i] = moved[i] || soup.points[i] != old;
    }
  }
  renew_moved_normals();
}

/// Which collapses collapse_inverted_quads() takes: those that leave a better worst quad around
/// them, the inverted ears only, or any valid one.
enum class Collapses { improving, ears, any };

/// Removes quads that `relax_quad_soup()` left inverted, by diagonal collapses: quad (a, b, c, d)
/// goes and its opposite corners a and c (or b and d) become one point, placed at either of them
/// or at their midpoint on the input surface (`geometry.point` over `complex`), whichever leaves
/// the best worst quad around it; a collapse is taken only when that worst quad is better than
/// the worst one at the four corners before. Why: some inverted quads have no valid position
/// whatever their corners' places (a quad squeezed into a fan at a node of high valence, a sliver
/// along a border), while the mesh without them has one; the caller relaxes the soup again after
/// (spectral_quadrangulate() keeps the result only when fewer quads are inverted). The soup stays
/// pure-quad and manifold with the same Euler characteristic (V − 1, E − 2, F − 1): a collapse is
/// refused when another quad holds both corners, when another point is joined by an edge to both,
/// or when both are on the soup's border (a border point keeps its place). A point inside left
/// with two quads (b or d of a collapse) is dissolved, its two quads becoming one (again χ is
/// kept). `node_point` and `side_points` follow the merged points (a side loses the repeated
/// point); `quad_side_lines` and `diagonal_points` are cleared when a quad went (they describe
/// the grid before). An inverted ear (a quad with three sides on the border, its two middle
/// corners in no other quad) is removed with those two corners instead, its fourth side becoming
/// border (V − 2, E − 3, F − 1), when the worst quad at its two other corners is then better than
/// the worst at its four before. `which` says which collapses are taken: those (the default), the
/// ears only, or also the diagonal collapses that leave a worse quad (then at the best of the
/// merged point's places), for a relaxation after to open (a last resort: a quad along a border
/// with a corner of 180° at a point of one quad, whose collapse onto that border point folds a
/// neighbour). Returns the number of quads removed.
inline std::size_t collapse_inverted_quads(Quad_soup& soup, const internal::Triangle_complex& complex,
                                           const Layout_geometry& geometry, Collapses which = Collapses::improving)
{
  if(geometry.point.empty() || soup.quads.empty()) return 0;
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  typedef K::Point_3 P;
  const std::size_t Q = soup.quads.size(), N = soup.points.size();
  auto quad_jacobian = [&](std::size_t k) { return internal::quad_scaled_jacobian(soup, k); };
  std::vector<std::size_t> inverted;
  for(std::size_t k = 0; k < Q; ++k)
    if(!(quad_jacobian(k) > 0)) inverted.push_back(k);
  if(inverted.empty()) return 0;

  std::vector<K::Triangle_3> triangles;
  triangles.reserve(complex.number_of_faces());
  auto input_point = [&](std::size_t v) { const auto& x = geometry.point[v]; return P(x[0], x[1], x[2]); };
  for(const auto& f : complex.face_vertices) triangles.emplace_back(input_point(f[0]), input_point(f[1]), input_point(f[2]));
  typedef std::vector<K::Triangle_3>::const_iterator Iterator;
  typedef CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, Iterator>>> Tree;
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();

  std::vector<std::vector<std::size_t>> quads_at(N);
  for(std::size_t k = 0; k < Q; ++k)
    for(std::size_t v : soup.quads[k]) quads_at[v].push_back(k);
  std::map<std::pair<std::size_t, std::size_t>, int> edge_uses;
  for(const auto& q : soup.quads)
    for(int j = 0; j < 4; ++j) ++edge_uses[std::minmax(q[j], q[(j + 1) % 4])];
  std::vector<char> border(N, 0);
  for(const auto& [edge, uses] : edge_uses)
    if(uses == 1) border[edge.first] = border[edge.second] = 1;
  auto edge_neighbours = [&](std::size_t v) {
    std::vector<std::size_t> n;
    for(std::size_t k : quads_at[v])
    {
      const auto& q = soup.quads[k];
      const int j = int(std::find(q.begin(), q.end(), v) - q.begin());
      n.push_back(q[(j + 1) % 4]);
      n.push_back(q[(j + 3) % 4]);
    }
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  };

  std::vector<char> removed(Q, 0);
  std::vector<std::size_t> merged_into(N);
  std::iota(merged_into.begin(), merged_into.end(), std::size_t(0));
  std::size_t collapses = 0;
  for(int pass = 0; pass < 3; ++pass)
  {
    bool progress = false;
    for(std::size_t k : inverted)
    {
      if(removed[k] || quad_jacobian(k) > 0) continue;
      const std::array<std::size_t, 4> q = soup.quads[k];
      // the worst quad around the merged point must be better than the worst at the corners now
      double best = quad_jacobian(k);
      for(std::size_t v : q)
        for(std::size_t l : quads_at[v]) best = (std::min)(best, quad_jacobian(l));
      // an ear (three sides on the border: its two middle corners in no other quad) goes with
      // those two corners, its fourth side becoming border (V − 2, E − 3, F − 1: χ is kept). Why:
      // where an interior node lies next to a jagged border, a quad can be left with its four
      // corners along the border, flat, and no diagonal collapse opens it (each of its diagonals
      // joins two border points)
      bool ear = false;
      for(int j = 0; j < 4 && !ear; ++j)
      {
        const std::size_t a = q[j], b = q[(j + 1) % 4], c = q[(j + 2) % 4], d = q[(j + 3) % 4];
        if(!(border[b] && border[c] && quads_at[b].size() == 1 && quads_at[c].size() == 1)) continue;
        std::size_t across = 0;   // the quads other than k on side (d, a): exactly one
        for(std::size_t l : quads_at[a])
          if(l != k && std::find(soup.quads[l].begin(), soup.quads[l].end(), d) != soup.quads[l].end()) ++across;
        if(across != 1) continue;
        double worst = 1;
        for(std::size_t v : {a, d})
          for(std::size_t l : quads_at[v])
            if(l != k) worst = (std::min)(worst, quad_jacobian(l));
        if(!(worst > best)) continue;
        removed[k] = 1;
        for(std::size_t v : {a, d}) quads_at[v].erase(std::remove(quads_at[v].begin(), quads_at[v].end(), k), quads_at[v].end());
        quads_at[b].clear();
        quads_at[c].clear();
        merged_into[b] = a;   // their places in node_point and side_points go to the ends next to them
        merged_into[c] = d;
        ear = true;
      }
      if(ear)
      {
        ++collapses;
        progress = true;
        continue;
      }
      if(which == Collapses::ears) continue;
      if(which == Collapses::any) best = -std::numeric_limits<double>::infinity();
      int best_diagonal = -1;
      std::array<double, 3> best_point{};
      for(int i = 0; i < 2; ++i)
      {
        const std::size_t a = q[i], b = q[i + 1], c = q[(i + 2) % 4], d = q[(i + 3) % 4];
        if(border[a] && border[c]) continue;
        // the link condition: k is the only quad at both, b and d their only common neighbours
        bool valid = true;
        for(std::size_t l : quads_at[a])
          if(l != k && std::find(soup.quads[l].begin(), soup.quads[l].end(), c) != soup.quads[l].end()) valid = false;
        const std::vector<std::size_t> na = edge_neighbours(a), nc = edge_neighbours(c);
        std::vector<std::size_t> common;
        std::set_intersection(na.begin(), na.end(), nc.begin(), nc.end(), std::back_inserter(common));
        for(std::size_t x : common) valid = valid && (x == b || x == d);
        // b and d lose an edge and a quad (left with two quads inside, one is dissolved below)
        for(std::size_t x : {b, d}) valid = valid && (border[x] || quads_at[x].size() > 2);
        if(!valid) continue;
        std::vector<std::size_t> around;   // the quads at the merged point, k excepted
        for(std::size_t v : {a, c})
          for(std::size_t l : quads_at[v])
            if(l != k) around.push_back(l);
        // c written as a in the quads at c, then each position tried at a
        for(std::size_t l : quads_at[c])
          if(l != k)
            for(std::size_t& v : soup.quads[l]) if(v == c) v = a;
        const std::array<double, 3> pa = soup.points[a], pc = soup.points[c];
        std::vector<std::array<double, 3>> tries;
        if(border[a]) tries = {pa};
        else if(border[c]) tries = {pc};
        else
        {
          const P m = tree.closest_point(P(0.5 * (pa[0] + pc[0]), 0.5 * (pa[1] + pc[1]), 0.5 * (pa[2] + pc[2])));
          tries = {{m.x(), m.y(), m.z()}, pa, pc};
        }
        for(const auto& x : tries)
        {
          soup.points[a] = x;
          double worst = 1;
          for(std::size_t l : around) worst = (std::min)(worst, quad_jacobian(l));
          if(worst > best) { best = worst; best_diagonal = i; best_point = x; }
        }
        soup.points[a] = pa;
        for(std::size_t l : quads_at[c])
          if(l != k)
            for(std::size_t& v : soup.quads[l]) if(v == a) v = c;   // (they never held a: the link condition)
      }
      if(best_diagonal < 0) continue;
      const std::size_t a = q[best_diagonal], c = q[best_diagonal + 2];
      removed[k] = 1;
      for(std::size_t v : q) quads_at[v].erase(std::remove(quads_at[v].begin(), quads_at[v].end(), k), quads_at[v].end());
      for(std::size_t l : quads_at[c])
      {
        for(std::size_t& v : soup.quads[l]) if(v == c) v = a;
        quads_at[a].push_back(l);
      }
      quads_at[c].clear();
      if(border[c]) border[a] = 1;
      soup.points[a] = best_point;
      merged_into[c] = a;
      ++collapses;
      progress = true;
    }
    if(!progress) break;
    inverted.clear();
    for(std::size_t k = 0; k < Q; ++k)
      if(!removed[k] && !(quad_jacobian(k) > 0)) inverted.push_back(k);
    if(inverted.empty()) break;
  }
  if(collapses == 0) return 0;
  // a point inside left with two quads (a doublet: they share its two edges) is dissolved, the
  // two quads becoming one: (v, n1, x, n3) and (v, n3, y, n1) → (n1, x, n3, y)
  for(std::size_t v = 0; v < N; ++v)
  {
    if(border[v] || merged_into[v] != v || quads_at[v].size() != 2) continue;
    const std::size_t k1 = quads_at[v][0], k2 = quads_at[v][1];
    auto& q1 = soup.quads[k1];
    const auto& q2 = soup.quads[k2];
    const int j1 = int(std::find(q1.begin(), q1.end(), v) - q1.begin()), j2 = int(std::find(q2.begin(), q2.end(), v) - q2.begin());
    const std::size_t n1 = q1[(j1 + 1) % 4], x = q1[(j1 + 2) % 4], n3 = q1[(j1 + 3) % 4], y = q2[(j2 + 2) % 4];
    if(q2[(j2 + 1) % 4] != n3 || q2[(j2 + 3) % 4] != n1 || x == y) continue;
    q1 = {n1, x, n3, y};
    removed[k2] = 1;
    for(std::size_t w : {n1, n3, y}) quads_at[w].erase(std::remove(quads_at[w].begin(), quads_at[w].end(), k2), quads_at[w].end());
    quads_at[y].push_back(k1);
    quads_at[v].clear();
    merged_into[v] = n1;   // its place in side_points goes to a neighbour on the same line
    ++collapses;
  }

  // the soup without the removed quads and merged points
  auto survivor = [&](std::size_t v) {
    while(merged_into[v] != v) v = merged_into[v];
    return v;
  };
  std::vector<std::size_t> renumber(N, N);
  std::vector<std::array<double, 3>> points;
  for(std::size_t v = 0; v < N; ++v)
    if(survivor(v) == v) { renumber[v] = points.size(); points.push_back(soup.points[v]); }
  auto new_index = [&](std::size_t v) { return renumber[survivor(v)]; };
  std::vector<std::array<std::size_t, 4>> quads;
  std::vector<std::size_t> quad_patch;
  std::vector<std::array<double, 3>> quad_normal;
  for(std::size_t k = 0; k < Q; ++k)
  {
    if(removed[k]) continue;
    std::array<std::size_t, 4> q = soup.quads[k];
    for(std::size_t& v : q) v = new_index(v);
    quads.push_back(q);
    if(soup.quad_patch.size() == Q) quad_patch.push_back(soup.quad_patch[k]);
    if(soup.quad_normal.size() == Q) quad_normal.push_back(soup.quad_normal[k]);
  }
  for(std::size_t& v : soup.node_point) v = new_index(v);
  for(auto& line : soup.side_points)
  {
    for(std::size_t& v : line) v = new_index(v);
    line.erase(std::unique(line.begin(), line.end()), line.end());
  }
  soup.points.swap(points);
  soup.quads.swap(quads);
  soup.quad_patch.swap(quad_patch);
  soup.quad_normal.swap(quad_normal);
  soup.quad_side_lines.clear();
  soup.diagonal_points.clear();
  return collapses;
}

/// Up to `rounds` rounds of collapse_inverted_quads() on `soup`, each followed by relax_quad_soup()
/// over the points of the poor quads (scaled Jacobian up to 0.3) and their ring, kept when fewer
/// quads are inverted and `distance_of(soup)` (the caller's distance between the quads and the
/// input) grows by a fifth at most; stops at the first round that is not kept. `distance` is the
/// soup's distance on entry and on return; `which` as in collapse_inverted_quads(). Returns the
/// number of quads removed.
template <class Distance>
std::size_t collapse_and_relax(Quad_soup& soup, const internal::Triangle_complex& complex, const Layout_geometry& geometry,
                               const std::vector<std::vector<std::size_t>>& feature_polylines, double& distance,
                               const Distance& distance_of, int rounds = 2, Collapses which = Collapses::improving)
{
  std::size_t inverted_now = internal::inverted_quads(soup), removed_total = 0;
  for(int round = 0; round < rounds && inverted_now > 0; ++round)
  {
    Quad_soup collapsed = soup;
    const std::size_t removed = collapse_inverted_quads(collapsed, complex, geometry, which);
    if(removed == 0) break;
    std::vector<char> poor(collapsed.points.size(), 0);
    for(std::size_t k = 0; k < collapsed.quads.size(); ++k)
      if(!(internal::quad_scaled_jacobian(collapsed, k) > 0.3))
        for(std::size_t v : collapsed.quads[k]) poor[v] = 1;
    std::vector<char> ring(poor);
    for(const auto& q : collapsed.quads)
      if(poor[q[0]] || poor[q[1]] || poor[q[2]] || poor[q[3]])
        for(std::size_t v : q) ring[v] = 1;
    relax_quad_soup(collapsed, complex, geometry, 0, 17, feature_polylines, ring);
    const std::size_t inverted = internal::inverted_quads(collapsed);
    if(!(inverted < inverted_now)) break;
    const double d = distance_of(collapsed);
    if(!(d <= 1.2 * distance)) break;
    soup = std::move(collapsed);
    inverted_now = inverted;
    distance = d;
    removed_total += removed;
  }
  return removed_total;
}

namespace internal {

// What the fit and the untangling read once of the input and of the soup's border: the input's
// triangles and border segments with their closest-point trees, its border edges, and per soup
// point its quads, its neighbours along the soup's border (edges of one quad), whether it is a
// corner of that border (a turn over 30°), and whether it stays: on a border that is not a
// manifold's (or with no input border to slide on), or on an interior edge of `feature_polylines`.
struct Soup_on_input
{
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  std::set<std::pair<std::size_t, std::size_t>> border_edges;   // (filled with input_border)
  std::vector<K::Triangle_3> input;
  std::vector<K::Segment_3> input_border;
  Closest_points<K::Triangle_3> input_tree;
  Closest_points<K::Segment_3> border_tree;
  std::vector<std::vector<std::size_t>> quads_at, along;
  std::vector<char> corner, stays;

  Soup_on_input(const Quad_soup& soup, const Triangle_complex& complex, const Layout_geometry& geometry,
                const std::vector<std::vector<std::size_t>>& feature_polylines)
    : input(triangles(complex, geometry)), input_border(border(complex, geometry, border_edges)), input_tree(input),
      border_tree(input_border), quads_at(soup.points.size()), along(soup.points.size()),
      corner(soup.points.size(), 0), stays(soup.points.size(), 0)
  {
    const std::size_t np = soup.points.size();
    for(std::size_t k = 0; k < soup.quads.size(); ++k)
      for(std::size_t v : soup.quads[k]) quads_at[v].push_back(k);
    std::vector<std::pair<std::size_t, std::size_t>> edges;   // each quad edge once per quad
    edges.reserve(4 * soup.quads.size());
    for(const auto& q : soup.quads)
      for(int a = 0; a < 4; ++a) edges.push_back(std::minmax(q[a], q[(a + 1) % 4]));
    std::sort(edges.begin(), edges.end());
    for(std::size_t i = 0; i < edges.size(); ++i)
      if((i == 0 || edges[i - 1] != edges[i]) && (i + 1 == edges.size() || edges[i + 1] != edges[i]))
        along[edges[i].first].push_back(edges[i].second), along[edges[i].second].push_back(edges[i].first);
    auto at = [&](std::size_t i) { return K::Point_3(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
    for(std::size_t i = 0; i < np; ++i)
    {
      if(along[i].empty()) continue;
      if(along[i].size() != 2 || border_tree.empty()) { stays[i] = 1; continue; }
      const K::Vector_3 a = at(along[i][0]) - at(i), b = at(along[i][1]) - at(i);
      const double ab = std::sqrt(a.squared_length() * b.squared_length());
      corner[i] = !(ab > 0) || a * b > -std::cos(CGAL_PI / 6) * ab;
    }
    if(!feature_polylines.empty())
    {
      const std::vector<char> on_feature = points_on_interior_features(soup, geometry, feature_polylines, border_edges);
      for(std::size_t i = 0; i < np; ++i) stays[i] = stays[i] || on_feature[i];
    }
  }
  // the input's unit normal at p: its nearest triangle's
  K::Vector_3 normal_at(const K::Point_3& p) const
  {
    const K::Triangle_3& t = input[input_tree.closest_point_and_index(p).second];
    const K::Vector_3 n = CGAL::normal(t[0], t[1], t[2]);
    const double length = std::sqrt(n.squared_length());
    return length > 0 ? n / length : n;
  }

private:
  static std::vector<K::Triangle_3> triangles(const Triangle_complex& complex, const Layout_geometry& geometry)
  {
    std::vector<K::Triangle_3> T;
    T.reserve(complex.number_of_faces());
    auto vertex = [&](std::size_t v) { const auto& x = geometry.point[v]; return K::Point_3(x[0], x[1], x[2]); };
    for(const auto& f : complex.face_vertices) T.emplace_back(vertex(f[0]), vertex(f[1]), vertex(f[2]));
    return T;
  }
  static std::vector<K::Segment_3> border(const Triangle_complex& complex, const Layout_geometry& geometry,
                                          std::set<std::pair<std::size_t, std::size_t>>& edges)
  {
    std::vector<K::Segment_3> B;
    auto vertex = [&](std::size_t v) { const auto& x = geometry.point[v]; return K::Point_3(x[0], x[1], x[2]); };
    for(std::size_t e = 0; e < complex.number_of_edges(); ++e)
      if(complex.edge_faces[e][1] == no_cell)
      {
        B.emplace_back(vertex(complex.edge_vertices[e][0]), vertex(complex.edge_vertices[e][1]));
        edges.insert(std::minmax(complex.edge_vertices[e][0], complex.edge_vertices[e][1]));
      }
    return B;
  }
};

} // namespace internal

/// Moves points of `soup` (on the input surface: `geometry.point` over `complex`) towards the
/// places where the quads and the input are farthest apart, either way: an input vertex farther
/// than a third of the mean quad edge from the quads draws the quad corner nearest it, a quad whose
/// samples (its halves' centroids, edge midpoints and 0–2 diagonal's midpoint) are that far from the input draws its corner
/// nearest the input point closest to its farthest sample. A corner moves at most half its mean
/// edge, onto the input, or half as far; the move is kept only when the largest distance, either
/// way, around it (its quads' samples; the input vertices nearest its quads and theirs, to its
/// quads and theirs) goes down, and its worst quad stays valid and over min(its value, 0.2); a point
/// on the soup's border slides along the input border instead, and a corner of the soup's border
/// (a turn over 30°) moves only onto an input border vertex within an edge of it. When an input
/// vertex draws an interior corner and no single move is kept, the corner moves together with the
/// other points of its quads, those half as far, each back onto the input, kept on the same terms
/// over all the quads they touch (a cap of small quads over a tip, folded by a single corner
/// drawn down: cow 1.60 % → 1.17 %, its one inverted quad gone).
/// Why: the grid's points lie on the input, but a quad whose corners miss a tip, a crease or a
/// concave pocket cuts it off or bridges it, by up to a quad edge; the smoothing of
/// relax_quad_soup() rounds such places further (default call: fandisk 1.76 % → 0.72 % of the
/// diagonal, rocker-arm 1.29 % → 0.71 %, elephant 1.99 % → 1.68 %, mech-holes-shark 1.16 % →
/// 0.83 %). Up to `rounds` rounds, each over the farthest
/// places first, one move per neighbourhood. Points on interior edges of `feature_polylines` stay.
/// The connectivity is untouched. Returns the number of moves.
inline std::size_t fit_quad_soup_to_input(Quad_soup& soup, const internal::Triangle_complex& complex, const Layout_geometry& geometry,
                                          const std::vector<std::vector<std::size_t>>& feature_polylines = {}, int rounds = 10,
                                          double min_jacobian = 0.2)
{
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  typedef K::Point_3 P;
  typedef K::Vector_3 Vec;
  typedef K::Triangle_3 Triangle;
  const std::size_t nq = soup.quads.size(), np = soup.points.size(), nv = geometry.point.size();
  if(nq == 0 || nv == 0 || complex.number_of_faces() == 0 || rounds <= 0) return 0;
  auto vertex = [&](std::size_t v) { const auto& x = geometry.point[v]; return P(x[0], x[1], x[2]); };
  auto at = [&](std::size_t i) { return P(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  const internal::Soup_on_input S(soup, complex, geometry, feature_polylines);
  const internal::Closest_points<Triangle>& input_tree = S.input_tree;
  const internal::Closest_points<K::Segment_3>& border_tree = S.border_tree;
  const std::vector<std::vector<std::size_t>>& quads_at = S.quads_at;
  const std::vector<std::vector<std::size_t>>& along = S.along;   // a border point's neighbours on the border
  const std::vector<char>& fixed = S.stays;     // the points on interior feature edges (and on a border that is not a manifold's)
  const std::vector<char>& corner = S.corner;   // where the border turns by over 30°
  // the quads' normals, from the input triangles nearest their corners (as relax_quad_soup())
  auto normal_at = [&](const P& p) { return S.normal_at(p); };
  std::vector<Vec> point_normal(np);
  auto normal_of_point = [&](std::size_t i) { point_normal[i] = normal_at(at(i)); };
  internal::run_all(np, normal_of_point);
  soup.quad_normal.resize(nq);
  auto renew_normal = [&](std::size_t k) {
    const auto& q = soup.quads[k];
    const Vec sum = point_normal[q[0]] + point_normal[q[1]] + point_normal[q[2]] + point_normal[q[3]];
    soup.quad_normal[k] = {sum.x(), sum.y(), sum.z()};
  };
  for(std::size_t k = 0; k < nq; ++k) renew_normal(k);
  auto worst_jacobian = [&](std::size_t i) {
    double worst = 1;
    for(std::size_t k : quads_at[i]) worst = (std::min)(worst, internal::quad_scaled_jacobian(soup, k));
    return worst;
  };
  auto samples = [&](std::size_t k) {
    const auto& q = soup.quads[k];
    return std::array<P, 7>{CGAL::centroid(at(q[0]), at(q[1]), at(q[2])), CGAL::centroid(at(q[0]), at(q[2]), at(q[3])),
                            CGAL::midpoint(at(q[0]), at(q[1])),           CGAL::midpoint(at(q[1]), at(q[2])),
                            CGAL::midpoint(at(q[2]), at(q[3])),           CGAL::midpoint(at(q[3]), at(q[0])),
                            CGAL::midpoint(at(q[0]), at(q[2]))};
  };
  // squared distance from the input of quad k's farthest sample, and that sample
  auto quad_distance = [&](std::size_t k, P* farthest = nullptr) {
    double far = -1;
    for(const P& x : samples(k))
    {
      const double d = input_tree.squared_distance(x);
      if(d > far) { far = d; if(farthest) *farthest = x; }
    }
    return far;
  };
  auto to_quad = [&](const P& x, std::size_t k) {
    const auto& q = soup.quads[k];
    return (std::min)(CGAL::to_double(CGAL::squared_distance(x, Triangle(at(q[0]), at(q[1]), at(q[2])))),
                      CGAL::to_double(CGAL::squared_distance(x, Triangle(at(q[0]), at(q[2]), at(q[3])))));
  };
  double mean_edge = 0;
  for(const auto& q : soup.quads)
    for(int a = 0; a < 4; ++a) mean_edge += std::sqrt(CGAL::squared_distance(at(q[a]), at(q[(a + 1) % 4])));
  mean_edge /= 4. * static_cast<double>(nq);
  const double far = CGAL::square(mean_edge / 3);
  struct Wish { double distance; std::size_t key; P target; };   // key: 2v (input vertex v), 2k + 1 (quad k)
  std::size_t moves = 0;
  std::vector<double> quad_far(nq);
  std::vector<P> quad_farthest(nq);
  std::vector<char> changed(nq, 1);   // quads with a corner moved since their distances were taken
  std::vector<double> vertex_far(nv);  // squared distance of each input vertex to the quads
  std::vector<std::size_t> nearest(nv);   // and the quad nearest it
  // a place no move improved is not tried again until a quad around it moves (on bunny00 the last
  // rounds retried 144 places each for five moves): the round of the failure and the quads looked at
  std::vector<int> moved_in(nq, -1);
  std::map<std::size_t, std::pair<int, std::vector<std::size_t>>> failed;
  for(int round = 0; round < rounds; ++round)
  {
    std::vector<Triangle> halves;
    halves.reserve(2 * nq);
    for(const auto& q : soup.quads)
    {
      halves.emplace_back(at(q[0]), at(q[1]), at(q[2]));
      halves.emplace_back(at(q[0]), at(q[2]), at(q[3]));
    }
    // (after the first round, only the input vertices nearest a moved quad search it all)
    const internal::Closest_points<Triangle> soup_tree(halves, round == 0);
    // the quads moved in the last round, alone: a vertex whose nearest quad did not move is only
    // searched among them (it is as far as before unless one of them came nearer)
    std::vector<Triangle> moved_halves;
    std::vector<std::size_t> moved_quads;
    if(round > 0)
      for(std::size_t k = 0; k < nq; ++k)
        if(changed[k])
        {
          moved_halves.push_back(halves[2 * k]);
          moved_halves.push_back(halves[2 * k + 1]);
          moved_quads.push_back(k);
        }
    const internal::Closest_points<Triangle> moved_tree(moved_halves);
    std::vector<std::vector<std::size_t>> nearest_to(nq);   // the input vertices nearest each quad
    std::vector<Wish> wishes;
    // the searches one by one in parallel (the trees are read only), the lists in order after
    auto search_vertex = [&](std::size_t v) {
      if(round > 0 && !changed[nearest[v]])
      {
        if(moved_tree.empty()) return;
        const auto hit = moved_tree.closest_point_and_index(vertex(v));
        const double d = CGAL::to_double(CGAL::squared_distance(hit.first, vertex(v)));
        if(d < vertex_far[v]) vertex_far[v] = d, nearest[v] = moved_quads[hit.second / 2];
        return;
      }
      const auto hit = soup_tree.closest_point_and_index(vertex(v));
      vertex_far[v] = CGAL::to_double(CGAL::squared_distance(hit.first, vertex(v)));
      nearest[v] = hit.second / 2;
    };
    auto search_quad = [&](std::size_t k) {
      if(changed[k]) quad_far[k] = quad_distance(k, &quad_farthest[k]);   // else as the last round found it
    };
    internal::run_all(nv, search_vertex);
    internal::run_all(nq, search_quad);
    for(std::size_t v = 0; v < nv; ++v)
    {
      nearest_to[nearest[v]].push_back(v);
      if(vertex_far[v] > far) wishes.push_back({vertex_far[v], 2 * v, vertex(v)});
    }
    for(std::size_t k = 0; k < nq; ++k)
      if(quad_far[k] > far) wishes.push_back({quad_far[k], 2 * k + 1, input_tree.closest_point_and_index(quad_farthest[k]).first});
    std::fill(changed.begin(), changed.end(), 0);
    if(wishes.empty()) break;
    std::sort(wishes.begin(), wishes.end(), [](const Wish& a, const Wish& b) {
      return a.distance > b.distance || (a.distance == b.distance && a.key < b.key);
    });
    std::vector<char> touched(nq, 0);   // quads near a move of this round: their figures are old
    // moves corner c by `shift` and the other points of its quads (`group_quads`, their points'
    // quads) by half of it, each onto the input; kept as a single move is (the worst scaled
    // Jacobian of the quads moved, the largest distance around them); `wide`: their neighbours
    auto move_group = [&](std::size_t c, const Vec& shift, const std::vector<std::size_t>& group_quads,
                          std::vector<std::size_t>& wide, std::vector<std::size_t>& looked_at) {
      std::vector<std::size_t> group;
      for(std::size_t k : quads_at[c]) group.insert(group.end(), soup.quads[k].begin(), soup.quads[k].end());
      std::sort(group.begin(), group.end());
      group.erase(std::unique(group.begin(), group.end()), group.end());
      for(std::size_t p : group)
        if(fixed[p] || !along[p].empty() || corner[p]) return false;
      std::vector<std::size_t> w;
      for(std::size_t k : group_quads)
        for(std::size_t p : soup.quads[k]) w.insert(w.end(), quads_at[p].begin(), quads_at[p].end());
      std::sort(w.begin(), w.end());
      w.erase(std::unique(w.begin(), w.end()), w.end());
      looked_at.insert(looked_at.end(), w.begin(), w.end());
      for(std::size_t k : w)
        if(touched[k]) return false;
      double worst_before = 1, before = 0;
      for(std::size_t k : group_quads)
        worst_before = (std::min)(worst_before, internal::quad_scaled_jacobian(soup, k)), before = (std::max)(before, quad_far[k]);
      std::vector<std::size_t> nearby;
      for(std::size_t k : w) nearby.insert(nearby.end(), nearest_to[k].begin(), nearest_to[k].end());
      for(std::size_t v : nearby) before = (std::max)(before, vertex_far[v]);
      std::vector<std::array<double, 3>> old(group.size());
      std::vector<Vec> old_normal(group.size());
      for(std::size_t i = 0; i < group.size(); ++i) old[i] = soup.points[group[i]], old_normal[i] = point_normal[group[i]];
      for(double scale : {1.0, 0.5})
      {
        for(std::size_t i = 0; i < group.size(); ++i)
        {
          const P y = input_tree.closest_point_and_index(at(group[i]) + (group[i] == c ? scale : 0.5 * scale) * shift).first;
          soup.points[group[i]] = {y.x(), y.y(), y.z()};
          point_normal[group[i]] = normal_at(y);
        }
        for(std::size_t k : group_quads) renew_normal(k);
        double worst = 1;
        for(std::size_t k : group_quads) worst = (std::min)(worst, internal::quad_scaled_jacobian(soup, k));
        bool kept = worst > 0 && worst >= (std::min)(worst_before, min_jacobian);
        double after = 0;
        for(std::size_t k : group_quads)
          if(kept) kept = (after = (std::max)(after, quad_distance(k))) < before;
        for(std::size_t i = 0; kept && i < nearby.size(); ++i)
        {
          double d = std::numeric_limits<double>::infinity();
          for(std::size_t k : w) d = (std::min)(d, to_quad(vertex(nearby[i]), k));
          kept = (after = (std::max)(after, d)) < before;
        }
        if(kept) { wide = std::move(w); return true; }
        for(std::size_t i = 0; i < group.size(); ++i) soup.points[group[i]] = old[i], point_normal[group[i]] = old_normal[i];
        for(std::size_t k : group_quads) renew_normal(k);
      }
      return false;
    };
    std::size_t round_moves = 0;
    for(const Wish& w : wishes)
    {
      const auto failure = failed.find(w.key);
      if(failure != failed.end())
      {
        bool moved_since = false;
        for(std::size_t k : failure->second.second) moved_since = moved_since || moved_in[k] >= failure->second.first;
        if(!moved_since) continue;
        failed.erase(failure);
      }
      const std::size_t k0 = w.key % 2 ? w.key / 2 : soup_tree.closest_point_and_index(w.target).second / 2;
      if(touched[k0]) continue;
      std::vector<std::size_t> looked_at{k0};
      bool final = true;   // no corner skipped for figures made old by a move of this round
      // the corners of that quad (and, for an input vertex, of the quads around them), nearest first
      std::vector<std::size_t> corners;
      for(std::size_t c : soup.quads[k0])
      {
        corners.push_back(c);
        if(w.key % 2 == 0)
          for(std::size_t k : quads_at[c]) corners.insert(corners.end(), soup.quads[k].begin(), soup.quads[k].end());
      }
      std::sort(corners.begin(), corners.end());
      corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
      std::stable_sort(corners.begin(), corners.end(), [&](std::size_t a, std::size_t b) {
        return CGAL::squared_distance(at(a), w.target) < CGAL::squared_distance(at(b), w.target);
      });
      for(std::size_t c : corners)
      {
        if(fixed[c]) continue;
        // a corner of the border only onto an input border vertex within its reach (a corner
        // of the input the layout's corner missed)
        if(corner[c] && !(w.key % 2 == 0 && border_tree.squared_distance(w.target) == 0)) continue;
        bool old_figures = false;
        for(std::size_t k : quads_at[c]) old_figures = old_figures || touched[k];
        if(old_figures) { final = false; continue; }
        // around c: its quads and theirs, and the input vertices nearest them (once a move passes
        // the cheaper tests)
        std::vector<std::size_t> around, nearby;
        for(std::size_t k : quads_at[c])
          for(std::size_t p : soup.quads[k]) around.insert(around.end(), quads_at[p].begin(), quads_at[p].end());
        std::sort(around.begin(), around.end());
        around.erase(std::unique(around.begin(), around.end()), around.end());
        looked_at.insert(looked_at.end(), around.begin(), around.end());
        double before = 0, edge = 0;
        for(std::size_t k : quads_at[c]) before = (std::max)(before, quad_far[k]);
        bool vertices_read = false;
        int edges = 0;
        for(std::size_t k : quads_at[c])
          for(int a = 0; a < 4; ++a)
            if(soup.quads[k][a] == c) edge += std::sqrt(CGAL::squared_distance(at(soup.quads[k][(a + 1) % 4]), at(c))), ++edges;
        edge /= edges;
        const double worst_before = worst_jacobian(c);
        const std::array<double, 3> old = soup.points[c];
        const Vec old_normal = point_normal[c];
        const Vec u = w.target - at(c);
        const double reach = 0.5 * edge, length = std::sqrt(u.squared_length());
        const bool slides = !along[c].empty();
        auto onto = [&](const P& y) { return slides ? border_tree.closest_point_and_index(y).first : input_tree.closest_point_and_index(y).first; };
        const P step = length <= reach ? w.target : at(c) + (reach / length) * u;
        if(corner[c] && length > edge) continue;   // (a whole edge: the corners are few)
        const P first = corner[c] || (length <= reach && !slides) ? w.target : onto(step);
        // a border point: not onto another border loop across a slot
        if(slides && !corner[c] && CGAL::squared_distance(first, step) > 0.25 * CGAL::squared_distance(step, at(c))) continue;
        bool kept = false;
        std::vector<P> targets{first};   // a corner onto the input's vertex only
        if(!corner[c]) targets.push_back(onto(CGAL::midpoint(at(c), first)));
        // a border point not onto its border neighbours (the relaxation's rule; no output of the
        // issue-6 list or the benchmark set moved by it)
        std::vector<P> ends;
        for(std::size_t b : along[c]) ends.push_back(at(b));
        for(const P& y : targets)
        {
          if(!internal::apart_from_border_neighbours(at(c), y, ends)) continue;
          soup.points[c] = {y.x(), y.y(), y.z()};
          point_normal[c] = normal_at(y);
          for(std::size_t k : quads_at[c]) renew_normal(k);
          const double worst = worst_jacobian(c);
          kept = worst > 0 && worst >= (std::min)(worst_before, min_jacobian);
          if(kept && !vertices_read)
          {
            for(std::size_t k : around) nearby.insert(nearby.end(), nearest_to[k].begin(), nearest_to[k].end());
            for(std::size_t v : nearby) before = (std::max)(before, vertex_far[v]);
            vertices_read = true;
          }
          double after = 0;
          for(std::size_t k : quads_at[c])
            if(kept) kept = (after = (std::max)(after, quad_distance(k))) < before;
          for(std::size_t i = 0; kept && i < nearby.size(); ++i)
          {
            double d = std::numeric_limits<double>::infinity();
            for(std::size_t k : around) d = (std::min)(d, to_quad(vertex(nearby[i]), k));
            kept = (after = (std::max)(after, d)) < before;
          }
          if(kept) break;
          soup.points[c] = old;
          point_normal[c] = old_normal;
          for(std::size_t k : quads_at[c]) renew_normal(k);
        }
        // a cap of small quads over a tip (cow: a hoof's sole under the quads that close the
        // leg's tube): one corner drawn down makes a spike that folds them; the corner and the
        // points of its quads go together, those half as far, each back onto the input
        std::vector<std::size_t> wide;   // a group's quads and their neighbours
        if(!kept && w.key % 2 == 0 && !slides && !corner[c])
          kept = move_group(c, first - at(c), around, wide, looked_at);
        if(!kept) continue;
        for(std::size_t k : wide.empty() ? quads_at[c] : around) changed[k] = 1, moved_in[k] = round;
        ++moves, ++round_moves;
        for(std::size_t k : wide.empty() ? around : wide) touched[k] = 1;
        final = false;   // moved
        break;
      }
      if(final)
      {
        std::sort(looked_at.begin(), looked_at.end());
        looked_at.erase(std::unique(looked_at.begin(), looked_at.end()), looked_at.end());
        failed[w.key] = {round, std::move(looked_at)};
      }
    }
    if(round_moves == 0) break;
  }
  return moves;
}

namespace internal {

// The interior edges of a soup that run farther than `far` from the input (the farthest of their
// samples at a quarter, half and three quarters), farthest first, with the quads at every edge;
// edges at points that stay (`Soup_on_input`) are left out.
struct Far_edges
{
  typedef std::pair<std::size_t, std::size_t> Edge;
  std::map<Edge, std::vector<std::size_t>> edge_quads;
  std::vector<std::pair<double, Edge>> far;   // (distance, edge)

  Far_edges(const Quad_soup& soup, const Soup_on_input& on, double far_from_input) : soup_(soup), on_(on)
  {
    for(std::size_t k = 0; k < soup.quads.size(); ++k)
      for(int j = 0; j < 4; ++j) edge_quads[std::minmax(soup.quads[k][j], soup.quads[k][(j + 1) % 4])].push_back(k);
    // a sample of an edge is no farther from the input than half the edge plus its ends'
    // distance: most edges need no search
    std::vector<double> point_distance(soup.points.size(), -1.);
    auto distance_of_point = [&](std::size_t v) {
      if(point_distance[v] < 0) point_distance[v] = distance(at(v));
      return point_distance[v];
    };
    for(const auto& [e, quads] : edge_quads)
    {
      if(quads.size() != 2 || on.stays[e.first] || on.stays[e.second]) continue;
      const double half = 0.5 * std::sqrt(CGAL::squared_distance(at(e.first), at(e.second)));
      if(half + (std::max)(distance_of_point(e.first), distance_of_point(e.second)) <= far_from_input) continue;
      const double d = edge_distance(e.first, e.second);
      if(d > far_from_input) far.push_back({d, e});
    }
    std::sort(far.begin(), far.end(), [](const auto& x, const auto& y) { return x.first > y.first || (x.first == y.first && x.second < y.second); });
  }
  Soup_on_input::K::Point_3 at(std::size_t v) const
  {
    return Soup_on_input::K::Point_3(soup_.points[v][0], soup_.points[v][1], soup_.points[v][2]);
  }
  double distance(const Soup_on_input::K::Point_3& x) const { return std::sqrt(on_.input_tree.squared_distance(x)); }
  double edge_distance(std::size_t a, std::size_t b) const
  {
    double m = 0;
    for(double t : {0.25, 0.5, 0.75}) m = (std::max)(m, distance(at(a) + t * (at(b) - at(a))));
    return m;
  }
  // Whether the halves of quad q, cut either way, have their centroids nearer the input than d.
  bool halves_nearer(const std::array<std::size_t, 4>& q, double d) const
  {
    return distance(CGAL::centroid(at(q[0]), at(q[1]), at(q[2]))) < d && distance(CGAL::centroid(at(q[0]), at(q[2]), at(q[3]))) < d &&
           distance(CGAL::centroid(at(q[1]), at(q[2]), at(q[3]))) < d && distance(CGAL::centroid(at(q[0]), at(q[1]), at(q[3]))) < d;
  }
  // The hexagon a, c2, d2, b, c1, d1 (counter-clockwise) of the quads (a, b, c1, d1) and
  // (b, a, c2, d2) at edge e = {a, b} (k1, k2: the two quads), or nothing when they are not
  // consistently oriented or share more than the edge.
  std::optional<std::array<std::size_t, 6>> hexagon(std::size_t k1, std::size_t k2, const Edge& e) const
  {
    auto starting = [&](std::size_t k, std::size_t a, std::size_t b) {
      std::array<std::size_t, 4> q = soup_.quads[k];
      for(int r = 0; r < 4 && !(q[0] == a && q[1] == b); ++r) std::rotate(q.begin(), q.begin() + 1, q.end());
      return q;
    };
    std::array<std::size_t, 4> q1 = starting(k1, e.first, e.second), q2 = starting(k2, e.second, e.first);
    if(!(q1[0] == e.first && q1[1] == e.second))
    {
      q1 = starting(k1, e.second, e.first);
      q2 = starting(k2, e.first, e.second);
    }
    if(q1[1] != q2[0] || q1[0] != q2[1]) return std::nullopt;
    const std::array<std::size_t, 6> h = {q1[0], q2[2], q2[3], q1[1], q1[2], q1[3]};
    std::array<std::size_t, 6> sorted = h;
    std::sort(sorted.begin(), sorted.end());
    if(std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return std::nullopt;
    return h;
  }

private:
  const Quad_soup& soup_;
  const Soup_on_input& on_;
};

} // namespace internal

/// Rotates the interior edges of `soup` that run farther than `far` from the input (samples at a
/// quarter, half and three quarters) to another diagonal of the hexagon their two quads make:
/// quads (a, b, c1, d1) and (b, a, c2, d2) become (c2, d2, b, c1) and (c1, d1, a, c2), or
/// (d2, b, c1, d1) and (d1, a, c2, d2). Of those whose new edge is under three quarters of the old
/// edge's distance from the input, the one leaving the fewest irregular vertices is taken (then the
/// nearer), when the new quads' halves are no farther than
/// the old edge, no edge joins its ends already, neither end gets over 6 quads, and the new quads'
/// worst scaled Jacobian is over min(the old pair's, `quality`) (the relaxation after evens them;
/// with 0.3, elephant stayed at 1.22 %). Why: from a node of high valence a fan of
/// long edges cuts under a concave pocket (default call: elephant's mouth, an edge 3.3 mean edges
/// long from a node of 8 quads, 1.7 % of the diagonal off the surface), and no move of its ends
/// brings it back; the other diagonal runs along the pocket. The cost: each rotation moves a
/// quad from the edge's ends to the new one's, so irregular vertices mostly grow by two. Edges at
/// points that stay (`Soup_on_input`: borders that do not slide, interior feature lines) are left;
/// an edge along a layout side may turn (the node's fan is made of them), so `side_points` is a
/// polyline through the output's points there, not a path of its edges. Pure quads, the same
/// points, V, E and F: χ is kept. One rotation per quad a call; `changed_points` (when given)
/// flags the hexagons' corners, which the caller relaxes. Returns the quads changed (twice the
/// rotations).
inline std::size_t rotate_far_edges(Quad_soup& soup, const internal::Triangle_complex& complex, const Layout_geometry& geometry,
                                    const std::vector<std::vector<std::size_t>>& feature_polylines, double far,
                                    std::vector<char>* changed_points = nullptr, double quality = 0.1)
{
  if(geometry.point.empty() || soup.quads.empty() || !(far > 0)) return 0;
  const internal::Soup_on_input on(soup, complex, geometry, feature_polylines);
  internal::Far_edges F(soup, on, far);
  auto& edge_quads = F.edge_quads;
  std::vector<std::size_t> valence(soup.points.size(), 0);
  for(const auto& q : soup.quads)
    for(std::size_t v : q) ++valence[v];
  std::vector<char> touched(soup.quads.size(), 0);
  std::size_t changed = 0;
  for(const auto& [old_distance, e] : F.far)
  {
    const std::vector<std::size_t>& quads = edge_quads[e];
    const std::size_t k1 = quads[0], k2 = quads[1];
    if(touched[k1] || touched[k2]) continue;
    const auto hexagon = F.hexagon(k1, k2, e);
    if(!hexagon) continue;
    const std::array<std::size_t, 6>& h = *hexagon;
    const std::array<double, 3> n1 = soup.quad_normal.size() == soup.quads.size() ? soup.quad_normal[k1] : std::array<double, 3>{0, 0, 0};
    const std::array<double, 3> n2 = soup.quad_normal.size() == soup.quads.size() ? soup.quad_normal[k2] : std::array<double, 3>{0, 0, 0};
    const double old_worst = (std::min)(internal::quad_scaled_jacobian(soup, k1), internal::quad_scaled_jacobian(soup, k2));
    const std::array<std::size_t, 4> old1 = soup.quads[k1], old2 = soup.quads[k2];
    // of the two, the one that leaves fewer irregular vertices, then the nearer
    auto off_four = [](std::size_t n) { return n > 4 ? n - 4 : 4 - n; };
    double best = 0.75 * old_distance;
    std::size_t best_irregularity = std::numeric_limits<std::size_t>::max();
    int chosen = -1;
    for(int r = 1; r <= 2; ++r)
    {
      const std::size_t u = h[std::size_t(r)], w = h[std::size_t(r + 3)];
      if(u == w || edge_quads.count(std::minmax(u, w)) || valence[u] >= 6 || valence[w] >= 6) continue;
      const double d = F.edge_distance(u, w);
      const std::size_t irregularity = off_four(valence[u] + 1) + off_four(valence[w] + 1) + off_four(valence[e.first] - 1) +
                                       off_four(valence[e.second] - 1);
      if(!(d < 0.75 * old_distance) || irregularity > best_irregularity || (irregularity == best_irregularity && !(d < best))) continue;
      soup.quads[k1] = {h[std::size_t(r)], h[std::size_t(r + 1)], h[std::size_t(r + 2)], h[std::size_t(r + 3)]};
      soup.quads[k2] = {h[std::size_t(r + 3)], h[std::size_t((r + 4) % 6)], h[std::size_t((r + 5) % 6)], h[std::size_t(r)]};
      if(soup.quad_normal.size() == soup.quads.size())
        soup.quad_normal[k1] = soup.quad_normal[k2] = {n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]};
      const double worst = (std::min)(internal::quad_scaled_jacobian(soup, k1), internal::quad_scaled_jacobian(soup, k2));
      const bool near = F.halves_nearer(soup.quads[k1], old_distance) && F.halves_nearer(soup.quads[k2], old_distance);
      if(near && worst > (std::min)(old_worst, quality))
      {
        best = d;
        best_irregularity = irregularity;
        chosen = r;
      }
      soup.quads[k1] = old1;
      soup.quads[k2] = old2;
      if(soup.quad_normal.size() == soup.quads.size())
      {
        soup.quad_normal[k1] = n1;
        soup.quad_normal[k2] = n2;
      }
    }
    if(chosen < 0) continue;
    const std::size_t r = std::size_t(chosen);
    soup.quads[k1] = {h[r], h[r + 1], h[r + 2], h[r + 3]};
    soup.quads[k2] = {h[r + 3], h[(r + 4) % 6], h[(r + 5) % 6], h[r]};
    if(soup.quad_normal.size() == soup.quads.size())
      soup.quad_normal[k1] = soup.quad_normal[k2] = {n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]};
    --valence[e.first];
    --valence[e.second];
    ++valence[h[r]];
    ++valence[h[r + 3]];
    // the edge maps: the old diagonal goes, the new one comes; the hexagon's sides change quads
    edge_quads.erase(e);
    for(int j = 0; j < 6; ++j)
    {
      std::vector<std::size_t>& at_edge = edge_quads[std::minmax(h[std::size_t(j)], h[std::size_t(j + 1) % 6])];
      for(std::size_t& k : at_edge)
        if(k == k1 || k == k2)
        {
          const auto& q = soup.quads[k1];
          const bool in_k1 = std::find(q.begin(), q.end(), h[std::size_t(j)]) != q.end() && std::find(q.begin(), q.end(), h[std::size_t(j + 1) % 6]) != q.end();
          k = in_k1 ? k1 : k2;
        }
    }
    edge_quads[std::minmax(h[r], h[r + 3])] = {k1, k2};
    touched[k1] = touched[k2] = 1;
    if(changed_points)
    {
      changed_points->resize(soup.points.size(), 0);
      for(std::size_t v : h) (*changed_points)[v] = 1;
    }
    changed += 2;
  }
  return changed;
}

namespace internal {

// The points flagged in `changed` (one flag a point or fewer) and the quads' ring about them
// relaxed, then the soup fitted to the input: after a change of the connectivity.
inline void relax_and_fit_about(Quad_soup& soup, std::vector<char> changed, const Triangle_complex& complex,
                                const Layout_geometry& geometry, const std::vector<std::vector<std::size_t>>& feature_polylines)
{
  changed.resize(soup.points.size(), 0);
  std::vector<char> ring(changed);
  for(const auto& q : soup.quads)
    if(changed[q[0]] || changed[q[1]] || changed[q[2]] || changed[q[3]])
      for(std::size_t v : q) ring[v] = 1;
  relax_quad_soup(soup, complex, geometry, 3, 17, feature_polylines, ring);
  fit_quad_soup_to_input(soup, complex, geometry, feature_polylines);
}

} // namespace internal

/// Up to `rounds` rounds of rotate_far_edges() on `soup` for the edges farther than `share` of
/// `distance` (the soup's distance to the input on entry and on return, `distance_of(soup)` as the
/// caller measures it), each followed by relax_quad_soup() over the points of the rotated quads and
/// their ring and fit_quad_soup_to_input(); a round is kept when the soup is nearer the input and no
/// more of its quads are inverted. Two passes: rotations whose quads are over a scaled Jacobian of
/// 0.1 (or their old one) until a round is not kept or has nothing to turn, then rounds that also
/// take rotations down to −0.5, which the relaxation opens (a needle of two quads 6.8 mean edges
/// long from a node of valence 7 on a sphere of the stress set: every rotation's quads start
/// inverted, 1.0004 → 0.48 %; elephant is better without them, so they come second). Returns
/// the rotations kept.
template <class Distance>
std::size_t rotate_and_relax(Quad_soup& soup, const internal::Triangle_complex& complex, const Layout_geometry& geometry,
                             const std::vector<std::vector<std::size_t>>& feature_polylines, double& distance,
                             const Distance& distance_of, int rounds = 6, double share = 0.6)
{
  std::size_t rotations = 0;
  for(int round = 0, pass = 0; round < rounds && pass < 2; ++round)
  {
    Quad_soup rotated = soup;
    std::vector<char> changed;
    const std::size_t n = rotate_far_edges(rotated, complex, geometry, feature_polylines, share * distance, &changed, pass == 0 ? 0.1 : -0.5);
    if(n == 0) { ++pass; continue; }
    internal::relax_and_fit_about(rotated, changed, complex, geometry, feature_polylines);
    const double d = distance_of(rotated);
    if(!(d < distance) || internal::inverted_quads(rotated) > internal::inverted_quads(soup)) { ++pass; continue; }
    soup = std::move(rotated);
    distance = d;
    rotations += n / 2;
  }
  return rotations;
}

/// Splits the interior edges of `soup` that run farther than `far` from the input (samples at a
/// quarter, half and three quarters) by a new point p in the hexagon of their two quads: quads
/// (a, b, c1, d1) and (b, a, c2, d2), the hexagon a, c2, d2, b, c1, d1, become three quads about
/// p, joined to every other corner of it (a, d2, c1 or c2, b, d1), p at the input point nearest
/// the hexagon's centroid. Of the two, the one leaving fewer irregular vertices is taken (then
/// the nearer), when p's edges are under three quarters of the old edge's distance from the
/// input, the new quads' halves are nearer than it, and their worst scaled Jacobian is over
/// min(the old pair's, `quality`). Why: a long edge from a node of high valence that cuts under a
/// bulge whose other diagonals fold the quads (cow's muzzle: an edge 5.8 mean edges long from a
/// node of 8 quads, 1.17 % of the diagonal off; rotating it left two quads inverted) is halved
/// by p, which sits on the surface. The cost: p has three quads, and two hexagon corners gain one;
/// V + 1, E + 2, F + 1 (χ kept), pure quads. The soup's `quad_side_lines` and `diagonal_points`
/// are cleared (as after a collapse). One split per quad a call; `changed_points` (when given)
/// flags the hexagons' corners and the new points, which the caller relaxes. Returns the splits.
inline std::size_t split_far_edges(Quad_soup& soup, const internal::Triangle_complex& complex, const Layout_geometry& geometry,
                                   const std::vector<std::vector<std::size_t>>& feature_polylines, double far,
                                   std::vector<char>* changed_points = nullptr, double quality = 0.1)
{
  if(geometry.point.empty() || soup.quads.empty() || !(far > 0)) return 0;
  typedef internal::Soup_on_input::K K;
  typedef K::Point_3 P;
  const internal::Soup_on_input on(soup, complex, geometry, feature_polylines);
  internal::Far_edges F(soup, on, far);
  auto& edge_quads = F.edge_quads;
  auto at = [&](std::size_t v) { return F.at(v); };
  std::vector<std::size_t> valence(soup.points.size(), 0);
  for(const auto& q : soup.quads)
    for(std::size_t v : q) ++valence[v];
  const bool normals = soup.quad_normal.size() == soup.quads.size();
  std::vector<char> touched(soup.quads.size(), 0);
  std::size_t splits = 0;
  for(const auto& [old_distance, e] : F.far)
  {
    const std::vector<std::size_t>& quads = edge_quads[e];
    const std::size_t k1 = quads[0], k2 = quads[1];
    if(touched[k1] || touched[k2]) continue;
    const auto hexagon = F.hexagon(k1, k2, e);
    if(!hexagon) continue;
    const std::array<std::size_t, 6>& h = *hexagon;
    const double old_worst = (std::min)(internal::quad_scaled_jacobian(soup, k1), internal::quad_scaled_jacobian(soup, k2));
    const std::array<std::size_t, 4> old1 = soup.quads[k1], old2 = soup.quads[k2];
    const std::array<double, 3> n1 = normals ? soup.quad_normal[k1] : std::array<double, 3>{0., 0., 0.};
    const std::array<double, 3> n2 = normals ? soup.quad_normal[k2] : std::array<double, 3>{0., 0., 0.};
    const std::array<double, 3> n = {n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]};
    // p: the input point nearest the hexagon's centroid, a new point of the soup while trying
    K::Vector_3 sum(0, 0, 0);
    for(std::size_t v : h) sum = sum + (at(v) - CGAL::ORIGIN);
    const P p = on.input_tree.closest_point_and_index(CGAL::ORIGIN + sum / 6.).first;
    const std::size_t pi = soup.points.size();
    soup.points.push_back({p.x(), p.y(), p.z()});
    soup.quads.push_back(old1);
    if(normals) soup.quad_normal.push_back(n);
    auto irregular = [](std::size_t v) { return v != 4 ? 1 : 0; };
    double best = 0.75 * old_distance;
    int best_irregularity = std::numeric_limits<int>::max(), chosen = -1;
    for(int r = 0; r < 2; ++r)
    {
      auto H = [&](int j) { return h[std::size_t((j + r) % 6)]; };
      // p joined to H(0), H(2), H(4): H(0) and H(3) hold as many quads, H(2) and H(4) one more
      soup.quads[k1] = {H(0), H(1), H(2), pi};
      soup.quads[k2] = {H(2), H(3), H(4), pi};
      soup.quads.back() = {H(4), H(5), H(0), pi};
      if(normals) soup.quad_normal[k1] = soup.quad_normal[k2] = n;
      // the change in irregular vertices: p has three quads; the edge a–b is gone (its ends lose
      // a quad) and p's three corners gain one
      int irregularity = 1;
      for(int j = 0; j < 6; ++j)
      {
        const std::size_t now = valence[H(j)];
        const std::size_t after = now - (H(j) == e.first || H(j) == e.second ? 1 : 0) + (j % 2 == 0 ? 1 : 0);
        irregularity += irregular(after) - irregular(now);
      }
      double d = 0;
      for(int j = 0; j < 6; j += 2) d = (std::max)(d, F.edge_distance(pi, H(j)));
      if(!(d < 0.75 * old_distance) || irregularity > best_irregularity || (irregularity == best_irregularity && !(d < best))) continue;
      double worst = 1;
      bool near = true;
      for(std::size_t k : {k1, k2, soup.quads.size() - 1})
      {
        worst = (std::min)(worst, internal::quad_scaled_jacobian(soup, k));
        near = near && F.halves_nearer(soup.quads[k], old_distance);
      }
      if(near && worst > (std::min)(old_worst, quality))
      {
        best = d;
        best_irregularity = irregularity;
        chosen = r;
      }
    }
    if(chosen < 0)
    {
      soup.points.pop_back();
      soup.quads.pop_back();
      soup.quads[k1] = old1;
      soup.quads[k2] = old2;
      if(normals)
      {
        soup.quad_normal.pop_back();
        soup.quad_normal[k1] = n1;
        soup.quad_normal[k2] = n2;
      }
      continue;
    }
    auto H = [&](int j) { return h[std::size_t((j + chosen) % 6)]; };
    soup.quads[k1] = {H(0), H(1), H(2), pi};
    soup.quads[k2] = {H(2), H(3), H(4), pi};
    soup.quads.back() = {H(4), H(5), H(0), pi};
    if(!soup.quad_patch.empty()) soup.quad_patch.push_back(soup.quad_patch[k1]);
    --valence[e.first];
    --valence[e.second];
    for(int j = 0; j < 6; j += 2) ++valence[H(j)];
    valence.push_back(3);
    edge_quads.erase(e);
    touched[k1] = touched[k2] = 1;
    touched.push_back(1);
    if(changed_points)
    {
      changed_points->resize(soup.points.size(), 0);
      for(std::size_t v : h) (*changed_points)[v] = 1;
      (*changed_points)[pi] = 1;
    }
    ++splits;
  }
  if(splits > 0)
  {
    soup.quad_side_lines.clear();
    soup.diagonal_points.clear();
  }
  return splits;
}

/// Up to `rounds` rounds of split_far_edges() on `soup` for the edges farther than `share` of the
/// distance and than `least`, each relaxed about the new quads and fitted (as in
/// rotate_and_relax()), until `distance` (the soup's, `distance_of(soup)` as the caller measures
/// it, on entry and on return) is at most `enough`. A round goes on from the last even when that
/// was farther (a split may first leave its quads' other long sides far, which the next round
/// splits), while no more quads are inverted than in the soup kept; the nearest soup is kept.
/// Returns the splits it holds.
template <class Distance>
std::size_t split_and_relax(Quad_soup& soup, const internal::Triangle_complex& complex, const Layout_geometry& geometry,
                            const std::vector<std::vector<std::size_t>>& feature_polylines, double& distance,
                            const Distance& distance_of, double least, double enough, int rounds = 3, double share = 0.6)
{
  std::size_t splits = 0, splits_now = 0;
  if(!(distance > enough)) return 0;
  Quad_soup current = soup;
  double current_distance = distance;
  for(int round = 0; round < rounds && distance > enough; ++round)
  {
    Quad_soup split = current;
    std::vector<char> changed;
    const std::size_t n = split_far_edges(split, complex, geometry, feature_polylines, (std::max)(least, share * current_distance), &changed, -0.5);
    if(n == 0) break;
    internal::relax_and_fit_about(split, changed, complex, geometry, feature_polylines);
    const double d = distance_of(split);
    if(internal::inverted_quads(split) > internal::inverted_quads(soup)) break;
    current = std::move(split);
    current_distance = d;
    splits_now += n;
    if(d < distance)
    {
      soup = current;
      distance = d;
      splits = splits_now;
    }
  }
  return splits;
}

/// Writes `soup` into `out` (a model of `MutableFaceGraph`, cleared first).
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the output's points; default: its `vertex_point` map.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Quadrangulation_failure if the soup is not a valid polygon mesh.
template <class PolygonMesh, class NamedParameters = parameters::Default_named_parameters>
void quad_soup_to_mesh(const Quad_soup& soup, PolygonMesh& out, const NamedParameters& np = parameters::default_values())
{
  typedef typename GetVertexPointMap<PolygonMesh, NamedParameters>::type VPM;
  typedef typename boost::property_traits<VPM>::value_type Point;
  std::vector<Point> points;
  points.reserve(soup.points.size());
  for(const auto& p : soup.points) points.emplace_back(p[0], p[1], p[2]);
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(soup.quads.size());
  for(const auto& q : soup.quads) polygons.emplace_back(q.begin(), q.end());
  for(const auto& q : polygons)
    for(std::size_t a = 0; a < 4; ++a)
      for(std::size_t b = a + 1; b < 4; ++b)
        if(q[a] == q[b]) throw Quadrangulation_failure("quad extraction: a quad has a repeated corner");
  if(!Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons))
    throw Quadrangulation_failure("quad extraction: the quads do not form a manifold polygon mesh");
  clear(out);
  Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, out, parameters::default_values(),
                                                        parameters::vertex_point_map(
                                                          parameters::choose_parameter(
                                                            parameters::get_parameter(np, internal_np::vertex_point),
                                                            get_property_map(vertex_point, out))));
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
