// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 5a': the patch labelling of a Morse–Smale complex's quasi-dual quads, ready for
// Quad_layout. Morse_smale_complex's quasi-dual face sets split each cell by breadth-first
// fronts from its two saddles; such fronts are skewed by the mesh's edge directions and end
// near, not at, the cell's extrema, so patches get 5 or 6 corners. Here each cell is split by
// its max–min diagonal as a shortest path between node vertices (Dong et al. 2006; msc2d
// traces the same path), so all quads of an extremum meet at its node.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_QUASI_DUAL_LAYOUT_H
#define CGAL_SPECTRAL_QUADRANGULATION_QUASI_DUAL_LAYOUT_H

#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/Quad_layout.h>
#include <CGAL/Spectral_quadrangulation/parameterization.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <set>
#include <tuple>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// A face labelling and the vertices to keep as nodes, for `Quad_layout(C, face_patch, nodes)`.
struct Layout_labels
{
  std::vector<std::size_t> face_patch;
  std::vector<std::size_t> nodes;
  std::size_t diagonals = 0;          // cells split by a path
  std::size_t missing_diagonals = 0;  // cells with no path (blocked, or no extremum)
  std::vector<std::size_t> missing_cells;
  std::size_t regions = 0;            // face sets between the paths (= quads when all is well)
};

/// The quasi-dual labelling of `msc` by diagonals: each primal cell is split along a shortest path (edge
/// lengths `edge_length`, one per edge of `msc.triangle_complex()`) from its maximum's node to
/// its minimum's node, through the cell where it can; the paths of different cells share no
/// vertex but nodes. The faces between the paths form the quads; each region takes the label
/// `msc.quasi_dual_quad` gives most of its faces.
namespace internal {

// Node vertices: a minimum's vertex, a maximum face's highest vertex (max_node: per face).
template <class TriangleMesh>
std::vector<std::size_t> node_vertices(const Morse_smale_complex<TriangleMesh>& msc, std::vector<std::size_t>& max_node)
{
  const Triangle_complex& C = msc.triangle_complex();
  const auto order = msc.order();
  std::vector<std::size_t> nodes(msc.minima());
  max_node.assign(C.number_of_faces(), no_cell);
  for(std::size_t t : msc.maxima())
  {
    std::size_t top = C.face_vertices[t][0];
    for(std::size_t v : C.face_vertices[t]) if(order(top, v)) top = v;
    max_node[t] = top;
    nodes.push_back(top);
  }
  return nodes;
}

} // namespace internal

namespace internal {

// Local planar coordinates of the vertices within `depth` of x, by unfolding faces from x
// with the edge lengths (deterministic face order).
inline std::map<std::size_t, std::array<double, 2>> unfold_disk(const Triangle_complex& C, const std::vector<double>& edge_length,
                                                                std::size_t x, const std::map<std::size_t, int>& depth)
{
  std::map<std::size_t, std::array<double, 2>> uv;
  auto inside = [&](std::size_t t) {
    for(std::size_t v : C.face_vertices[t]) if(!depth.count(v)) return false;
    return true;
  };
  auto length = [&](std::size_t t, std::size_t k) { return edge_length[C.face_edges[t][k]]; };   // (v_{k−1}, v_k)
  // place vertex k of face t, left of v_{k+1} → v_{k+2}: |v_k v_{k+1}| is edge k+1, |v_{k+2} v_k| edge k
  auto place = [&](std::size_t t, std::size_t k) {
    const auto pa = uv[C.face_vertices[t][(k + 1) % 3]], pb = uv[C.face_vertices[t][(k + 2) % 3]];
    const double d = std::hypot(pb[0] - pa[0], pb[1] - pa[1]);
    const double la = length(t, (k + 1) % 3), lb = length(t, k);
    const double along = d > 0 ? (la * la - lb * lb + d * d) / (2 * d) : 0.;
    const double height = std::sqrt((std::max)(0., la * la - along * along));
    const double ux = d > 0 ? (pb[0] - pa[0]) / d : 1., uy = d > 0 ? (pb[1] - pa[1]) / d : 0.;
    uv[C.face_vertices[t][k]] = {pa[0] + along * ux - height * uy, pa[1] + along * uy + height * ux};
  };
  const std::size_t t0 = C.vertex_faces[x].front();
  std::size_t kx = 0;
  while(C.face_vertices[t0][kx] != x) ++kx;
  uv[x] = {0., 0.};
  uv[C.face_vertices[t0][(kx + 1) % 3]] = {length(t0, (kx + 1) % 3), 0.};
  place(t0, (kx + 2) % 3);
  std::vector<std::size_t> queue{t0};
  std::set<std::size_t> done{t0};
  for(std::size_t head = 0; head < queue.size(); ++head)
  {
    const std::size_t t = queue[head];
    for(std::size_t e : C.face_edges[t])
    {
      const std::size_t u = C.other_face(e, t);
      if(u == no_cell || done.count(u) || !inside(u)) continue;
      done.insert(u);
      for(std::size_t k = 0; k < 3; ++k)
        if(!uv.count(C.face_vertices[u][k])) place(u, k);
      queue.push_back(u);
    }
  }
  return uv;
}

} // namespace internal

namespace internal {

// What the diagonal router needs, on whatever complex it routes on (the mesh itself, or its
// barycentric subdivision).
struct Diagonal_problem
{
  const Triangle_complex* complex = nullptr;
  std::vector<double> edge_length;
  std::vector<std::size_t> nodes;
  std::vector<std::size_t> cell_max, cell_min;                 // node vertices (none: no diagonal)
  std::vector<std::vector<std::size_t>> cell_saddles;          // quad ids of each cell's saddles
  std::vector<std::size_t> saddle_face;                        // a face inside each quad
  std::vector<unsigned char> blocked;                          // nodes and saddle vertices
  std::vector<std::size_t> vertex_cell;                        // the cell of all faces/flags at v
  std::vector<unsigned char> mixed;
  std::vector<std::vector<std::size_t>> cell_vertices, arc_vertices;   // sorted
  std::vector<std::size_t> face_vote;                          // fallback label per face
};

inline Layout_labels route_diagonals(const Diagonal_problem& P)
{
  const Triangle_complex& C = *P.complex;
  const std::vector<double>& edge_length = P.edge_length;
  const std::size_t F = C.number_of_faces(), V = C.number_of_vertices(), none = no_cell;
  Layout_labels L;
  L.nodes = P.nodes;
  std::vector<unsigned char> blocked = P.blocked, wall(C.number_of_edges(), 0);
  const std::vector<std::size_t>& vertex_cell = P.vertex_cell;
  const std::vector<unsigned char>& mixed = P.mixed;
  const auto& cell_vertices = P.cell_vertices;
  const std::size_t cells = P.cell_max.size();
  // the one-ring of a node is kept for the diagonals that end there: one passing by could
  // close the ring and leave no way in for the others
  std::vector<std::array<std::size_t, 2>> ring_node(V, {none, none});
  for(std::size_t x : L.nodes)
    for(std::size_t e : C.vertex_edges[x])
    {
      auto& r = ring_node[C.other_vertex(e, x)];
      (r[0] == none ? r[0] : r[1]) = x;
    }
  std::vector<double> dist(V, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> parent(V, none), touched;
  std::vector<unsigned char> allowed(V, 0);
  // shortest path M → m through allowed, unblocked vertices (m itself may be blocked); with
  // `cost`, vertices not of the cell cost more (a diagonal out of its cell follows the cell
  // borders, where its merged separatrices run)
  std::vector<double> cost(V, 1.);
  auto route = [&](std::size_t M, std::size_t m) {
    typedef std::pair<double, std::size_t> Item;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    dist[M] = 0;
    touched.push_back(M);
    queue.emplace(0., M);
    while(!queue.empty())
    {
      const auto [d, v] = queue.top();
      queue.pop();
      if(v == m) break;
      if(d > dist[v]) continue;
      for(std::size_t e : C.vertex_edges[v])
      {
        const std::size_t w = C.other_vertex(e, v);
        if(w != m && (blocked[w] || !allowed[w])) continue;
        const auto& r = ring_node[w];
        if(w != m && r[0] != none && r[0] != M && r[0] != m && (r[1] == none || (r[1] != M && r[1] != m))) continue;
        const double nd = d + cost[w] * edge_length[e];
        if(nd < dist[w]) { dist[w] = nd; parent[w] = v; touched.push_back(w); queue.emplace(nd, w); }
      }
    }
    std::vector<std::size_t> path;
    if(parent[m] != none || M == m)
      for(std::size_t v = m;; v = parent[v]) { path.push_back(v); if(v == M) break; }
    for(std::size_t v : touched) { dist[v] = std::numeric_limits<double>::infinity(); parent[v] = none; }
    touched.clear();
    return path;
  };
  auto set_walls = [&](const std::vector<std::size_t>& path, unsigned char on) {
    for(std::size_t i = 0; i + 1 < path.size(); ++i)
    {
      for(std::size_t e : C.vertex_edges[path[i]]) if(C.other_vertex(e, path[i]) == path[i + 1]) wall[e] = on;
      if(i > 0) blocked[path[i]] = on;
    }
  };
  // regions: face sets between the walls
  std::vector<std::size_t> region(F, none), stack;
  std::size_t number_of_regions = 0;
  auto flood = [&]() {
    std::fill(region.begin(), region.end(), none);
    number_of_regions = 0;
    for(std::size_t seed = 0; seed < F; ++seed)
    {
      if(region[seed] != none) continue;
      region[seed] = number_of_regions;
      stack.assign(1, seed);
      while(!stack.empty())
      {
        const std::size_t t = stack.back();
        stack.pop_back();
        for(std::size_t e : C.face_edges[t])
        {
          const std::size_t u = C.other_face(e, t);
          if(u != none && !wall[e] && region[u] == none) { region[u] = number_of_regions; stack.push_back(u); }
        }
      }
      ++number_of_regions;
    }
  };
  std::vector<unsigned char> done(cells, 0);
  // passes 0 and 1: each diagonal inside its cell (its flags' vertices), then also along its
  // border; cells thinner than that (merged separatrices) wait for pass 2
  for(int pass = 0; pass < 2; ++pass)
    for(std::size_t c = 0; c < cells; ++c)
    {
      if(done[c]) continue;
      const std::size_t M = P.cell_max[c], m = P.cell_min[c];
      if(M == none || m == none || M == m) { done[c] = 1; ++L.missing_diagonals; L.missing_cells.push_back(c); continue; }
      for(std::size_t v : cell_vertices[c]) allowed[v] = pass == 1 || vertex_cell[v] == c;
      const std::vector<std::size_t> path = route(M, m);
      for(std::size_t v : cell_vertices[c]) allowed[v] = 0;
      if(path.empty()) continue;
      set_walls(path, 1);
      done[c] = 1;
      ++L.diagonals;
    }
  // pass 2: a diagonal left is needed only if its cell's two saddles still share a region;
  // it is routed inside that region
  flood();
  for(std::size_t c = 0; c < cells; ++c)
  {
    if(done[c]) continue;
    const auto& sad = P.cell_saddles[c];
    if(sad.size() < 2) { ++L.missing_diagonals; L.missing_cells.push_back(c); continue; }
    auto saddle_region = [&](std::size_t k) { return region[P.saddle_face[k]]; };
    const std::size_t r = saddle_region(sad[0]);
    if(saddle_region(sad[1]) != r) { ++L.diagonals; continue; }   // already apart: a parallel diagonal does it
    const std::size_t M = P.cell_max[c], m = P.cell_min[c];
    std::vector<std::size_t> region_vertices;
    for(std::size_t t = 0; t < F; ++t)
      if(region[t] == r) for(std::size_t v : C.face_vertices[t]) { if(!allowed[v]) region_vertices.push_back(v); allowed[v] = 1; }
    for(std::size_t v : region_vertices) cost[v] = mixed[v] ? 8. : 64.;
    // the cell's own separatrices (where a thin cell's sides have merged), then its flags
    const std::vector<std::size_t>& arc_vertices = P.arc_vertices[c];
    for(std::size_t v : arc_vertices) cost[v] = (std::min)(cost[v], 2.);
    for(std::size_t v : cell_vertices[c]) cost[v] = 1.;
    bool ok = false;
    for(int attempt = 0; attempt < 4 && !ok; ++attempt)
    {
      const std::vector<std::size_t> path = route(M, m);
      if(path.empty()) break;
      const std::size_t before = number_of_regions;
      set_walls(path, 1);
      flood();
      // kept if it separates the saddles, or if it cuts the region without splitting it
      // (a region that is not a disk yet, like a torus with holes, needs such cuts first)
      ok = saddle_region(sad[0]) != saddle_region(sad[1]) || number_of_regions == before;
      if(ok) break;
      set_walls(path, 0);
      for(std::size_t i = 1; i + 1 < path.size(); ++i) allowed[path[i]] = 0;
    }
    for(std::size_t v : region_vertices) { allowed[v] = 0; cost[v] = 1.; }
    for(std::size_t v : arc_vertices) cost[v] = 1.;
    for(std::size_t v : cell_vertices[c]) cost[v] = 1.;
    if(ok) ++L.diagonals;
    else { ++L.missing_diagonals; L.missing_cells.push_back(c); flood(); }
  }
  flood();
  // each region takes the quad of the saddle edge inside it, else (no saddle, or several)
  // the quasi-dual quad most of its faces are in
  L.face_patch.assign(F, none);
  std::vector<std::vector<std::size_t>> members(number_of_regions);
  for(std::size_t t = 0; t < F; ++t) members[region[t]].push_back(t);
  L.regions = number_of_regions;
  std::vector<std::size_t> region_label(number_of_regions, none), saddles_in(number_of_regions, 0);
  for(std::size_t k = 0; k < P.saddle_face.size(); ++k)
  {
    const std::size_t r = region[P.saddle_face[k]];
    ++saddles_in[r];
    region_label[r] = k;
  }
  std::map<std::size_t, std::size_t> votes;
  for(std::size_t r = 0; r < members.size(); ++r)
  {
    if(saddles_in[r] != 1)
    {
      votes.clear();
      for(std::size_t t : members[r]) if(P.face_vote[t] != none) ++votes[P.face_vote[t]];
      std::size_t best = 0, best_votes = 0;
      for(const auto& [label, n] : votes) if(n > best_votes) { best = label; best_votes = n; }
      region_label[r] = best;
    }
    for(std::size_t t : members[r]) L.face_patch[t] = region_label[r];
  }
  return L;
}

} // namespace internal

/// The quasi-dual labelling of `msc` by diagonals: each primal cell is split along a shortest
/// path (edge lengths `edge_length`, one per edge of `msc.triangle_complex()`) from its
/// maximum's node to its minimum's node, through the cell where it can; the paths of different
/// cells share no vertex but nodes. The faces between the paths form the quads; each region
/// takes the quad of the saddle inside it (else the one `msc.quasi_dual_quad` gives most of
/// its faces).
template <class TriangleMesh>
Layout_labels quasi_dual_labels_by_paths(const Morse_smale_complex<TriangleMesh>& msc, const std::vector<double>& edge_length)
{
  const internal::Triangle_complex& C = msc.triangle_complex();
  const std::size_t F = C.number_of_faces(), V = C.number_of_vertices(), none = internal::no_cell;
  internal::Diagonal_problem P;
  P.complex = &C;
  P.edge_length = edge_length;
  std::vector<std::size_t> max_node;
  P.nodes = internal::node_vertices(msc, max_node);
  P.blocked.assign(V, 0);
  for(std::size_t v : P.nodes) P.blocked[v] = 1;
  // a diagonal must pass no saddle: each saddle stays inside its own quad
  for(std::size_t e : msc.saddles()) for(std::size_t v : C.edge_vertices[e]) P.blocked[v] = 1;
  for(std::size_t e : msc.saddles()) P.saddle_face.push_back(C.edge_faces[e][0]);
  std::map<std::size_t, std::size_t> quad_of;
  for(std::size_t k = 0; k < msc.saddles().size(); ++k) quad_of[msc.saddles()[k]] = k;
  const std::size_t cells = msc.number_of_cells();
  P.cell_max.assign(cells, none);
  P.cell_min.assign(cells, none);
  P.cell_saddles.assign(cells, {});
  for(std::size_t c = 0; c < cells; ++c)
  {
    if(msc.cell_maximum(c) != none) P.cell_max[c] = max_node[msc.cell_maximum(c)];
    P.cell_min[c] = msc.cell_minimum(c);
    for(std::size_t e : msc.cell_saddles(c)) P.cell_saddles[c].push_back(quad_of[e]);
  }
  // per vertex: the cell of all its flags (none when they differ), and the cells it touches
  P.vertex_cell.assign(V, none);
  P.mixed.assign(V, 0);
  P.cell_vertices.assign(cells, {});
  for(std::size_t fl = 0; fl < 6 * F; ++fl)
  {
    const std::size_t t = fl / 6, k = (fl % 6) / 2;
    const std::size_t v = C.face_vertices[t][fl % 2 == 0 ? k : (k + 2) % 3], c = msc.flag_cell(fl);
    if(P.vertex_cell[v] == none && !P.mixed[v]) P.vertex_cell[v] = c;
    else if(P.vertex_cell[v] != c) { P.vertex_cell[v] = none; P.mixed[v] = 1; }
    P.cell_vertices[c].push_back(v);
  }
  for(auto& cv : P.cell_vertices) { std::sort(cv.begin(), cv.end()); cv.erase(std::unique(cv.begin(), cv.end()), cv.end()); }
  // each cell's own separatrices: to a thin cell's extremum its sides have merged there
  P.arc_vertices.assign(cells, {});
  std::map<std::tuple<std::size_t, std::size_t, bool>, std::vector<std::size_t>> arcs;   // (saddle, extremum, ascending)
  for(const Separatrix& sep : msc.separatrices())
  {
    auto& a = arcs[{sep.saddle, sep.extremum, sep.ascending}];
    if(sep.ascending) { for(std::size_t t : sep.cells) for(std::size_t v : C.face_vertices[t]) a.push_back(v); }
    else a.insert(a.end(), sep.cells.begin(), sep.cells.end());
  }
  for(std::size_t c = 0; c < cells; ++c)
    for(std::size_t e : msc.cell_saddles(c))
      for(bool up : {true, false})
      {
        const auto it = arcs.find({e, up ? msc.cell_maximum(c) : msc.cell_minimum(c), up});
        if(it != arcs.end()) P.arc_vertices[c].insert(P.arc_vertices[c].end(), it->second.begin(), it->second.end());
      }
  P.face_vote.resize(F);
  for(std::size_t t = 0; t < F; ++t) P.face_vote[t] = msc.quasi_dual_quad(t);
  return internal::route_diagonals(P);
}

namespace internal {

// Relabels the faces of a disk around each node as a "pie": each takes the label of the face
// just outside the disk nearest in polar angle (in the disk's unfolding). The disk reaches
// one ring past the farthest junction nearest to the node, and stays clear of other nodes.
inline void pie_at_nodes(const Triangle_complex& C, const std::vector<double>& edge_length, Layout_labels& L)
{
  const std::size_t V = C.number_of_vertices(), none = no_cell;
  // nearest node (in rings) of every vertex, and each node's farthest junction and nearest rival
  std::vector<std::size_t> nearest(V, none);
  std::vector<int> dist(V, -1);
  std::vector<std::size_t> frontier;
  for(std::size_t x : L.nodes) if(nearest[x] == none) { nearest[x] = x; dist[x] = 0; frontier.push_back(x); }
  for(std::size_t head = 0; head < frontier.size(); ++head)
  {
    const std::size_t v = frontier[head];
    for(std::size_t e : C.vertex_edges[v])
    {
      const std::size_t w = C.other_vertex(e, v);
      if(dist[w] < 0) { dist[w] = dist[v] + 1; nearest[w] = nearest[v]; frontier.push_back(w); }
    }
  }
  std::map<std::size_t, int> reach, rival;
  for(std::size_t x : L.nodes) { reach[x] = 1; rival[x] = 1 << 30; }
  const Quad_layout junctions(C, L.face_patch);
  for(std::size_t j : junctions.nodes()) if(nearest[j] != none) reach[nearest[j]] = (std::max)(reach[nearest[j]], dist[j] + 1);
  for(std::size_t e = 0; e < C.number_of_edges(); ++e)
  {
    const std::size_t a = C.edge_vertices[e][0], b = C.edge_vertices[e][1];
    if(nearest[a] == nearest[b] || nearest[a] == none || nearest[b] == none) continue;
    const int d = dist[a] + dist[b] + 1;
    rival[nearest[a]] = (std::min)(rival[nearest[a]], d);
    rival[nearest[b]] = (std::min)(rival[nearest[b]], d);
  }
  const std::vector<std::size_t> original = L.face_patch;
  for(std::size_t x : L.nodes)
  {
    const int k = (std::min)(reach[x], (rival[x] - 1) / 2);
    if(k < 1) continue;
    std::map<std::size_t, int> depth{{x, 0}};
    std::vector<std::size_t> ring{x};
    for(int d = 1; d <= k + 1; ++d)
    {
      std::vector<std::size_t> next;
      for(std::size_t v : ring)
        for(std::size_t e : C.vertex_edges[v])
        {
          const std::size_t w = C.other_vertex(e, v);
          if(!depth.count(w)) { depth[w] = d; next.push_back(w); }
        }
      ring.swap(next);
    }
    const auto uv = unfold_disk(C, edge_length, x, depth);
    std::set<std::size_t> candidates;
    for(const auto& [v, d] : depth) if(d <= k) for(std::size_t t : C.vertex_faces[v]) candidates.insert(t);
    std::vector<std::size_t> disk;
    std::vector<std::pair<double, std::size_t>> outside;   // (polar angle, label)
    bool complete = true;
    for(std::size_t t : candidates)
    {
      bool all = true;
      double cx = 0, cy = 0;
      for(std::size_t v : C.face_vertices[t])
      {
        const auto it = uv.find(v);
        if(it == uv.end()) { complete = false; break; }
        cx += it->second[0];
        cy += it->second[1];
        all = all && depth.at(v) <= k;
      }
      if(!complete) break;
      if(all) disk.push_back(t);
      else outside.emplace_back(std::atan2(cy, cx), original[t]);
    }
    if(!complete || outside.empty()) continue;
    for(std::size_t t : disk)
    {
      double cx = 0, cy = 0;
      for(std::size_t v : C.face_vertices[t]) { cx += uv.at(v)[0]; cy += uv.at(v)[1]; }
      const double a = std::atan2(cy, cx);
      double best_gap = 1e300;
      for(const auto& [b, label] : outside)
      {
        double gap = std::abs(a - b);
        gap = (std::min)(gap, 2 * CGAL_PI - gap);
        if(gap < best_gap) { best_gap = gap; L.face_patch[t] = label; }
      }
    }
  }
}

} // namespace internal

/// The quasi-dual labelling of `msc` by fronts: Morse_smale_complex's quasi-dual face sets,
/// whose junctions cluster near each extremum, with the faces of a disk around each node
/// relabelled as a "pie" (each takes the label of the nearest face just outside the disk, by
/// polar angle in the disk's unfolding). The disk reaches one ring past the node's farthest
/// junction, and stays clear of the other nodes.
template <class TriangleMesh>
Layout_labels quasi_dual_labels_by_fronts(const Morse_smale_complex<TriangleMesh>& msc, const std::vector<double>& edge_length)
{
  const internal::Triangle_complex& C = msc.triangle_complex();
  const std::size_t F = C.number_of_faces(), V = C.number_of_vertices(), none = internal::no_cell;
  Layout_labels L;
  L.face_patch.resize(F);
  for(std::size_t t = 0; t < F; ++t) L.face_patch[t] = msc.quasi_dual_quad(t);
  for(bool changed = true; changed;)   // faces of no quad take a neighbour's label
  {
    changed = false;
    for(std::size_t t = 0; t < F; ++t)
      if(L.face_patch[t] == none)
        for(std::size_t e : C.face_edges[t])
        {
          const std::size_t u = C.other_face(e, t);
          if(u != none && L.face_patch[u] != none) { L.face_patch[t] = L.face_patch[u]; changed = true; break; }
        }
  }
  std::vector<std::size_t> max_node;
  L.nodes = internal::node_vertices(msc, max_node);
  internal::pie_at_nodes(C, edge_length, L);
  return L;
}

/// The barycentric subdivision of a triangle complex, with its geometry: vertex v < V is a
/// mesh vertex, V + e the midpoint of edge e, V + E + t the centre of face t; face
/// 6t + 2k + j is the flag (face t, its edge k, vertex k (j = 0) or k − 1 (j = 1)) of
/// Morse_smale_complex, so its cells are exact face sets here. Same surface, same geometry.
struct Barycentric_subdivision
{
  internal::Triangle_complex complex;
  Layout_geometry geometry;
};

inline std::unique_ptr<Barycentric_subdivision> make_barycentric_subdivision(const internal::Triangle_complex& C,
                                                                             const Layout_geometry& G)
{
  const std::size_t V = C.number_of_vertices(), E = C.number_of_edges(), F = C.number_of_faces(), none = internal::no_cell;
  auto out = std::make_unique<Barycentric_subdivision>();
  internal::Triangle_complex& R = out->complex;
  Layout_geometry& RG = out->geometry;
  const std::size_t RV = V + E + F;
  R.vertex_edges.assign(RV, {});
  R.vertex_faces.assign(RV, {});
  R.face_vertices.resize(6 * F);
  R.face_edges.resize(6 * F);
  RG.cotangent.resize(6 * F);
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> edge_id;
  auto edge_of = [&](std::size_t a, std::size_t b, double length) {
    const auto key = std::minmax(a, b);
    const auto it = edge_id.find(key);
    if(it != edge_id.end()) return it->second;
    const std::size_t e = R.edge_vertices.size();
    R.edge_vertices.push_back({a, b});
    R.edge_faces.push_back({none, none});
    R.vertex_edges[a].push_back(e);
    R.vertex_edges[b].push_back(e);
    RG.edge_length.push_back(length);
    edge_id.emplace(key, e);
    return e;
  };
  for(std::size_t t = 0; t < F; ++t)
  {
    // the face in the plane, from its edge lengths (edge k joins v_{k−1} and v_k)
    const double l0 = G.edge_length[C.face_edges[t][0]], l1 = G.edge_length[C.face_edges[t][1]], l2 = G.edge_length[C.face_edges[t][2]];
    std::array<std::array<double, 2>, 3> P;
    P[0] = {0., 0.};
    P[1] = {l1, 0.};
    const double x = l1 > 0 ? (l0 * l0 - l2 * l2 + l1 * l1) / (2 * l1) : 0.;
    P[2] = {x, std::sqrt((std::max)(0., l0 * l0 - x * x))};
    const std::array<double, 2> centre{(P[0][0] + P[1][0] + P[2][0]) / 3, (P[0][1] + P[1][1] + P[2][1]) / 3};
    for(std::size_t k = 0; k < 3; ++k)
      for(std::size_t j = 0; j < 2; ++j)
      {
        const std::size_t fl = 6 * t + 2 * k + j, e = C.face_edges[t][k];
        const std::size_t a = C.face_vertices[t][(k + 2) % 3], b = C.face_vertices[t][k];
        const std::array<double, 2> pm{(P[(k + 2) % 3][0] + P[k][0]) / 2, (P[(k + 2) % 3][1] + P[k][1]) / 2};
        std::array<std::size_t, 3> v;
        std::array<std::array<double, 2>, 3> q;
        if(j == 0) { v = {V + e, b, V + E + t}; q = {pm, P[k], centre}; }
        else { v = {a, V + e, V + E + t}; q = {P[(k + 2) % 3], pm, centre}; }
        R.face_vertices[fl] = v;
        for(std::size_t i = 0; i < 3; ++i)
        {
          const auto& p0 = q[(i + 2) % 3];
          const auto& p1 = q[i];
          const std::size_t re = edge_of(v[(i + 2) % 3], v[i], std::hypot(p1[0] - p0[0], p1[1] - p0[1]));
          R.face_edges[fl][i] = re;
          auto& ef = R.edge_faces[re];
          (ef[0] == none ? ef[0] : ef[1]) = fl;
          R.vertex_faces[v[i]].push_back(fl);
          // cotangent at corner i
          const auto& o = q[i];
          const auto& u = q[(i + 1) % 3];
          const auto& w = q[(i + 2) % 3];
          const double ax = u[0] - o[0], ay = u[1] - o[1], bx = w[0] - o[0], by = w[1] - o[1];
          const double cross = std::abs(ax * by - ay * bx);
          RG.cotangent[fl][i] = cross > 0 ? (ax * bx + ay * by) / cross : 0.;
        }
      }
  }
  if(!G.point.empty())
  {
    RG.point.resize(RV);
    for(std::size_t v = 0; v < V; ++v) RG.point[v] = G.point[v];
    for(std::size_t e = 0; e < E; ++e)
      for(int d = 0; d < 3; ++d) RG.point[V + e][d] = 0.5 * (G.point[C.edge_vertices[e][0]][d] + G.point[C.edge_vertices[e][1]][d]);
    for(std::size_t t = 0; t < F; ++t)
      for(int d = 0; d < 3; ++d)
        RG.point[V + E + t][d] = (G.point[C.face_vertices[t][0]][d] + G.point[C.face_vertices[t][1]][d] + G.point[C.face_vertices[t][2]][d]) / 3;
  }
  return out;
}

namespace internal {

// The vertices of the barycentric subdivision a separatrix runs through: its saddle's edge
// midpoint, then vertices and edge midpoints (descending) or face centres and the midpoints of
// the edges between them (ascending).
template <class Fn>
void for_each_subdivision_vertex(const Triangle_complex& C, const Separatrix& sep, Fn fn)
{
  const std::size_t V = C.number_of_vertices(), E = C.number_of_edges();
  fn(V + sep.saddle);
  for(std::size_t i = 0; i < sep.cells.size(); ++i)
  {
    const std::size_t x = sep.cells[i];
    fn(sep.ascending ? V + E + x : x);
    if(i + 1 == sep.cells.size()) break;
    const std::size_t y = sep.cells[i + 1];
    if(sep.ascending) { for(std::size_t e : C.face_edges[x]) if(C.other_face(e, x) == y) fn(V + e); }
    else { for(std::size_t e : C.vertex_edges[x]) if(C.other_vertex(e, x) == y) fn(V + e); }
  }
}

} // namespace internal

/// Flags the vertices of the barycentric subdivision of `msc`'s complex that lie on its
/// separatrices (vertices and edge midpoints of the descending ones; face centres and the
/// midpoints between them of the ascending ones): the `cluster_path` of Quad_layout.
template <class TriangleMesh>
std::vector<unsigned char> separatrix_vertices_on_subdivision(const Morse_smale_complex<TriangleMesh>& msc)
{
  const internal::Triangle_complex& C = msc.triangle_complex();
  const std::size_t V = C.number_of_vertices(), E = C.number_of_edges();
  std::vector<unsigned char> on(V + E + C.number_of_faces(), 0);
  for(const Separatrix& sep : msc.separatrices())
  {
    internal::for_each_subdivision_vertex(C, sep, [&](std::size_t v) { on[v] = 1; });
  }
  return on;
}

/// The quasi-dual labelling of `msc` on the barycentric subdivision `B` by harmonic splits:
/// in each cell (exact on `B`) the function h, harmonic inside (graph Laplacian), 0 on the
/// separatrices of one of its saddles and 1 on those of the other, has its ½ level set from
/// the cell's maximum to its minimum, the only points where the two sides meet: faces with
/// h < ½ go to the first saddle's quad, the others to the second's. The quads of an extremum
/// therefore meet at its node, and a thin cell (merged separatrices) is split along them.
/// Status: exact on the analytic complexes of the tests; on complexes of real meshes some
/// junctions still sit one ring away from their node (patches with 5 or 6 corners), so
/// make_quasi_dual_layout() does not use it yet.
template <class TriangleMesh>
Layout_labels quasi_dual_labels_by_harmonic_split(const Morse_smale_complex<TriangleMesh>& msc, const Barycentric_subdivision& B)
{
  const internal::Triangle_complex& C = msc.triangle_complex();
  const internal::Triangle_complex& R = B.complex;
  const std::size_t V = C.number_of_vertices(), E = C.number_of_edges(), F = C.number_of_faces(), none = internal::no_cell;
  const std::size_t RV = R.number_of_vertices(), cells = msc.number_of_cells();
  Layout_labels L;
  for(std::size_t v : msc.minima()) L.nodes.push_back(v);
  for(std::size_t t : msc.maxima()) L.nodes.push_back(V + E + t);
  std::map<std::size_t, std::size_t> quad_of;
  for(std::size_t k = 0; k < msc.saddles().size(); ++k) quad_of[msc.saddles()[k]] = k;
  // the vertices of each separatrix on the subdivision
  std::map<std::size_t, std::vector<std::size_t>> saddle_arcs;   // saddle edge → its arcs' vertices
  for(const Separatrix& sep : msc.separatrices())
  {
    auto& a = saddle_arcs[sep.saddle];
    internal::for_each_subdivision_vertex(C, sep, [&](std::size_t v) { a.push_back(v); });
  }
  // vertex cells: interior vertices (all faces in one cell) are the unknowns
  std::vector<std::size_t> vertex_cell(RV, none);
  std::vector<unsigned char> mixed(RV, 0);
  for(std::size_t fl = 0; fl < 6 * F; ++fl)
    for(std::size_t v : R.face_vertices[fl])
    {
      const std::size_t c = msc.flag_cell(fl);
      if(vertex_cell[v] == none && !mixed[v]) vertex_cell[v] = c;
      else if(vertex_cell[v] != c) { vertex_cell[v] = none; mixed[v] = 1; }
    }
  // boundary values per cell: 0 on its first saddle's arcs, 1 on its second's, ½ elsewhere
  std::vector<std::map<std::size_t, double>> boundary(cells);
  for(std::size_t c = 0; c < cells; ++c)
  {
    const auto& sad = msc.cell_saddles(c);
    if(sad.size() < 2) continue;
    for(int side = 0; side < 2; ++side)
      for(std::size_t v : saddle_arcs[sad[side]])
      {
        auto it = boundary[c].find(v);
        if(it == boundary[c].end()) boundary[c][v] = side;
        else if(it->second != side) it->second = 0.5;
      }
  }
  auto value_for = [&](std::size_t c, std::size_t v) {
    const auto it = boundary[c].find(v);
    return it == boundary[c].end() ? 0.5 : it->second;
  };
  std::vector<Eigen::Index> unknown(RV, -1);
  Eigen::Index n = 0;
  for(std::size_t v = 0; v < RV; ++v)
    if(vertex_cell[v] != none && msc.cell_saddles(vertex_cell[v]).size() >= 2 && !boundary[vertex_cell[v]].count(v)) unknown[v] = n++;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  for(std::size_t v = 0; v < RV; ++v)
  {
    if(unknown[v] < 0) continue;
    const std::size_t c = vertex_cell[v];
    double diagonal = 1e-9;   // keeps a cell piece with no boundary value solvable (h = ½ there)
    rhs[unknown[v]] += 0.5e-9;
    for(std::size_t e : R.vertex_edges[v])
    {
      const std::size_t w = R.other_vertex(e, v);
      diagonal += 1.;
      if(unknown[w] >= 0) triplets.emplace_back(unknown[v], unknown[w], -1.);
      else rhs[unknown[v]] += value_for(c, w);
    }
    triplets.emplace_back(unknown[v], unknown[v], diagonal);
  }
  Eigen::VectorXd h;
  if(n > 0)
  {
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if(solver.info() != Eigen::Success) throw Quadrangulation_failure("quasi-dual layout: the harmonic split failed");
    h = solver.solve(rhs);
  }
  L.face_patch.assign(6 * F, none);
  for(std::size_t fl = 0; fl < 6 * F; ++fl)
  {
    const std::size_t c = msc.flag_cell(fl);
    const auto& sad = msc.cell_saddles(c);
    if(sad.empty()) { L.face_patch[fl] = msc.quasi_dual_quad(fl / 6) == none ? 0 : msc.quasi_dual_quad(fl / 6); continue; }
    if(sad.size() == 1) { L.face_patch[fl] = quad_of[sad[0]]; continue; }
    double mean = 0;
    for(std::size_t v : R.face_vertices[fl]) mean += (unknown[v] >= 0 ? h[unknown[v]] : value_for(c, v)) / 3;
    L.face_patch[fl] = quad_of[sad[mean < 0.5 ? 0 : 1]];
  }
  L.diagonals = cells;
  return L;
}

/// The quad layout of the quasi-dual complex of `msc`: by diagonals, else by fronts (the first
/// that is a valid quad layout). `layout` gets the last one tried; returns whether it is valid.
template <class TriangleMesh>
bool make_quasi_dual_layout(const Morse_smale_complex<TriangleMesh>& msc, const std::vector<double>& edge_length,
                            Quad_layout& layout)
{
  Layout_labels L = quasi_dual_labels_by_paths(msc, edge_length);
  layout = Quad_layout(msc.triangle_complex(), L.face_patch, L.nodes);
  if(layout.is_valid()) return true;
  L = quasi_dual_labels_by_fronts(msc, edge_length);
  layout = Quad_layout(msc.triangle_complex(), L.face_patch, L.nodes);
  return layout.is_valid();
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
