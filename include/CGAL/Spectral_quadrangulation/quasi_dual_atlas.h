// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 5a (combinatorial route): the quasi-dual layout of a Morse–Smale complex as an atlas of
// charts, read off the complex's combinatorics instead of off face labels. One quad per saddle,
// corners (max, min, max, min) CCW, chart [0, d]²; one glued side pair per cell (its max–min
// diagonal); nodes are the extrema. Every face of the mesh gets a chart and every half-edge the
// transition between the charts of its two faces, so the seamless parameterization (stage 5b)
// and the integer-grid extraction (stage 6) never need the layout's edges to be mesh paths.
//
// Why: on real meshes discrete-gradient separatrices merge before their extremum, so cells
// between merged arcs are pinched or empty and no face labelling is a disk with four corners.
// Here empty cells exist only combinatorially (ALGORITHMS.md §4.6, §5.2 step 4): the transition
// across a mesh edge carrying a stack of merged arcs is composed through the cells between them,
// in stack order. The stacks are ordered by where the arcs diverge upstream (arcs never cross, so
// the order at a merge is the counter-clockwise order of the incoming edges from the outgoing
// one). Everything is exact on the barycentric subdivision's flags (the complex's cells are exact
// there); a face's chart is the chart of one of its flags, the others reached inside the face.
//
// Minima are mesh vertices; a maximum is a face, so its node is moved to one of that face's
// vertices (the highest one that is not a node already): inside the maximum face the flags are
// chained from the segment (centre, node vertex), so the cone sits at that vertex.
//
// On a mesh with border (the Neumann view: the complex is half of the mirror-symmetric complex
// of the doubled surface) a border saddle's quad would be the half (max, min, min) of a quad cut
// along its min–min diagonal. Each is collapsed instead, as the symmetric cancellation of the
// double would: its maximum moves onto the border (to an endpoint of the saddle edge) and the
// diagonals of its two cells become border sides of the interior quads. Across its ascending
// separatrix the charts are joined the way round the maximum. The border then consists of quad
// sides, and every border edge knows the line it lies on in its chart (border_line).
#ifndef CGAL_SPECTRAL_QUADRANGULATION_QUASI_DUAL_ATLAS_H
#define CGAL_SPECTRAL_QUADRANGULATION_QUASI_DUAL_ATLAS_H

#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/Quad_layout.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <memory>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// The quasi-dual layout of a Morse–Smale complex as charts over the mesh. See the file comment.
class Quasi_dual_atlas
{
public:
  static constexpr std::size_t none = internal::no_cell;

  struct Quad
  {
    std::size_t saddle = none;                    // the saddle edge of the complex
    std::array<std::size_t, 4> corners{};         // node ids, CCW: max, min, max, min
    std::array<std::size_t, 4> neighbor{};        // quad across side j (corner j → j + 1)
    std::array<int, 4> neighbor_side{};           // that quad's side
    std::array<Chart_transition, 4> from_neighbor{};   // neighbour's chart → this chart
  };
  struct Node
  {
    std::size_t vertex = none;   // the mesh vertex carrying the node
    bool maximum = false;
    std::size_t extremum = none; // the critical cell: minimum vertex or maximum face
    bool on_border = false;      // a border minimum, or a maximum moved onto the border
  };

  /// The nodes of the atlas of `msc` and their valences, without its charts: what the selection
  /// scores a candidate by, at a fraction of the atlas's cost. They are the nodes, in the same
  /// order (minima, then maxima), that the atlas of `msc` has when it is valid; `error` is
  /// non-empty when they cannot be placed (the atlas is then not valid either).
  struct Node_placement
  {
    std::vector<Node> nodes;
    std::vector<int> valence;
    std::string error;
  };
  template <class TriangleMesh>
  static Node_placement place_nodes(const Morse_smale_complex<TriangleMesh>& msc)
  {
    Layout_nodes N = layout_nodes(msc, nullptr);
    return {std::move(N.nodes), std::move(N.valence), std::move(N.error)};
  }

  /// Builds the atlas of `msc` with charts [0, d]². On a mesh with border every maximum may be
  /// reached by one border saddle at most (see Morse_smale_complex::separate_border_saddles).
  /// `error()` is non-empty when the complex has no valid quasi-dual layout.
  template <class TriangleMesh>
  Quasi_dual_atlas(const Morse_smale_complex<TriangleMesh>& msc, int d = 1)
    : mesh_(msc.connectivity()), C_(&mesh_->complex), HE_(*C_), d_(d)
  {
    if(d < 1) internal::throw_invalid_input("the subdivision must be at least 1");
    build(msc);
  }

  bool is_valid() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  int subdivision() const { return d_; }
  const internal::Triangle_complex& complex() const { return *C_; }
  const Triangle_halfedges& halfedges() const { return HE_; }

  std::size_t number_of_quads() const { return quads_.size(); }
  const Quad& quad(std::size_t k) const { return quads_[k]; }
  std::size_t number_of_nodes() const { return nodes_.size(); }
  const Node& node(std::size_t n) const { return nodes_[n]; }
  /// The number of quad corners at node n (4 for a regular node).
  int node_valence(std::size_t n) const { return valence_[n]; }
  /// The node carried by vertex v, or `none`.
  std::size_t node_of(std::size_t v) const { return node_of_vertex_[v]; }
  bool is_node(std::size_t v) const { return node_of_vertex_[v] != none; }

  /// Corner j of every chart: (0,0), (d,0), (d,d), (0,d).
  std::array<double, 2> corner_uv(int j) const
  {
    static const int x[4] = {0, 1, 1, 0}, y[4] = {0, 0, 1, 1};
    const int i = ((j % 4) + 4) % 4;
    return {double(x[i] * d_), double(y[i] * d_)};
  }
  /// The chart (quad) of face t.
  std::size_t face_quad(std::size_t t) const { return face_quad_[t]; }
  /// For half-edge h (3t + k): the transition from the chart of the face across it into the
  /// chart of face t.
  /// The identity for a border half-edge (`none` included).
  const Chart_transition& transition_into(std::size_t h) const
  {
    static const Chart_transition identity;
    return h < into_.size() && HE_.opposite[h] != none ? into_[h] : identity;
  }
  /// For a flag on a border edge: the line of the border side it lies on, in its face's chart,
  /// as (axis, value, 1): coordinate `axis` equals `value`; (0, 0, 0) for other flags. Flag
  /// 6t + 2k + j is at vertex v_k (j = 0) or v_{k−1} (j = 1) of edge e_k of face t.
  const std::array<double, 3>& border_line(std::size_t fl) const
  {
    static const std::array<double, 3> no_line{{0., 0., 0.}};
    return fl < border_line_.size() ? border_line_[fl] : no_line;   // none stored without a border
  }
  /// Whether side j of quad k lies on the mesh border.
  bool is_border_side(std::size_t k, int j) const { return quads_[k].neighbor[j] == none; }
  /// The fixed position, in the chart of face h / 3, of the node at corner h (vertex v_k of
  /// face t for h = 3t + k); only meaningful when that vertex is a node.
  const std::array<double, 2>& node_uv(std::size_t h) const { return node_uv_[h]; }

  /// The quadrant (4 × quad + side) holding flag fl of the barycentric subdivision, and the
  /// numbers of separatrices running along edge e (descending, ascending).
  std::size_t flag_quadrant(std::size_t fl) const { return flag_slot_[fl]; }
  /// The rotation (in quarter turns) from the chart of flag fl's quadrant into its face's chart.
  int flag_chart_rotation(std::size_t fl) const { return face_flag_transition_[fl].r; }
  std::array<std::size_t, 2> separatrices_along(std::size_t e) const { return {primal_stack_[e].size(), dual_stack_[e].size()}; }

private:
  // The nodes and the quads' corners of the atlas of a complex (see place_nodes()).
  struct Layout_nodes
  {
    std::vector<Node> nodes;
    std::vector<int> valence;                               // over the interior saddles' quads
    std::vector<std::size_t> node_of_vertex;
    std::vector<int> cut_vertex;                            // per face: its node's vertex (3: none)
    std::vector<std::array<std::size_t, 4>> corners;        // per saddle: max, min, max, min
    std::vector<unsigned char> collapsed;                   // per saddle: a border saddle
    std::vector<std::array<std::size_t, 2>> saddle_ab, saddle_t01;
    std::string error;
  };

  // The nodes are the extrema, one quad per saddle with corners (max, min, max, min) CCW (a
  // border saddle's quad collapsed: its maximum moves onto the border). A maximum is a face:
  // its node goes to a vertex of the face (see the file comment). `he`: the mesh's half-edges,
  // or null (then made when needed).
  template <class TriangleMesh>
  static Layout_nodes layout_nodes(const Morse_smale_complex<TriangleMesh>& msc, const Triangle_halfedges* he)
  {
    const internal::Triangle_complex& C = msc.triangle_complex();
    const std::size_t V = C.number_of_vertices(), F = C.number_of_faces();
    const std::vector<std::size_t>& saddles = msc.saddles();
    Layout_nodes N;
    N.node_of_vertex.assign(V, none);
    N.cut_vertex.assign(F, 3);
    if(saddles.empty()) { N.error = "the complex has no saddle"; return N; }
    std::vector<std::size_t> node_of_min(V, none), node_of_max(F, none);
    for(std::size_t m : msc.minima()) { node_of_min[m] = N.nodes.size(); N.nodes.push_back({m, false, m}); }
    for(std::size_t t : msc.maxima()) { node_of_max[t] = N.nodes.size(); N.nodes.push_back({none, true, t}); }
    std::vector<std::size_t> border_saddle_of_max(F, none);
    N.corners.resize(saddles.size());
    N.collapsed.assign(saddles.size(), 0);
    N.saddle_ab.resize(saddles.size());
    N.saddle_t01.resize(saddles.size());
    for(std::size_t k = 0; k < saddles.size(); ++k)
    {
      const std::size_t e = saddles[k];
      const std::size_t t0 = C.edge_faces[e][0], t1 = C.edge_faces[e][1];
      std::size_t i = 0;
      while(C.face_edges[t0][i] != e) ++i;
      const std::size_t a = C.face_vertices[t0][(i + 2) % 3], b = C.face_vertices[t0][i];   // a → b in t0
      N.saddle_ab[k] = {a, b};
      N.saddle_t01[k] = {t0, t1};
      const bool collapsed = t1 == none;
      N.collapsed[k] = collapsed;
      N.corners[k] = {node_of_max[msc.maximum_basin(t0)], node_of_min[msc.minimum_basin(a)],
                      collapsed ? none : node_of_max[msc.maximum_basin(t1)], node_of_min[msc.minimum_basin(b)]};
      for(int j = 0; j < 4; ++j)
        if(N.corners[k][j] == none && !(collapsed && j == 2))
        { N.error = "saddle " + std::to_string(e) + " does not reach an extremum"; return N; }
      if(collapsed)
      {
        std::size_t& other = border_saddle_of_max[msc.maximum_basin(t0)];
        if(other != none)
        { N.error = "maximum face " + std::to_string(msc.maximum_basin(t0)) + " is reached by two border saddles"; return N; }
        other = k;
      }
    }
    N.valence.assign(N.nodes.size(), 0);
    for(std::size_t k = 0; k < saddles.size(); ++k)
      if(!N.collapsed[k])
        for(std::size_t c : N.corners[k]) ++N.valence[c];

    // maximum nodes: the highest vertex of the maximum face that is not a node yet
    const Vertex_order before = msc.order();
    for(std::size_t n = 0; n < N.nodes.size(); ++n)
      if(!N.nodes[n].maximum) N.node_of_vertex[N.nodes[n].vertex] = n;
    // a collapsed maximum: the higher endpoint of its border saddle whose flags all lie in its cells
    std::optional<Triangle_halfedges> own;
    for(std::size_t k = 0; k < saddles.size(); ++k)
    {
      if(!N.collapsed[k]) continue;
      if(he == nullptr) he = &own.emplace(C);
      const std::size_t n = N.corners[k][0], t = N.nodes[n].extremum;
      std::array<std::size_t, 2> ends = N.saddle_ab[k];
      if(before(ends[0], ends[1])) std::swap(ends[0], ends[1]);   // the higher first (towards the maximum)
      for(std::size_t v : ends)
      {
        if(N.node_of_vertex[v] != none) continue;
        bool inside = true;
        he->for_each_incoming(v, [&](std::size_t h) {
          const std::size_t u = h / 3, i = h % 3;
          for(std::size_t fl : {6 * u + 2 * i, 6 * u + 2 * ((i + 1) % 3) + 1})
            inside = inside && msc.cell_maximum(msc.flag_cell(fl)) == t;
        });
        if(!inside) continue;
        N.nodes[n].vertex = v;
        N.nodes[n].on_border = true;
        N.node_of_vertex[v] = n;
        break;
      }
      if(N.nodes[n].vertex == none)
      { N.error = "border saddle " + std::to_string(saddles[k]) + " has no endpoint free for its maximum"; return N; }
    }
    for(std::size_t n = 0; n < N.nodes.size(); ++n)
    {
      if(!N.nodes[n].maximum || N.nodes[n].on_border) continue;
      const std::size_t t = N.nodes[n].extremum;
      int best = -1;
      for(int k = 0; k < 3; ++k)
      {
        const std::size_t v = C.face_vertices[t][k];
        if(N.node_of_vertex[v] != none) continue;
        if(best < 0 || before(C.face_vertices[t][best], v)) best = k;
      }
      if(best < 0) { N.error = "maximum face " + std::to_string(t) + " has no vertex free for its node"; return N; }
      N.nodes[n].vertex = C.face_vertices[t][best];
      N.node_of_vertex[N.nodes[n].vertex] = n;
      N.cut_vertex[t] = best;
    }
    // a node on the border: its vertex is (a minimum there, a collapsed maximum)
    std::vector<unsigned char> border_vertex(V, 0);
    for(std::size_t e = 0; e < C.number_of_edges(); ++e)
      if(C.edge_faces[e][1] == none) border_vertex[C.edge_vertices[e][0]] = border_vertex[C.edge_vertices[e][1]] = 1;
    for(Node& node : N.nodes) node.on_border = border_vertex[node.vertex] != 0;
    return N;
  }

  // flag 6t + 2k + j: face t, edge e_k = (v_{k-1}, v_k), vertex v_k (j = 0) or v_{k-1} (j = 1)
  std::size_t flag_of(std::size_t t, std::size_t e, std::size_t v) const
  {
    for(std::size_t k = 0; k < 3; ++k)
      if(C_->face_edges[t][k] == e) return 6 * t + 2 * k + (C_->face_vertices[t][k] == v ? 0 : 1);
    return none;
  }
  static std::size_t slot_quad(std::size_t s) { return s / 4; }
  static int slot_side(std::size_t s) { return static_cast<int>(s % 4); }

  // Transition from the chart of slot y into that of slot x, both slots of one cell: the
  // identity, or the gluing of their sides (the cell's diagonal).
  Chart_transition within_cell(std::size_t x, std::size_t y) const
  {
    if(x == y) return Chart_transition();
    return quads_[slot_quad(x)].from_neighbor[slot_side(x)];
  }


  template <class TriangleMesh>
  void build(const Morse_smale_complex<TriangleMesh>& msc)
  {
    const internal::Discrete_gradient& G = msc.gradient();
    const std::size_t V = C_->number_of_vertices(), E = C_->number_of_edges(), F = C_->number_of_faces();
    face_quad_.assign(F, none);
    into_.assign(3 * F, Chart_transition());
    node_uv_.assign(3 * F, {0., 0.});
    const std::vector<std::size_t>& saddles = msc.saddles();
    // nodes (the extrema, on their vertices) and the quads' corners
    Layout_nodes N = layout_nodes(msc, &HE_);
    node_of_vertex_ = std::move(N.node_of_vertex);
    cut_vertex_ = std::move(N.cut_vertex);
    if(!N.error.empty()) { error_ = N.error; return; }
    nodes_ = std::move(N.nodes);
    valence_ = std::move(N.valence);
    collapsed_ = std::move(N.collapsed);
    const std::vector<std::array<std::size_t, 2>>& saddle_ab = N.saddle_ab;
    const std::vector<std::array<std::size_t, 2>>& saddle_t01 = N.saddle_t01;

    // quads and their slots: slot 4k + j is the quadrant of quad k between corners j and j + 1.
    // A border saddle's quad is the half (max, min, min) of a mirror pair: it is collapsed, its
    // maximum moved onto the border (the doubled surface's symmetric cancellation), so its two
    // quadrants join the quads of the interior saddles of their cells, whose sides along the
    // cells' diagonals become border sides.
    std::vector<std::size_t> saddle_of_edge(E, none);
    std::vector<std::array<std::size_t, 4>> slot_flag(saddles.size());
    quads_.assign(saddles.size(), Quad());
    for(std::size_t k = 0; k < saddles.size(); ++k)
    {
      const std::size_t e = saddles[k];
      saddle_of_edge[e] = k;
      const std::size_t t0 = saddle_t01[k][0], t1 = saddle_t01[k][1], a = saddle_ab[k][0], b = saddle_ab[k][1];
      Quad& Q = quads_[k];
      Q.saddle = e;
      Q.neighbor.fill(none);
      Q.corners = N.corners[k];
      if(collapsed_[k]) slot_flag[k] = {flag_of(t0, e, a), none, none, flag_of(t0, e, b)};
      else slot_flag[k] = {flag_of(t0, e, a), flag_of(t1, e, a), flag_of(t1, e, b), flag_of(t0, e, b)};
    }
    // each cell glues the two slots it holds (its diagonal); a cell holding a collapsed slot
    // has its diagonal on the border, and the collapsed slot is an alias of the other
    std::vector<std::size_t> cell_first(msc.number_of_cells(), none), cell_second(msc.number_of_cells(), none);
    slot_cell_.assign(4 * saddles.size(), none);
    alias_.assign(4 * saddles.size(), none);
    for(std::size_t s = 0; s < 4 * saddles.size(); ++s)
    {
      if(slot_flag[s / 4][s % 4] == none) continue;
      alias_[s] = s;
      const std::size_t c = msc.flag_cell(slot_flag[s / 4][s % 4]);
      slot_cell_[s] = c;
      if(cell_first[c] == none) cell_first[c] = s;
      else if(cell_second[c] == none) cell_second[c] = s;
      else { error_ = "cell " + std::to_string(c) + " meets more than two saddle quadrants"; return; }
    }
    for(std::size_t c = 0; c < cell_first.size(); ++c)
    {
      if(cell_first[c] == none) continue;
      if(cell_second[c] == none) { error_ = "cell " + std::to_string(c) + " meets one saddle quadrant only"; return; }
      std::size_t x = cell_first[c], y = cell_second[c];
      const std::size_t kx0 = slot_quad(x), ky0 = slot_quad(y);
      const int jx0 = slot_side(x), jy0 = slot_side(y);
      if((jx0 + jy0) % 2 == 0 || quads_[kx0].corners[jx0] != quads_[ky0].corners[(jy0 + 1) % 4] ||
         quads_[kx0].corners[(jx0 + 1) % 4] != quads_[ky0].corners[jy0])
      { error_ = "cell " + std::to_string(c) + " glues two quads along sides that do not match"; return; }
      if(collapsed_[slot_quad(x)] && collapsed_[slot_quad(y)])
      { error_ = "cell " + std::to_string(c) + " lies between two border saddles"; return; }
      if(collapsed_[slot_quad(x)]) std::swap(x, y);
      if(collapsed_[slot_quad(y)]) { alias_[y] = x; continue; }   // x's side lies on the border
      const std::size_t kx = slot_quad(x), ky = slot_quad(y);
      const int jx = slot_side(x), jy = slot_side(y);
      quads_[kx].neighbor[jx] = ky; quads_[kx].neighbor_side[jx] = jy;
      quads_[ky].neighbor[jy] = kx; quads_[ky].neighbor_side[jy] = jx;
      quads_[kx].from_neighbor[jx] = side_gluing(kx, jx, ky, jy);
      quads_[ky].from_neighbor[jy] = side_gluing(ky, jy, kx, jx);
    }
    // across a collapsed saddle's ascending separatrix: from the chart of its quadrant 3's
    // owner into that of its quadrant 0's owner, the way round its maximum through the quads
    collapse_transition_.assign(saddles.size(), Chart_transition());
    for(std::size_t k = 0; k < saddles.size(); ++k)
    {
      if(!collapsed_[k]) continue;
      const std::size_t ya = alias_[4 * k], yb = alias_[4 * k + 3], M = quads_[k].corners[0];
      if(ya == none || yb == none || collapsed_[slot_quad(ya)] || collapsed_[slot_quad(yb)])
      { error_ = "border saddle " + std::to_string(saddles[k]) + " has a quadrant in no interior quad"; return; }
      std::size_t q = slot_quad(ya);
      int side_in = slot_side(ya);
      Chart_transition T;
      bool closed = false;
      for(std::size_t step = 0; step <= quads_.size() && !closed; ++step)
      {
        const Quad& Q = quads_[q];
        const int c = Q.corners[side_in] == M ? side_in : (side_in + 1) % 4;
        if(Q.corners[c] != M) break;
        const int side_out = side_in == c ? (c + 3) % 4 : c;
        if(Q.neighbor[side_out] == none) { closed = q == slot_quad(yb) && side_out == slot_side(yb); break; }
        T = T * Q.from_neighbor[side_out];
        side_in = Q.neighbor_side[side_out];
        q = Q.neighbor[side_out];
      }
      if(!closed)
      { error_ = "the quads around the maximum of border saddle " + std::to_string(saddles[k]) + " do not reach the border"; return; }
      collapse_transition_[k] = T;
    }

    // arcs and the walls they make
    arcs_.assign(4 * saddles.size(), {});
    for(const Separatrix& sp : msc.separatrices())
    {
      const std::size_t k = saddle_of_edge[sp.saddle];
      if(k == none || sp.cells.empty()) continue;
      std::size_t q;
      if(sp.ascending) q = sp.cells.front() == saddle_t01[k][0] ? 0 : 2;
      else q = sp.cells.front() == saddle_ab[k][0] ? 1 : 3;
      arcs_[4 * k + q] = sp.cells;
    }
    for(std::size_t s = 0; s < arcs_.size(); ++s)
      if(arcs_[s].empty() && !(collapsed_[s / 4] && s % 4 == 2)) { error_ = "saddle " + std::to_string(saddles[s / 4]) + " lacks a separatrix"; return; }
    primal_stack_.assign(E, {});
    dual_stack_.assign(E, {});
    std::vector<std::vector<std::size_t>> primal_at(E), dual_at(E);   // (arc, step) pairs, encoded
    for(std::size_t s = 0; s < arcs_.size(); ++s)
    {
      const std::vector<std::size_t>& P = arcs_[s];
      for(std::size_t i = 0; i + 1 < P.size(); ++i)
      {
        const std::size_t g = (s % 2 == 1) ? G.vertex_edge[P[i]] : G.face_edge[P[i]];
        ((s % 2 == 1) ? primal_at : dual_at)[g].push_back(s);
      }
    }
    // CW position of every edge around every vertex (one fan; on the border the gap between its
    // ends holds no separatrix, so the circular order is still the order of the arcs)
    std::vector<std::vector<std::size_t>> cw_edges(V);
    for(std::size_t v = 0; v < V; ++v)
    {
      std::size_t last = none;
      if(HE_.for_each_incoming(v, [&](std::size_t h) { cw_edges[v].push_back(C_->face_edges[h / 3][h % 3]); last = h; }))
        cw_edges[v].push_back(C_->face_edges[last / 3][(last % 3 + 1) % 3]);   // the other border edge
    }
    auto ccw_angle_at_vertex = [&](std::size_t z, std::size_t out, std::size_t in) {
      const std::vector<std::size_t>& L = cw_edges[z];
      const std::size_t po = std::find(L.begin(), L.end(), out) - L.begin(), pi = std::find(L.begin(), L.end(), in) - L.begin();
      return (po + L.size() - pi) % L.size();
    };
    auto ccw_angle_at_face = [&](std::size_t z, std::size_t out, std::size_t in) {
      std::size_t ko = 0, ki = 0;
      while(C_->face_edges[z][ko] != out) ++ko;
      while(C_->face_edges[z][ki] != in) ++ki;
      return (ki + 3 - ko) % 3;
    };
    auto step_of = [&](std::size_t s, std::size_t g) {
      const std::vector<std::size_t>& P = arcs_[s];
      for(std::size_t i = 0; i + 1 < P.size(); ++i)
        if(((s % 2 == 1) ? G.vertex_edge[P[i]] : G.face_edge[P[i]]) == g) return i;
      return none;
    };
    bool order_error = false;
    auto left_of = [&](std::size_t g, std::size_t A, std::size_t B) {
      // is arc A left of arc B on wall g (both run along it)?
      const bool primal = A % 2 == 1;
      const std::vector<std::size_t>& PA = arcs_[A];
      const std::vector<std::size_t>& PB = arcs_[B];
      std::size_t ia = step_of(A, g), ib = step_of(B, g);
      while(ia > 0 && ib > 0 && PA[ia - 1] == PB[ib - 1]) { --ia; --ib; }
      const std::size_t z = PA[ia];
      auto edge_in = [&](std::size_t s, const std::vector<std::size_t>& P, std::size_t i) {
        if(i == 0) return saddles[s / 4];
        return primal ? G.vertex_edge[P[i - 1]] : G.face_edge[P[i - 1]];
      };
      const std::size_t out = primal ? G.vertex_edge[z] : G.face_edge[z];
      const std::size_t in_a = edge_in(A, PA, ia), in_b = edge_in(B, PB, ib);
      if(in_a == in_b) { order_error = true; return A < B; }
      return primal ? ccw_angle_at_vertex(z, out, in_a) < ccw_angle_at_vertex(z, out, in_b)
                    : ccw_angle_at_face(z, out, in_a) < ccw_angle_at_face(z, out, in_b);
    };
    for(std::size_t g = 0; g < E; ++g)
    {
      for(int pass = 0; pass < 2; ++pass)
      {
        std::vector<std::size_t> stack = pass == 0 ? primal_at[g] : dual_at[g];
        if(stack.empty()) continue;
        std::stable_sort(stack.begin(), stack.end(), [&](std::size_t A, std::size_t B) { return left_of(g, A, B); });
        (pass == 0 ? primal_stack_ : dual_stack_)[g] = stack;
      }
    }
    if(order_error) { error_ = "two separatrices share their whole path"; return; }

    // walls: saddle edges and edges carrying a stack of arcs
    saddle_index_ = saddle_of_edge;
    edge_vertex_ = G.edge_vertex;
    edge_face_ = G.edge_face;

    // flag charts: breadth-first from the slots, never across a wall
    const std::size_t flags = 6 * F;
    flag_slot_.assign(flags, none);
    std::vector<std::size_t> queue;
    for(std::size_t s = 0; s < 4 * saddles.size(); ++s)
    {
      const std::size_t fl = slot_flag[s / 4][s % 4];
      if(fl == none) continue;
      flag_slot_[fl] = alias_[s];
      queue.push_back(fl);
    }
    for(std::size_t head = 0; head < queue.size(); ++head)
    {
      const std::size_t fl = queue[head];
      for(int a = 0; a < 3; ++a)
      {
        const std::size_t g = flag_neighbor(fl, a);
        if(g == none || flag_slot_[g] != none || wall(fl, a)) continue;
        flag_slot_[g] = flag_slot_[fl];
        queue.push_back(g);
      }
    }
    for(std::size_t fl = 0; fl < flags; ++fl)
      if(flag_slot_[fl] == none) { error_ = "face " + std::to_string(fl / 6) + " is in no saddle's quad"; return; }
    for(std::size_t fl = 0; fl < flags; ++fl)
      if(slot_cell_[flag_slot_[fl]] != msc.flag_cell(fl)) { error_ = "flag " + std::to_string(fl) + " left its cell"; return; }

    // each face: its flags chained from the one after the cut, their transitions into the
    // face's chart (the chart of the first flag)
    face_flag_transition_.assign(flags, Chart_transition());
    for(std::size_t t = 0; t < F; ++t)
    {
      const int k = cut_vertex_[t] < 3 ? cut_vertex_[t] : 2;
      // CCW around the centre: flag 2k+1, 2k (edge e_k from v_{k-1} to v_k), then edge e_{k+1}
      std::array<std::size_t, 6> chain;
      for(int i = 0; i < 3; ++i)
      {
        const int kk = (k + 1 + i) % 3;
        chain[2 * i] = 6 * t + 2 * kk + 1;
        chain[2 * i + 1] = 6 * t + 2 * kk;
      }
      face_quad_[t] = slot_quad(flag_slot_[chain[0]]);
      face_flag_transition_[chain[0]] = Chart_transition();
      for(int i = 0; i + 1 < 6; ++i)
        face_flag_transition_[chain[i + 1]] = face_flag_transition_[chain[i]] * flag_transition(chain[i], chain[i + 1]);
    }
    if(!error_.empty()) return;
    // half-edge transitions: through the flags at v_k on both sides of edge e_k
    for(std::size_t t = 0; t < F; ++t)
      for(std::size_t k = 0; k < 3; ++k)
      {
        const std::size_t h = 3 * t + k, o = HE_.opposite[h];
        if(o == none) continue;   // the border
        const std::size_t a = 6 * t + 2 * k, u = o / 3;
        const std::size_t b = flag_of(u, C_->face_edges[t][k], C_->face_vertices[t][k]);
        into_[h] = face_flag_transition_[a] * flag_transition(a, b) * face_flag_transition_[b].inverse();
      }
    if(!error_.empty()) return;

    // node positions per face corner, carried around the node from one face where it is known
    for(std::size_t n = 0; n < nodes_.size(); ++n)
    {
      const std::size_t v = nodes_[n].vertex;
      std::vector<std::size_t> fan;
      const bool border = HE_.for_each_incoming(v, [&](std::size_t h) { fan.push_back(h); });
      nodes_[n].on_border = border;
      std::size_t start = 0;
      if(nodes_[n].maximum && !border)
        while(fan[start] / 3 != nodes_[n].extremum) ++start;
      const std::size_t h0 = fan[start], t0 = h0 / 3;
      const std::size_t fl = 6 * t0 + 2 * (h0 % 3);   // flag (v, e_k, t0)
      const std::size_t slot = flag_slot_[fl];
      const int j = slot_side(slot);
      const int corner = ((j % 2 == 1) != nodes_[n].maximum) ? j : (j + 1) % 4;   // odd corners are minima
      if(quads_[slot_quad(slot)].corners[corner] != n)
      { error_ = "node " + std::to_string(n) + " is not a corner of the quad of a face around it"; return; }
      std::array<double, 2> p = face_flag_transition_[fl](corner_uv(corner));
      for(std::size_t i = 0; i < fan.size(); ++i)
      {
        const std::size_t h = fan[(start + i) % fan.size()];
        node_uv_[h] = p;
        if(border && i + 1 == fan.size()) break;
        const std::size_t h_next = HE_.opposite[Triangle_halfedges::next(h)];
        p = into_[h_next](p);
      }
      if(border) continue;
      const std::array<double, 2>& q = node_uv_[fan[start]];
      if(std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) > 1e-9)
      { error_ = "the transitions around node " + std::to_string(n) + " do not fix its corner"; return; }
    }

    // border lines: each border edge lies on the border side of the cell next to the border
    // (beyond the arcs merged onto it), a line u = const or v = const in its face's chart
    // (stored only with a border: on closed meshes these 24 bytes a flag were a tenth of the atlas)
    if(std::find(HE_.opposite.begin(), HE_.opposite.end(), none) != HE_.opposite.end())
      border_line_.assign(flags, {0., 0., 0.});
    for(std::size_t t = 0; t < F; ++t)
      for(std::size_t k = 0; k < 3; ++k)
      {
        if(HE_.opposite[3 * t + k] != none) continue;
        const std::size_t e = C_->face_edges[t][k];
        for(std::size_t fl : {6 * t + 2 * k, 6 * t + 2 * k + 1})
        {
          const std::size_t x = flag_slot_[fl];
          std::size_t b = x;               // the slot whose side is the border
          Chart_transition T;              // chart of b → chart of x
          const std::vector<std::size_t>& stack = primal_stack_[e];
          if(saddle_index_[e] == none)
          {
            if(stack.empty()) { error_ = "border edge " + std::to_string(e) + " carries no separatrix"; return; }
            const bool x_left = C_->face_vertices[t][(k + 2) % 3] == edge_vertex_[e];
            const std::size_t outer = x_left ? stack.back() : stack.front();
            if(!collapsed_[outer / 4] || outer % 4 != (x_left ? 3u : 1u))
            {
              error_ = "border edge " + std::to_string(e) + " is not a border saddle's separatrix";
#ifdef CGAL_SQ_DEBUG_ATLAS
              for(std::size_t a : stack) error_ += " [" + std::to_string(a / 4) + (collapsed_[a / 4] ? "c" : "") + " q" + std::to_string(a % 4) + "]";
              error_ += x_left ? " left" : " right";
#endif
              return;
            }
            if(x_left)
            {
              b = alias_[outer];
              T = across_stack(stack.data(), 0, stack.size() - 1, x, b, e);
            }
            else
            {
              b = alias_[4 * (outer / 4)];
              T = across_stack(stack.data(), 1, stack.size(), b, x, e).inverse();
            }
            if(!error_.empty()) return;
          }
          const Chart_transition to_face = face_flag_transition_[fl] * T;
          const auto p = to_face(corner_uv(slot_side(b))), q = to_face(corner_uv(slot_side(b) + 1));
          if(std::abs(p[0] - q[0]) < 1e-9) border_line_[fl] = {0., p[0], 1.};
          else border_line_[fl] = {1., p[1], 1.};
        }
      }

    // the collapsed quads go: renumber the others
    std::vector<std::size_t> renumber(quads_.size(), none);
    std::vector<Quad> live;
    for(std::size_t k = 0; k < quads_.size(); ++k)
      if(!collapsed_[k]) { renumber[k] = live.size(); live.push_back(quads_[k]); }
    for(Quad& Q : live)
      for(std::size_t& nb : Q.neighbor)
        if(nb != none) nb = renumber[nb];
    std::vector<std::size_t> cells(4 * live.size(), none);
    for(std::size_t s = 0; s < slot_cell_.size(); ++s)
      if(!collapsed_[s / 4]) cells[4 * renumber[s / 4] + s % 4] = slot_cell_[s];
    for(std::size_t& s : flag_slot_) s = 4 * renumber[s / 4] + s % 4;
    for(std::size_t& k : face_quad_) k = renumber[k];
    quads_.swap(live);
    slot_cell_.swap(cells);
  }

  // Quad kx's side jx glued to quad ky's side jy: the transition from ky's chart into kx's,
  // corner jy + 1 of ky onto corner jx of kx, corner jy onto corner jx + 1.
  Chart_transition side_gluing(std::size_t, int jx, std::size_t, int jy) const
  {
    Chart_transition T;
    T.r = ((jx - jy + 2) % 4 + 4) % 4;
    const auto A = corner_uv(jx), B = Chart_transition::rotate(T.r, corner_uv(jy + 1));
    T.t = {A[0] - B[0], A[1] - B[1]};
    return T;
  }

  // The three neighbours of a flag: a = 0 across (mid e, centre), 1 across (v, centre),
  // 2 across the half (v, mid e) into the other face.
  std::size_t flag_neighbor(std::size_t fl, int a) const
  {
    const std::size_t t = fl / 6, k = (fl % 6) / 2, j = fl % 2;
    if(a == 0) return fl ^ 1;
    if(a == 1) return j == 0 ? 6 * t + 2 * ((k + 1) % 3) + 1 : 6 * t + 2 * ((k + 2) % 3);
    const std::size_t e = C_->face_edges[t][k], u = C_->other_face(e, t);
    const std::size_t v = C_->face_vertices[t][j == 0 ? k : (k + 2) % 3];
    return u == none ? none : flag_of(u, e, v);
  }
  bool wall(std::size_t fl, int a) const
  {
    const std::size_t e = C_->face_edges[fl / 6][(fl % 6) / 2];
    if(a == 1) return false;
    if(saddle_index_[e] != none) return true;
    return a == 0 ? !dual_stack_[e].empty() : !primal_stack_[e].empty();
  }

  // The transition from the chart of flag y into the chart of flag x, adjacent flags.
  Chart_transition flag_transition(std::size_t x, std::size_t y)
  {
    int a = -1;
    for(int i = 0; i < 3; ++i)
      if(flag_neighbor(x, i) == y) a = i;
    if(a < 0) { error_ = "internal: flags " + std::to_string(x) + " and " + std::to_string(y) + " are not adjacent"; return {}; }
    const std::size_t sx = flag_slot_[x], sy = flag_slot_[y];
    if(!wall(x, a))
    {
      if(slot_cell_[sx] != slot_cell_[sy]) { error_ = "flags " + std::to_string(x) + ", " + std::to_string(y) + " in two cells without a wall"; return {}; }
      return within_cell(sx, sy);
    }
    // the stack of arcs on the wall, left to right, and whether x is on its left
    const std::size_t t = x / 6, k = (x % 6) / 2, e = C_->face_edges[t][k];
    // (a pointer into the stored stacks, not a copy of one per flag pair)
    std::size_t saddle_arc = none;
    const std::size_t* stack = &saddle_arc;
    std::size_t stack_size = 1;
    bool x_left;
    if(saddle_index_[e] != none)
    {
      // arcs leaving the saddle's centre: (q = 0) into t0, (2) into t1, (1) to a, (3) to b
      const std::size_t ks = saddle_index_[e];
      const std::size_t t0 = C_->edge_faces[e][0];
      std::size_t i = 0;
      while(C_->face_edges[t0][i] != e) ++i;
      const std::size_t va = C_->face_vertices[t0][(i + 2) % 3];
      if(a == 0)
      {
        saddle_arc = 4 * ks + (t == t0 ? 0 : 2);
        x_left = x % 2 == 1;                    // travelling into the face: v_{k-1}'s flag on the left
      }
      else
      {
        const std::size_t v = C_->face_vertices[t][x % 2 == 0 ? k : (k + 2) % 3];
        saddle_arc = 4 * ks + (v == va ? 1 : 3);
        x_left = (v == va) ? t != t0 : t == t0; // towards a the left face is t1; towards b, t0
      }
    }
    else if(a == 0)
    {
      stack = dual_stack_[e].data();
      stack_size = dual_stack_[e].size();
      const std::size_t u = edge_face_[e];     // the arcs run from u through e
      x_left = (t == u) ? x % 2 == 0 : x % 2 == 1;
    }
    else
    {
      stack = primal_stack_[e].data();
      stack_size = primal_stack_[e].size();
      const std::size_t w = edge_vertex_[e];   // the arcs run from w along e
      x_left = C_->face_vertices[t][(k + 2) % 3] == w;   // e_k runs w → other in t: t on the left
    }
    if(stack_size == 0) { error_ = "internal: a wall without arcs at edge " + std::to_string(e); return {}; }
    const std::size_t L = x_left ? sx : sy, R = x_left ? sy : sx;
    // left of arc 4k+q is slot 4k+q, right of it slot 4k+q−1
    const Chart_transition T = across_stack(stack, 0, stack_size, L, R, e);   // chart of R → chart of L
    return x_left ? T : T.inverse();
  }

  // The transition from the chart of slot R into that of slot L across the arcs [first, last)
  // of a stack (left to right; L left of the first, R right of the last). Left of arc 4k+q is
  // slot 4k+q, right of it slot 4k+q−1; across a collapsed saddle's ascending arc (q = 0) the
  // quadrants are the aliases, joined the way round the maximum.
  Chart_transition across_stack(const std::size_t* stack, std::size_t first, std::size_t last, std::size_t L,
                                std::size_t R, std::size_t e)
  {
    Chart_transition T;
    std::size_t current = L;
    for(std::size_t i = first; i < last; ++i)
    {
      const std::size_t arc = stack[i], k = arc / 4;
      std::size_t left = arc, right = 4 * k + (arc % 4 + 3) % 4;
      if(collapsed_[k])
      {
        if(arc % 4 != 0) { error_ = "a border separatrix leaves the border at edge " + std::to_string(e); return {}; }
        left = alias_[left];
        right = alias_[right];
      }
      if(slot_cell_[left] != slot_cell_[current])
      { error_ = "the stack of separatrices at edge " + std::to_string(e) + " is out of order"; return {}; }
      T = T * within_cell(current, left);
      if(collapsed_[k]) T = T * collapse_transition_[k];
      current = right;
    }
    if(slot_cell_[current] != slot_cell_[R])
    { error_ = "the stack of separatrices at edge " + std::to_string(e) + " does not end in the right cell"; return {}; }
    return T * within_cell(current, R);
  }

  std::shared_ptr<const internal::Mesh_connectivity> mesh_;   // shared with the complex (and its copies)
  const internal::Triangle_complex* C_;
  Triangle_halfedges HE_;
  int d_;
  std::string error_;
  std::vector<Quad> quads_;
  std::vector<Node> nodes_;
  std::vector<std::size_t> node_of_vertex_, face_quad_, slot_cell_, flag_slot_;
  std::vector<int> cut_vertex_, valence_;
  // arc 4k + q, from saddle k's centre to corner q of its quad: its path of vertices
  // (descending, q odd) or faces (ascending, q even) from the saddle to the extremum
  std::vector<std::vector<std::size_t>> arcs_;
  std::vector<std::vector<std::size_t>> primal_stack_, dual_stack_;
  std::vector<std::size_t> saddle_index_, edge_vertex_, edge_face_;
  std::vector<unsigned char> collapsed_;              // per saddle: a border saddle
  std::vector<std::size_t> alias_;                    // per slot: the live slot it stands for
  std::vector<Chart_transition> collapse_transition_;  // per collapsed saddle (see build)
  std::vector<std::array<double, 3>> border_line_;     // per flag on a border edge: axis, value, set
  std::vector<Chart_transition> face_flag_transition_, into_;
  std::vector<std::array<double, 2>> node_uv_;
};

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
