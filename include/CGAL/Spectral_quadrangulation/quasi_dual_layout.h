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

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>
#ifdef CGAL_SQ_DEBUG_LAYOUT
#include <iostream>
#endif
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

template <class TriangleMesh>
Layout_labels quasi_dual_labels_by_paths(const Morse_smale_complex<TriangleMesh>& msc, const std::vector<double>& edge_length)
{
  const internal::Triangle_complex& C = msc.triangle_complex();
  const std::size_t F = C.number_of_faces(), V = C.number_of_vertices(), none = internal::no_cell;
  Layout_labels L;
  std::vector<std::size_t> max_node;
  L.nodes = internal::node_vertices(msc, max_node);
  std::vector<unsigned char> blocked(V, 0), wall(C.number_of_edges(), 0);
  for(std::size_t v : L.nodes) blocked[v] = 1;
  // a diagonal must pass no saddle: each saddle stays inside its own quad
  for(std::size_t e : msc.saddles()) for(std::size_t v : C.edge_vertices[e]) blocked[v] = 1;
  // per vertex: the cell of all its faces (none when they differ)
  std::vector<std::size_t> vertex_cell(V, none);
  std::vector<unsigned char> mixed(V, 0);
  for(std::size_t t = 0; t < F; ++t)
    for(std::size_t v : C.face_vertices[t])
    {
      if(vertex_cell[v] == none && !mixed[v]) vertex_cell[v] = msc.cell(t);
      else if(vertex_cell[v] != msc.cell(t)) { vertex_cell[v] = none; mixed[v] = 1; }
    }
  std::vector<double> dist(V, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> parent(V, none), touched;
  std::vector<unsigned char> touches(V, 0);
  // three passes, so that easy diagonals are not blocked by hard ones: through the cell's
  // interior only, then also along its border, then anywhere (at a higher cost outside)
  std::vector<unsigned char> done(msc.number_of_cells(), 0);
  for(int pass = 0; pass < 3; ++pass)
    for(std::size_t c = 0; c < msc.number_of_cells(); ++c)
    {
      if(done[c]) continue;
      const std::size_t Mf = msc.cell_maximum(c), m = msc.cell_minimum(c);
      if(Mf == none || m == none || max_node[Mf] == none || max_node[Mf] == m) { done[c] = 1; ++L.missing_diagonals; continue; }
      const std::size_t M = max_node[Mf];
      for(std::size_t t : msc.cell_faces(c)) for(std::size_t v : C.face_vertices[t]) touches[v] = 1;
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
          if(blocked[w] && w != m) continue;
          const bool interior = vertex_cell[w] == c;
          if(w != m && ((pass == 0 && !interior) || (pass == 1 && !touches[w]))) continue;
          // outside its cell a diagonal follows cell borders (merged separatrices) rather
          // than cross another cell, whose own diagonal it could cut off
          const double factor = interior || w == m ? 1. : touches[w] ? 4. : mixed[w] ? 8. : 64.;
          const double nd = d + factor * edge_length[e];
          if(nd < dist[w]) { dist[w] = nd; parent[w] = v; touched.push_back(w); queue.emplace(nd, w); }
        }
      }
      if(parent[m] != none)
      {
        done[c] = 1;
        ++L.diagonals;
        for(std::size_t v = m; v != M; v = parent[v])
        {
          const std::size_t u = parent[v];
          for(std::size_t e : C.vertex_edges[v]) if(C.other_vertex(e, v) == u) wall[e] = 1;
          if(u != M) blocked[u] = 1;
        }
      }
      else if(pass == 2)
      {
        ++L.missing_diagonals;
#ifdef CGAL_SQ_DEBUG_LAYOUT
        std::size_t free_M = 0, free_m = 0;
        for(std::size_t e : C.vertex_edges[M]) free_M += !blocked[C.other_vertex(e, M)];
        for(std::size_t e : C.vertex_edges[m]) free_m += !blocked[C.other_vertex(e, m)];
        std::cerr << "cell " << c << " M " << M << " m " << m << " reached " << touched.size() << " free around M " << free_M
                  << "/" << C.vertex_edges[M].size() << " around m " << free_m << "/" << C.vertex_edges[m].size() << "\n";
#endif
      }
      for(std::size_t v : touched) { dist[v] = std::numeric_limits<double>::infinity(); parent[v] = none; }
      touched.clear();
      for(std::size_t t : msc.cell_faces(c)) for(std::size_t v : C.face_vertices[t]) touches[v] = 0;
    }
  // regions between the walls; each takes the quad of the saddle edge inside it, else (no
  // saddle, or several) the quasi-dual quad most of its faces are in
  L.face_patch.assign(F, none);
  std::vector<std::size_t> region(F, none), region_label, stack;
  std::vector<std::vector<std::size_t>> members;
  for(std::size_t seed = 0; seed < F; ++seed)
  {
    if(region[seed] != none) continue;
    const std::size_t id = members.size();
    members.emplace_back();
    region[seed] = id;
    stack.assign(1, seed);
    while(!stack.empty())
    {
      const std::size_t t = stack.back();
      stack.pop_back();
      members[id].push_back(t);
      for(std::size_t e : C.face_edges[t])
      {
        const std::size_t u = C.other_face(e, t);
        if(u != none && !wall[e] && region[u] == none) { region[u] = id; stack.push_back(u); }
      }
    }
  }
  L.regions = members.size();
  region_label.assign(members.size(), none);
  std::vector<std::size_t> saddles_in(members.size(), 0);
  for(std::size_t k = 0; k < msc.saddles().size(); ++k)
  {
    const std::size_t e = msc.saddles()[k];
    const std::size_t r = region[C.edge_faces[e][0]];
    if(C.edge_faces[e][1] != none && region[C.edge_faces[e][1]] != r) continue;   // on a wall
    ++saddles_in[r];
    region_label[r] = k;
  }
  std::map<std::size_t, std::size_t> votes;
#ifdef CGAL_SQ_DEBUG_LAYOUT
  for(std::size_t r = 0; r < members.size(); ++r)
    if(saddles_in[r] != 1) std::cerr << "region " << r << " faces " << members[r].size() << " saddles " << saddles_in[r] << "\n";
  for(std::size_t k = 0; k < msc.saddles().size(); ++k)
  {
    const std::size_t e = msc.saddles()[k];
    if(C.edge_faces[e][1] != none && region[C.edge_faces[e][1]] != region[C.edge_faces[e][0]]) std::cerr << "saddle " << k << " on a wall\n";
  }
#endif
  for(std::size_t r = 0; r < members.size(); ++r)
  {
    if(saddles_in[r] != 1)
    {
      votes.clear();
      for(std::size_t t : members[r]) if(msc.quasi_dual_quad(t) != none) ++votes[msc.quasi_dual_quad(t)];
      std::size_t best = 0, best_votes = 0;
      for(const auto& [label, n] : votes) if(n > best_votes) { best = label; best_votes = n; }
      region_label[r] = best;
    }
    for(std::size_t t : members[r]) L.face_patch[t] = region_label[r];
  }
  return L;
}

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
    const auto uv = internal::unfold_disk(C, edge_length, x, depth);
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
  const std::string first = layout.error();
  L = quasi_dual_labels_by_fronts(msc, edge_length);
  layout = Quad_layout(msc.triangle_complex(), L.face_patch, L.nodes);
  return layout.is_valid();
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
