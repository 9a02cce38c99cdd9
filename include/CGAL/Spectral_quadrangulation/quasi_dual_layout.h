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
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// A face labelling and the vertices to keep as nodes, for `Quad_layout(C, face_patch, nodes)`.
struct Layout_labels
{
  std::vector<std::size_t> face_patch;
  std::vector<std::size_t> nodes;
};

/// The quasi-dual labelling of `msc`: each primal cell is split along a shortest path (edge
/// lengths `edge_length`, one per edge of `msc.triangle_complex()`) from its maximum's node to
/// its minimum's node, through the cell where it can; the paths of different cells share no
/// vertex but nodes. The faces between the paths form the quads; each region takes the label
/// `msc.quasi_dual_quad` gives most of its faces.
template <class TriangleMesh>
Layout_labels quasi_dual_layout_labels(const Morse_smale_complex<TriangleMesh>& msc, const std::vector<double>& edge_length)
{
  const internal::Triangle_complex& C = msc.triangle_complex();
  const std::size_t F = C.number_of_faces(), V = C.number_of_vertices(), none = internal::no_cell;
  Layout_labels L;
  // node vertices: a minimum's vertex, a maximum face's highest vertex
  const auto order = msc.order();
  std::vector<std::size_t> max_node(F, none);
  for(std::size_t v : msc.minima()) L.nodes.push_back(v);
  for(std::size_t t : msc.maxima())
  {
    std::size_t top = C.face_vertices[t][0];
    for(std::size_t v : C.face_vertices[t]) if(order(top, v)) top = v;
    max_node[t] = top;
    L.nodes.push_back(top);
  }
  std::vector<unsigned char> blocked(V, 0), wall(C.number_of_edges(), 0);
  for(std::size_t v : L.nodes) blocked[v] = 1;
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
  for(std::size_t c = 0; c < msc.number_of_cells(); ++c)
  {
    const std::size_t Mf = msc.cell_maximum(c), m = msc.cell_minimum(c);
    if(Mf == none || m == none) continue;
    const std::size_t M = max_node[Mf];
    if(M == none || M == m) continue;
    for(std::size_t t : msc.cell_faces(c)) for(std::size_t v : C.face_vertices[t]) touches[v] = 1;
    // Dijkstra from M to m: inside the cell at cost 1, on its border ×4, elsewhere ×16
    typedef std::pair<double, std::size_t> Item;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    dist[M] = 0;
    touched.push_back(M);
    queue.emplace(0., M);
    while(!queue.empty())
    {
      const auto [d, v] = queue.top();
      queue.pop();
      if(d > dist[v] || v == m) { if(v == m) break; continue; }
      for(std::size_t e : C.vertex_edges[v])
      {
        const std::size_t w = C.other_vertex(e, v);
        if(blocked[w] && w != m) continue;
        const double factor = vertex_cell[w] == c ? 1. : touches[w] ? 4. : 16.;
        const double nd = d + factor * edge_length[e];
        if(nd < dist[w]) { dist[w] = nd; parent[w] = v; touched.push_back(w); queue.emplace(nd, w); }
      }
    }
    if(parent[m] != none)
      for(std::size_t v = m; v != M; v = parent[v])
      {
        const std::size_t u = parent[v];
        for(std::size_t e : C.vertex_edges[v]) if(C.other_vertex(e, v) == u) wall[e] = 1;
        if(u != M) blocked[u] = 1;
      }
    for(std::size_t v : touched) { dist[v] = std::numeric_limits<double>::infinity(); parent[v] = none; }
    touched.clear();
    for(std::size_t t : msc.cell_faces(c)) for(std::size_t v : C.face_vertices[t]) touches[v] = 0;
  }
  // regions between the walls, each labelled by the majority of its faces' quasi-dual quads
  L.face_patch.assign(F, none);
  std::vector<std::size_t> region(F, none), stack, members;
  std::map<std::size_t, std::size_t> votes;
  for(std::size_t seed = 0; seed < F; ++seed)
  {
    if(region[seed] != none) continue;
    region[seed] = seed;
    stack.assign(1, seed);
    members.clear();
    votes.clear();
    while(!stack.empty())
    {
      const std::size_t t = stack.back();
      stack.pop_back();
      members.push_back(t);
      if(msc.quasi_dual_quad(t) != none) ++votes[msc.quasi_dual_quad(t)];
      for(std::size_t e : C.face_edges[t])
      {
        const std::size_t u = C.other_face(e, t);
        if(u != none && !wall[e] && region[u] == none) { region[u] = seed; stack.push_back(u); }
      }
    }
    std::size_t best = none, best_votes = 0;
    for(const auto& [label, n] : votes) if(n > best_votes) { best = label; best_votes = n; }
    for(std::size_t t : members) L.face_patch[t] = best == none ? 0 : best;
  }
  return L;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
