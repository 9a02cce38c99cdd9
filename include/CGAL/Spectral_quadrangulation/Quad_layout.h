// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 5a: the quad layout. A partition of the mesh faces into patches (the quasi-dual
// quads or the primal cells of a Morse–Smale complex, or any labelling) becomes a quad layout:
// every patch a disk with four corners (the nodes) and four sides (mesh edge paths), each
// interior side glued to one side of a neighbour patch by a transition of the plane (a rotation
// by r·90° plus a translation) between their charts. Patch p's chart is the integer rectangle
// [0, W_p] × [0, H_p]; W_p and H_p are the subdivision counts of its sides (Dong et al. 2006's
// d × d grid when all counts are d; per-chain counts otherwise, ALGORITHMS.md §5.2 and §6.1).
//
// The layout is read off the labels alone: a node is a vertex where three or more patches meet
// (two on the mesh border) or a vertex the caller names (border corners, valence-2 extrema).
// `error()` says why a labelling is not a quad layout; nothing later runs on an invalid one.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_QUAD_LAYOUT_H
#define CGAL_SPECTRAL_QUADRANGULATION_QUAD_LAYOUT_H

#include <CGAL/Spectral_quadrangulation/internal/Discrete_gradient.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// A transition between integer-grid charts: x ↦ R^r x + t, R the rotation by 90°.
struct Chart_transition
{
  int r = 0;
  std::array<double, 2> t{{0., 0.}};

  static std::array<double, 2> rotate(int r, const std::array<double, 2>& x)
  {
    switch(((r % 4) + 4) % 4)
    {
      case 0: return x;
      case 1: return {-x[1], x[0]};
      case 2: return {-x[0], -x[1]};
      default: return {x[1], -x[0]};
    }
  }
  std::array<double, 2> operator()(const std::array<double, 2>& x) const
  {
    const auto y = rotate(r, x);
    return {y[0] + t[0], y[1] + t[1]};
  }
  /// (this ∘ other)(x) = this(other(x))
  Chart_transition operator*(const Chart_transition& other) const
  {
    Chart_transition c;
    c.r = (r + other.r) % 4;
    const auto y = rotate(r, other.t);
    c.t = {y[0] + t[0], y[1] + t[1]};
    return c;
  }
  Chart_transition inverse() const
  {
    Chart_transition c;
    c.r = (4 - r) % 4;
    const auto y = rotate(c.r, t);
    c.t = {-y[0], -y[1]};
    return c;
  }
  bool is_identity() const { return r == 0 && t[0] == 0. && t[1] == 0.; }
};

/// Half-edges of a triangle complex as plain indices: half-edge 3t + k of face t runs from
/// vertex v_{k−1} to v_k (the edge `face_edges[t][k]` of `internal::Triangle_complex`).
struct Triangle_halfedges
{
  static constexpr std::size_t none = internal::no_cell;
  std::vector<std::size_t> opposite;        // none on the mesh border
  std::vector<std::size_t> vertex_corner;   // one half-edge ending at each vertex

  Triangle_halfedges() = default;
  explicit Triangle_halfedges(const internal::Triangle_complex& C)
  {
    const std::size_t F = C.number_of_faces();
    opposite.assign(3 * F, none);
    vertex_corner.assign(C.number_of_vertices(), none);
    for(std::size_t t = 0; t < F; ++t)
      for(std::size_t k = 0; k < 3; ++k)
      {
        const std::size_t e = C.face_edges[t][k], u = C.other_face(e, t);
        if(vertex_corner[C.face_vertices[t][k]] == none) vertex_corner[C.face_vertices[t][k]] = 3 * t + k;
        if(u == none || u == t) continue;
        for(std::size_t j = 0; j < 3; ++j)
          if(C.face_edges[u][j] == e) opposite[3 * t + k] = 3 * u + j;
      }
  }
  static std::size_t face(std::size_t h) { return h / 3; }
  static std::size_t next(std::size_t h) { return 3 * (h / 3) + (h % 3 + 1) % 3; }
  static std::size_t prev(std::size_t h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }
  /// The half-edges ending at v, one per face, clockwise around v (a face's successor shares
  /// the edge after it); on the border from the first face after the border. Returns whether
  /// v is on the border.
  template <class Fn>
  bool for_each_incoming(std::size_t v, Fn fn) const
  {
    std::size_t start = vertex_corner[v];
    bool border = false;
    for(std::size_t h = start;;)
    {
      const std::size_t g = opposite[h];               // step counter-clockwise to the border
      if(g == none) { border = true; start = h; break; }
      h = prev(g);
      if(h == start) break;
    }
    for(std::size_t h = start;;)
    {
      fn(h);
      const std::size_t g = opposite[next(h)];
      if(g == none) break;
      h = g;
      if(h == start) break;
    }
    return border;
  }
};

/// The quad layout of a face labelling. See the file comment.
class Quad_layout
{
public:
  static constexpr std::size_t none = internal::no_cell;

  struct Side
  {
    std::size_t patch = none;
    int index = 0;                        // 0..3: from corner `index` to corner `index + 1`
    std::vector<std::size_t> halfedges;   // in order, the patch on their left
    std::size_t twin = none;              // the glued side of the neighbour; none on the border
    Chart_transition from_twin;           // twin's patch chart → this patch's chart
    std::size_t chain = none;             // sides tied by opposite sides and gluing share a count
    double length = 0;
  };
  struct Patch
  {
    std::array<std::size_t, 4> corners{{none, none, none, none}};   // node vertices, CCW
    std::array<std::size_t, 4> sides{{none, none, none, none}};
    std::vector<std::size_t> faces;
    int width = 0, height = 0;
  };

  Quad_layout() = default;

  /// Builds the layout of the labelling `face_patch` (patch ids 0..P−1, one per face) on the
  /// complex `C` (which must outlive the layout). `extra_nodes` are vertices to treat as nodes
  /// besides the junctions (border corners, valence-2 nodes); those inside a patch are ignored.
  ///
  /// With `cluster_edges` > 0, a junction joined to a named node by a path of at most that many
  /// patch-border edges (through no other named node) is merged into it: the path becomes part
  /// of the node, and the side it was between two patches has zero length. This absorbs the
  /// junctions a pinched Morse–Smale cell leaves next to its extremum. With `cluster_path`
  /// (one flag per vertex), such paths may only run through flagged vertices (and nodes): the
  /// separatrices, along which the pinched cells' sides have merged.
  Quad_layout(const internal::Triangle_complex& C, std::vector<std::size_t> face_patch,
              const std::vector<std::size_t>& extra_nodes = {}, int cluster_edges = 0,
              const std::vector<unsigned char>* cluster_path = nullptr)
    : C_(&C), H_(C), face_patch_(std::move(face_patch)), cluster_path_(cluster_path)
  {
    build(extra_nodes, cluster_edges);
  }

  /// Empty when the labelling is a quad layout; otherwise why not (the first problem found).
  const std::string& error() const { return error_; }
  bool is_valid() const { return error_.empty(); }

  const internal::Triangle_complex& complex() const { return *C_; }
  const Triangle_halfedges& halfedges() const { return H_; }
  std::size_t number_of_patches() const { return patches_.size(); }
  std::size_t number_of_sides() const { return sides_.size(); }
  const Patch& patch(std::size_t p) const { return patches_[p]; }
  const Side& side(std::size_t s) const { return sides_[s]; }
  std::size_t face_patch(std::size_t t) const { return face_patch_[t]; }
  const std::vector<std::size_t>& face_patches() const { return face_patch_; }
  bool is_node(std::size_t v) const { return is_node_[v] != 0; }
  /// The node a node vertex belongs to (itself unless merged into a named node's cluster).
  std::size_t node_of(std::size_t v) const { return node_rep_[v]; }
  const std::vector<std::size_t>& nodes() const { return nodes_; }
  /// The side that half-edge h lies on (none inside a patch).
  std::size_t halfedge_side(std::size_t h) const { return halfedge_side_[h]; }
  std::size_t number_of_chains() const { return chain_count_.size(); }
  int chain_count(std::size_t c) const { return chain_count_[c]; }
  double chain_length(std::size_t c) const { return chain_length_[c]; }
  /// Number of patch corners at node v (its valence in the quad mesh).
  std::size_t node_valence(std::size_t v) const { return node_valence_[v]; }
  bool is_border_vertex(std::size_t v) const { return border_vertex_[v] != 0; }

  /// Corner k of patch p in its chart: (0,0), (W,0), (W,H), (0,H).
  std::array<double, 2> corner_uv(std::size_t p, int k) const
  {
    const double W = patches_[p].width, H = patches_[p].height;
    switch(((k % 4) + 4) % 4)
    {
      case 0: return {0., 0.};
      case 1: return {W, 0.};
      case 2: return {W, H};
      default: return {0., H};
    }
  }

  /// Sets every chain count to d ≥ 1 (the paper's uniform d × d subdivision).
  void set_uniform_subdivision(int d)
  {
    std::fill(chain_count_.begin(), chain_count_.end(), (std::max)(1, d));
    update_charts();
  }
  /// Sets each chain count to round(mean side length of the chain / h), at least 1.
  void set_subdivision_by_length(double h)
  {
    for(std::size_t c = 0; c < chain_count_.size(); ++c)
      chain_count_[c] = (std::max)(1, static_cast<int>(std::lround(chain_length_[c] / h)));
    update_charts();
  }
  /// Side lengths, from one length per edge of the complex (set_subdivision_by_length uses them).
  void set_edge_lengths(const std::vector<double>& edge_length)
  {
    std::vector<std::size_t> members(chain_count_.size(), 0);
    std::fill(chain_length_.begin(), chain_length_.end(), 0.);
    for(Side& s : sides_)
    {
      s.length = 0;
      for(std::size_t h : s.halfedges) s.length += edge_length[C_->face_edges[h / 3][h % 3]];
      chain_length_[s.chain] += s.length;
      ++members[s.chain];
    }
    for(std::size_t c = 0; c < chain_length_.size(); ++c)
      if(members[c] > 0) chain_length_[c] /= static_cast<double>(members[c]);
  }

private:
  void fail(const std::string& why)
  {
    if(error_.empty()) error_ = "quad layout: " + why;
  }

  bool is_patch_boundary(std::size_t h) const
  {
    const std::size_t g = H_.opposite[h];
    return g == none || face_patch_[g / 3] != face_patch_[h / 3];
  }
  std::size_t label_across(std::size_t h) const
  {
    const std::size_t g = H_.opposite[h];
    return g == none ? none : face_patch_[g / 3];
  }
  // the next half-edge on the boundary of h's patch after h (the patch on the left)
  std::size_t next_boundary(std::size_t h) const
  {
    std::size_t g = Triangle_halfedges::next(h);
    while(!is_patch_boundary(g)) g = Triangle_halfedges::next(H_.opposite[g]);
    return g;
  }

  void build(const std::vector<std::size_t>& extra_nodes, int cluster_edges)
  {
    const internal::Triangle_complex& C = *C_;
    const std::size_t F = C.number_of_faces(), V = C.number_of_vertices();
    if(face_patch_.size() != F) { fail("one label per face expected"); return; }
    std::size_t P = 0;
    for(std::size_t l : face_patch_)
    {
      if(l == none) { fail("a face has no patch"); return; }
      P = (std::max)(P, l + 1);
    }
    patches_.assign(P, Patch());
    for(std::size_t t = 0; t < F; ++t) patches_[face_patch_[t]].faces.push_back(t);
    for(std::size_t p = 0; p < P; ++p)
      if(patches_[p].faces.empty()) { fail("patch " + std::to_string(p) + " has no face"); return; }

    // nodes: sectors of equal label around each vertex
    is_node_.assign(V, 0);
    border_vertex_.assign(V, 0);
    std::vector<unsigned char> on_boundary(V, 0), hinted(V, 0);
    for(std::size_t v : extra_nodes) if(v < V) hinted[v] = 1;
    for(std::size_t v = 0; v < V; ++v)
    {
      if(H_.vertex_corner[v] == none) continue;
      std::size_t changes = 0, count = 0;
      std::size_t first = none, last = none;
      const bool border = H_.for_each_incoming(v, [&](std::size_t h) {
        const std::size_t l = face_patch_[h / 3];
        if(first == none) first = l;
        else if(l != last) ++changes;
        last = l;
        ++count;
      });
      std::size_t sectors = changes + 1;
      if(!border && first != last) ++changes;
      if(!border) sectors = (std::max)(std::size_t(1), changes);
      border_vertex_[v] = border;
      on_boundary[v] = border || sectors >= 2;
      if((border && sectors >= 2) || (!border && sectors >= 3) || (hinted[v] && on_boundary[v])) is_node_[v] = 1;
    }
    node_rep_.assign(V, none);
    for(std::size_t v = 0; v < V; ++v) if(is_node_[v]) node_rep_[v] = v;
    if(cluster_edges > 0)
    {
      // breadth-first along patch-border edges from each named node, absorbing junctions
      auto border_edge = [&](std::size_t e) {
        const auto& f = C.edge_faces[e];
        return f[1] == none || face_patch_[f[0]] != face_patch_[f[1]];
      };
      std::vector<std::size_t> parent(V, none);
      std::vector<int> depth(V, -1);
      for(std::size_t h : extra_nodes)
      {
        if(h >= V || !is_node_[h] || node_rep_[h] != h) continue;
        std::vector<std::size_t> queue{h}, seen{h};
        depth[h] = 0;
        for(std::size_t head = 0; head < queue.size(); ++head)
        {
          const std::size_t v = queue[head];
          if(v != h && is_node_[v] && node_rep_[v] == v && !hinted[v])
            for(std::size_t w = v; w != h && node_rep_[w] != h; w = parent[w]) { node_rep_[w] = h; is_node_[w] = 1; }
          if(depth[v] >= cluster_edges || (v != h && hinted[v])) continue;
          for(std::size_t e : C.vertex_edges[v])
          {
            const std::size_t w = C.other_vertex(e, v);
            if(depth[w] >= 0 || !border_edge(e) || (node_rep_[w] != none && node_rep_[w] != w && node_rep_[w] != h)) continue;
            if(cluster_path_ && !(*cluster_path_)[w] && !is_node_[w]) continue;
            depth[w] = depth[v] + 1;
            parent[w] = v;
            queue.push_back(w);
            seen.push_back(w);
          }
        }
        for(std::size_t v : seen) { depth[v] = -1; parent[v] = none; }
      }
    }
    for(std::size_t v = 0; v < V; ++v) if(is_node_[v] && node_rep_[v] == v) nodes_.push_back(v);

    // each patch: one boundary loop through distinct vertices, four corners, a disk
    halfedge_side_.assign(3 * F, none);
    node_valence_.assign(V, 0);
    std::vector<unsigned char> seen_halfedge(3 * F, 0);
    std::vector<std::size_t> loop_mark(V, none);
    for(std::size_t p = 0; p < P && error_.empty(); ++p)
    {
      Patch& Q = patches_[p];
      std::size_t start = none, boundary_halfedges = 0;
      std::vector<std::size_t> patch_vertices;
      for(std::size_t t : Q.faces)
        for(std::size_t k = 0; k < 3; ++k)
        {
          patch_vertices.push_back(C.face_vertices[t][k]);
          if(is_patch_boundary(3 * t + k))
          {
            ++boundary_halfedges;
            if(start == none) start = 3 * t + k;
          }
        }
      std::sort(patch_vertices.begin(), patch_vertices.end());
      patch_vertices.erase(std::unique(patch_vertices.begin(), patch_vertices.end()), patch_vertices.end());
      if(start == none) { fail("patch " + std::to_string(p) + " has no boundary (it is a closed surface)"); return; }
      const long euler = static_cast<long>(patch_vertices.size()) -
                         static_cast<long>((3 * Q.faces.size() + boundary_halfedges) / 2) +
                         static_cast<long>(Q.faces.size());
      if(euler != 1) { fail("patch " + std::to_string(p) + " is not a disk (Euler characteristic " + std::to_string(euler) + ")"); return; }
      std::vector<std::size_t> loop;
      for(std::size_t h = start;;)
      {
        const std::size_t w = C.face_vertices[h / 3][h % 3];
        if(loop_mark[w] == p) { fail("the boundary of patch " + std::to_string(p) + " meets itself at vertex " + std::to_string(w)); return; }
        loop_mark[w] = p;
        loop.push_back(h);
        seen_halfedge[h] = 1;
        h = next_boundary(h);
        if(h == start) break;
      }
      if(loop.size() != boundary_halfedges) { fail("patch " + std::to_string(p) + " has several boundary loops"); return; }
      // corners: runs of loop vertices of one node (a single vertex unless merged); side k
      // runs from the last vertex of corner k's run to the first of corner k+1's
      auto target = [&](std::size_t i) { return C.face_vertices[loop[i] / 3][loop[i] % 3]; };
      const std::size_t n = loop.size();
      std::vector<std::size_t> run_first, run_last, run_node;
      std::size_t i0 = n;
      for(std::size_t i = 0; i < n && i0 == n; ++i)
        if(is_node_[target(i)] && !(is_node_[target((i + n - 1) % n)] && node_rep_[target((i + n - 1) % n)] == node_rep_[target(i)]))
          i0 = i;
      if(i0 == n)
      {
        bool any = false;
        for(std::size_t i = 0; i < n; ++i) any = any || is_node_[target(i)];
        fail("patch " + std::to_string(p) + (any ? " has one corner" : " has 0 corners"));
        return;
      }
      for(std::size_t j = 0; j < n; ++j)
      {
        const std::size_t i = (i0 + j) % n, v = target(i);
        if(!is_node_[v]) continue;
        if(!run_node.empty() && run_node.back() == node_rep_[v] && run_last.back() == (i + n - 1) % n) { run_last.back() = i; continue; }
        run_first.push_back(i);
        run_last.push_back(i);
        run_node.push_back(node_rep_[v]);
      }
      if(run_node.size() != 4)
      {
        fail("patch " + std::to_string(p) + " has " + std::to_string(run_node.size()) + " corners");
        return;
      }
      std::size_t first = 0;
      for(std::size_t i = 1; i < 4; ++i) if(run_node[i] < run_node[first]) first = i;
      for(int k = 0; k < 4; ++k)
      {
        const std::size_t a = run_last[(first + k) % 4], b = run_first[(first + k + 1) % 4];
        Q.corners[k] = run_node[(first + k) % 4];
        ++node_valence_[Q.corners[k]];
        Side s;
        s.patch = p;
        s.index = k;
        for(std::size_t i = (a + 1) % n;; i = (i + 1) % n)
        {
          s.halfedges.push_back(loop[i]);
          if(i == b) break;
        }
        Q.sides[k] = sides_.size();
        for(std::size_t h : s.halfedges) halfedge_side_[h] = sides_.size();
        sides_.push_back(std::move(s));
      }
    }
    if(!error_.empty()) return;

    // gluing: the twin of a side holds the opposites of its half-edges, in reverse order
    for(std::size_t s = 0; s < sides_.size(); ++s)
    {
      Side& S = sides_[s];
      const std::size_t g = H_.opposite[S.halfedges.front()];
      for(std::size_t h : S.halfedges)
        if((H_.opposite[h] == none) != (g == none))
        { fail("side " + std::to_string(s) + " is partly on the mesh border"); return; }
      if(g == none) continue;
      const std::size_t t = halfedge_side_[g];
      const Side& T = sides_[t];
      bool ok = T.halfedges.size() == S.halfedges.size();
      for(std::size_t i = 0; ok && i < S.halfedges.size(); ++i)
        ok = H_.opposite[S.halfedges[i]] == T.halfedges[T.halfedges.size() - 1 - i];
      if(!ok) { fail("side " + std::to_string(s) + " of patch " + std::to_string(S.patch) + " is not glued to one side"); return; }
      S.twin = t;
    }

    // chains: opposite sides of a patch and glued sides share their subdivision count
    std::vector<std::size_t> root(sides_.size());
    std::iota(root.begin(), root.end(), std::size_t(0));
    auto find = [&](std::size_t x) { while(root[x] != x) x = root[x] = root[root[x]]; return x; };
    auto unite = [&](std::size_t a, std::size_t b) {
      a = find(a); b = find(b);
      if(a != b) root[(std::max)(a, b)] = (std::min)(a, b);
    };
    for(const Patch& Q : patches_) { unite(Q.sides[0], Q.sides[2]); unite(Q.sides[1], Q.sides[3]); }
    for(std::size_t s = 0; s < sides_.size(); ++s) if(sides_[s].twin != none) unite(s, sides_[s].twin);
    std::vector<std::size_t> chain_of_root(sides_.size(), none);
    for(std::size_t s = 0; s < sides_.size(); ++s)
    {
      const std::size_t r = find(s);
      if(chain_of_root[r] == none) { chain_of_root[r] = chain_count_.size(); chain_count_.push_back(1); }
      sides_[s].chain = chain_of_root[r];
    }
    chain_length_.assign(chain_count_.size(), 0.);
    std::vector<double> unit(C.number_of_edges(), 1.);
    set_edge_lengths(unit);
    update_charts();
  }

  void update_charts()
  {
    for(Patch& Q : patches_)
    {
      Q.width = chain_count_[sides_[Q.sides[0]].chain];
      Q.height = chain_count_[sides_[Q.sides[1]].chain];
    }
    // side a of P glued to side b of Q: R^r maps Q's side direction reversed onto P's,
    // R^r R^{b+2} = R^a, and Q's corner b+1 goes to P's corner a
    for(Side& S : sides_)
    {
      if(S.twin == none) continue;
      const Side& T = sides_[S.twin];
      Chart_transition phi;
      phi.r = ((S.index - T.index - 2) % 4 + 8) % 4;
      const auto c = corner_uv(S.patch, S.index);
      const auto d = Chart_transition::rotate(phi.r, corner_uv(T.patch, T.index + 1));
      phi.t = {c[0] - d[0], c[1] - d[1]};
      S.from_twin = phi;
    }
  }

  const internal::Triangle_complex* C_ = nullptr;
  const std::vector<unsigned char>* cluster_path_ = nullptr;
  Triangle_halfedges H_;
  std::vector<std::size_t> face_patch_;
  std::vector<Patch> patches_;
  std::vector<Side> sides_;
  std::vector<std::size_t> halfedge_side_, nodes_, node_valence_, node_rep_;
  std::vector<unsigned char> is_node_, border_vertex_;
  std::vector<int> chain_count_;
  std::vector<double> chain_length_;
  std::string error_;
};

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
