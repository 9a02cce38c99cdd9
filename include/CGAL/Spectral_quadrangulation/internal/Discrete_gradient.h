// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// A discrete (Forman) gradient of a vertex field on a triangle mesh, built by the
// ProcessLowerStars algorithm of Robins, Wood and Sheppard (2011): every vertex, edge and face
// is either paired with a neighbour of one dimension more or less, or critical. In dimension 2
// the critical cells match the piecewise-linear critical points one to one (critical vertices =
// minima, edges = saddles counted with multiplicity, faces = maxima).
//
// On a mesh with border the gradient is the restriction of a mirror-symmetric gradient of the
// doubled surface (the Neumann view): the border is made of descending separatrices and border
// saddles (critical border edges) send one ascending separatrix inside.
//
// Why a discrete gradient for the Morse–Smale stage: descending separatrices are vertex–edge
// paths and ascending ones are edge–face paths; an edge is paired at most once, so no
// ascending separatrix can cross a descending one, by construction (no tracing heuristics).
#ifndef CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_DISCRETE_GRADIENT_H
#define CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_DISCRETE_GRADIENT_H

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <numeric>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

constexpr std::size_t no_cell = static_cast<std::size_t>(-1);

/// Vertices, edges and faces of a triangle mesh as plain index arrays.
struct Triangle_complex
{
  std::vector<std::array<std::size_t, 2>> edge_vertices;
  std::vector<std::array<std::size_t, 2>> edge_faces;        // no_cell on the border
  std::vector<std::array<std::size_t, 3>> face_vertices;
  std::vector<std::array<std::size_t, 3>> face_edges;
  std::vector<std::vector<std::size_t>> vertex_edges;
  std::vector<std::vector<std::size_t>> vertex_faces;

  std::size_t number_of_vertices() const { return vertex_edges.size(); }
  std::size_t number_of_edges() const { return edge_vertices.size(); }
  std::size_t number_of_faces() const { return face_vertices.size(); }
  std::size_t other_vertex(std::size_t e, std::size_t v) const
  { return edge_vertices[e][0] == v ? edge_vertices[e][1] : edge_vertices[e][0]; }
  std::size_t other_face(std::size_t e, std::size_t f) const
  { return edge_faces[e][0] == f ? edge_faces[e][1] : edge_faces[e][0]; }
};

template <class TriangleMesh, class VertexIndexMap, class EdgeIndexMap, class FaceIndexMap>
Triangle_complex make_triangle_complex(const TriangleMesh& tm, const VertexIndexMap& vim,
                                       const EdgeIndexMap& eim, const FaceIndexMap& fim)
{
  Triangle_complex C;
  C.edge_vertices.resize(num_edges(tm));
  C.edge_faces.assign(num_edges(tm), {no_cell, no_cell});
  C.face_vertices.resize(num_faces(tm));
  C.face_edges.resize(num_faces(tm));
  C.vertex_edges.resize(num_vertices(tm));
  C.vertex_faces.resize(num_vertices(tm));
  for(auto e : edges(tm))
  {
    const std::size_t id = get(eim, e);
    const auto h = halfedge(e, tm);
    C.edge_vertices[id] = {get(vim, source(h, tm)), get(vim, target(h, tm))};
    C.vertex_edges[C.edge_vertices[id][0]].push_back(id);
    C.vertex_edges[C.edge_vertices[id][1]].push_back(id);
  }
  for(auto f : faces(tm))
  {
    const std::size_t id = get(fim, f);
    int k = 0;
    for(auto h : CGAL::halfedges_around_face(halfedge(f, tm), tm))
    {
      const std::size_t v = get(vim, target(h, tm)), e = get(eim, edge(h, tm));
      C.face_vertices[id][k] = v;
      C.face_edges[id][k] = e;
      C.vertex_faces[v].push_back(id);
      auto& ef = C.edge_faces[e];
      (ef[0] == no_cell ? ef[0] : ef[1]) = id;
      ++k;
    }
  }
  return C;
}

/// The gradient pairing. `vertex_edge[v]` is the edge paired with v (no_cell: v critical);
/// `edge_vertex[e]` / `edge_face[e]` the vertex or face paired with e (both no_cell: e critical);
/// `face_edge[f]` the edge paired with f (no_cell: f critical).
struct Discrete_gradient
{
  std::vector<std::size_t> vertex_edge, edge_vertex, edge_face, face_edge;

  bool is_critical_vertex(std::size_t v) const { return vertex_edge[v] == no_cell; }
  bool is_critical_edge(std::size_t e) const { return edge_vertex[e] == no_cell && edge_face[e] == no_cell; }
  bool is_critical_face(std::size_t f) const { return face_edge[f] == no_cell; }
};

/// ProcessLowerStars. `rank[v]` is the position of v in the strict total order of the field.
/// Cells of a lower star are compared by the ranks of their vertices other than its centre,
/// in decreasing order, lexicographically (so an edge comes before the faces that contain it).
inline Discrete_gradient process_lower_stars(const Triangle_complex& C, const std::vector<std::size_t>& rank)
{
  Discrete_gradient G;
  G.vertex_edge.assign(C.number_of_vertices(), no_cell);
  G.edge_vertex.assign(C.number_of_edges(), no_cell);
  G.edge_face.assign(C.number_of_edges(), no_cell);
  G.face_edge.assign(C.number_of_faces(), no_cell);

  // a cell of the lower star of x: an edge (x, y) or a face (x, y, z); key = ranks of y (≥ z)
  struct Cell
  {
    bool is_face;
    std::size_t id;
    std::array<std::size_t, 2> key;   // key[1] unused (0) for an edge
    bool done = false;                // paired or critical
    std::array<std::size_t, 2> lower = {no_cell, no_cell};   // a face's two edges through x (star slots)
  };
  auto less = [](const Cell& a, const Cell& b) {
    if(a.key[0] != b.key[0]) return a.key[0] < b.key[0];
    if(a.is_face != b.is_face) return !a.is_face;     // the edge (x,y) before the faces (x,y,z)
    return a.key[1] < b.key[1];
  };

  std::vector<Cell> star;
  std::vector<std::size_t> zero, one;   // indices into `star` (small: linear minimum searches)
  for(std::size_t x = 0; x < C.number_of_vertices(); ++x)
  {
    star.clear();
    for(std::size_t e : C.vertex_edges[x])
    {
      const std::size_t y = C.other_vertex(e, x);
      if(rank[y] < rank[x]) star.push_back(Cell{false, e, {rank[y], 0}});
    }
    for(std::size_t f : C.vertex_faces[x])
    {
      std::size_t r[2], k = 0;
      for(std::size_t v : C.face_vertices[f])
        if(v != x) r[k++] = rank[v];
      if(r[0] < rank[x] && r[1] < rank[x])
        star.push_back(Cell{true, f, {(std::max)(r[0], r[1]), (std::min)(r[0], r[1])}});
    }
    if(star.empty()) continue;   // x is a minimum: critical

    // the faces of a face cell inside the lower star are its two edges through x
    auto edge_slot = [&](std::size_t e) {
      for(std::size_t i = 0; i < star.size(); ++i)
        if(!star[i].is_face && star[i].id == e) return i;
      return no_cell;
    };
    // found once per face (the searches were most of the time when repeated for every coface query)
    for(Cell& c : star)
    {
      if(!c.is_face) continue;
      std::size_t k = 0;
      for(std::size_t e : C.face_edges[c.id])
      {
        const auto& ev = C.edge_vertices[e];
        if(ev[0] == x || ev[1] == x) c.lower[k++] = edge_slot(e);
      }
    }
    auto lower_faces = [&](const Cell& c, std::array<std::size_t, 2>& slots) { slots = c.lower; };
    auto unpaired_faces = [&](const Cell& c, std::size_t& last) {
      if(!c.is_face) return std::size_t(0);   // an edge's only lower-star face would be x itself
      std::array<std::size_t, 2> s;
      lower_faces(c, s);
      std::size_t count = 0;
      for(std::size_t i : s)
        if(!star[i].done) { ++count; last = i; }
      return count;
    };
    auto push_cofaces = [&](std::size_t i) {   // faces of the star containing edge star[i], with one unpaired face
      if(star[i].is_face) return;
      for(std::size_t j = 0; j < star.size(); ++j)
      {
        if(!star[j].is_face || star[j].done) continue;
        std::array<std::size_t, 2> s;
        lower_faces(star[j], s);
        std::size_t last;
        if((s[0] == i || s[1] == i) && unpaired_faces(star[j], last) == 1 &&
           std::find(one.begin(), one.end(), j) == one.end())
          one.push_back(j);
      }
    };
    auto pop_min = [&](std::vector<std::size_t>& q) {
      std::size_t best = 0;
      for(std::size_t k = 1; k < q.size(); ++k)
        if(less(star[q[k]], star[q[best]])) best = k;
      const std::size_t i = q[best];
      q.erase(q.begin() + static_cast<std::ptrdiff_t>(best));
      return i;
    };

    // Pair x with its steepest lower edge (the one to the lowest neighbour). On the border the
    // gradient must stay that of the doubled (mirrored) surface: border cells pair only among
    // themselves, so x takes its lowest border edge, its other lower border edge is critical (a
    // border saddle), and without a lower border edge x is critical; no face ever pairs with a
    // border edge.
    auto border_edge = [&](std::size_t i) { return !star[i].is_face && C.edge_faces[star[i].id][1] == no_cell; };
    std::size_t delta = no_cell;
    bool border_vertex = false;
    for(std::size_t e : C.vertex_edges[x]) border_vertex = border_vertex || C.edge_faces[e][1] == no_cell;
    for(std::size_t i = 0; i < star.size(); ++i)
      if(!star[i].is_face && (!border_vertex || border_edge(i)) && (delta == no_cell || less(star[i], star[delta])))
        delta = i;
    zero.clear();
    one.clear();
    if(delta != no_cell)
    {
      G.vertex_edge[x] = star[delta].id;
      G.edge_vertex[star[delta].id] = x;
      star[delta].done = true;
    }
    for(std::size_t i = 0; i < star.size(); ++i)
    {
      if(star[i].is_face || i == delta) continue;
      if(border_edge(i)) star[i].done = true;      // critical
      else zero.push_back(i);
    }
    for(std::size_t i = 0; i < star.size(); ++i)
      if(!star[i].is_face && star[i].done) push_cofaces(i);

    while(!one.empty() || !zero.empty())
    {
      while(!one.empty())
      {
        const std::size_t a = pop_min(one);
        if(star[a].done) continue;
        std::size_t last = no_cell;
        if(unpaired_faces(star[a], last) == 0)
        {
          zero.push_back(a);
          continue;
        }
        // pair the face star[a] with its only unpaired edge star[last]
        G.face_edge[star[a].id] = star[last].id;
        G.edge_face[star[last].id] = star[a].id;
        star[a].done = star[last].done = true;
        zero.erase(std::remove(zero.begin(), zero.end(), last), zero.end());
        push_cofaces(last);
      }
      if(!zero.empty())
      {
        const std::size_t c = pop_min(zero);
        if(star[c].done) continue;
        star[c].done = true;        // critical (stays unpaired)
        push_cofaces(c);
      }
    }
  }
  return G;
}

} // namespace internal
} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
