// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 4 (Huang et al. 2008 §3, §4; Dong et al. 2006): the piecewise-linear Morse–Smale
// complex of a scalar field given at the vertices of a triangle mesh. This header reads only
// the mesh connectivity and the field, so the stage is proven on analytic fields alone.
//
// Debug builds check every invariant after each operation (define CGAL_SQ_CHECK_INVARIANTS to
// do so in release builds, CGAL_SQ_CHECK_EVERY_STEP to check after every single cancellation).
//
// What it holds: the strict total order; the classification of piecewise-linear critical
// points (interior and border, saddles with multiplicity); a discrete gradient whose critical
// cells are the nodes (minima = vertices, saddles = edges, maxima = faces; a k-fold PL saddle
// gives k critical edges, so multi-saddles come unfolded); separatrices as gradient paths, which
// cannot cross by construction; cells, exact on the barycentric subdivision and given to the
// mesh faces by majority, every cell a quad; persistence cancellation; the quasi-dual complex.
// On a mesh with border everything is the half of a mirror-symmetric complex of the doubled
// surface (the Neumann view): the border consists of descending separatrices.
// Anti-cancellation splits extrema met by more than 7 cells (Huang et al. 2008 §4).
#ifndef CGAL_SPECTRAL_QUADRANGULATION_MORSE_SMALE_COMPLEX_H
#define CGAL_SPECTRAL_QUADRANGULATION_MORSE_SMALE_COMPLEX_H

#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>
#include <CGAL/Spectral_quadrangulation/internal/Discrete_gradient.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <numeric>
#include <ostream>
#include <queue>
#include <tuple>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

// What the complexes of fields on one mesh share: its vertex rings and its cells.
struct Mesh_connectivity
{
  Vertex_umbrellas rings;
  Triangle_complex complex;
  long euler_characteristic = 0;
};

} // namespace internal


/// Type of a vertex of a piecewise-linear field.
enum class Critical_point_type : unsigned char { regular, minimum, saddle, maximum };

inline std::ostream& operator<<(std::ostream& os, Critical_point_type t)
{
  static const char* names[] = {"regular", "minimum", "saddle", "maximum"};
  return os << names[static_cast<int>(t)];
}

/// The one strict total order on vertices used by every comparison of the stage: by value,
/// then by vertex index (simulation of simplicity; no epsilon anywhere).
struct Vertex_order
{
  const Eigen::VectorXd* f;
  explicit Vertex_order(const Eigen::VectorXd& field) : f(&field) {}
  /// true if vertex a comes before vertex b
  bool operator()(std::size_t a, std::size_t b) const
  {
    const double fa = (*f)[static_cast<Eigen::Index>(a)], fb = (*f)[static_cast<Eigen::Index>(b)];
    return fa < fb || (fa == fb && a < b);
  }
};

/// A critical vertex: its type and, for a saddle, its multiplicity (a k-fold saddle has k+1
/// ascending and k+1 descending wedges). Border vertices are classified on the mirrored link
/// (the Neumann view), so a border extremum or saddle counts one half in the Euler sum.
struct Critical_point
{
  std::size_t vertex;
  Critical_point_type type;
  int multiplicity;   // 1 for extrema and simple saddles
  bool on_border;
};

/// A separatrix: a gradient path from a saddle (a critical edge) to an extremum. A descending
/// one is a vertex path along mesh edges, from an endpoint of the saddle edge to a minimum
/// vertex; an ascending one is a face path, from a face of the saddle edge to a maximum face,
/// crossing the edges paired with its faces (never a border edge, so it always ends at a
/// maximum).
struct Separatrix
{
  std::size_t saddle;                 // edge index
  bool ascending;
  std::vector<std::size_t> cells;     // vertices (descending) or faces (ascending)
  std::size_t extremum;
};

/// Seconds spent by the phases of the last construction or simplification.
struct Morse_smale_timings
{
  double classification = 0, gradient = 0, separatrices = 0, cells = 0, quasi_dual = 0, cancellation = 0;
  double total() const { return classification + gradient + separatrices + cells + quasi_dual + cancellation; }
};

namespace internal {
struct Stopwatch
{
  std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  double lap()
  {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last).count();
    last = now;
    return s;
  }
};
} // namespace internal

/// The Morse–Smale complex of a field on a triangle mesh, its cells and its quasi-dual complex.
/// \tparam TriangleMesh a model of `FaceListGraph`, pure triangle and manifold
template <class TriangleMesh>
class Morse_smale_complex
{
public:
  /// Builds the complex of `f` (one value per vertex, indexed by the vertex index map of `np`).
  /// \cgalNamedParamsBegin
  ///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
  /// \cgalNamedParamsEnd
  /// \throws Invalid_input if `f` has the wrong size or a non-finite value, or if the mesh is
  ///   empty, not pure triangle or non-manifold.
  template <class NamedParameters = parameters::Default_named_parameters>
  Morse_smale_complex(const TriangleMesh& tm, const Eigen::VectorXd& f,
                      const NamedParameters& np = parameters::default_values())
    : Morse_smale_complex(make_connectivity(tm, np), tm, f, np)
  {}

  /// The mesh's connectivity as the complex reads it (checked: \throws Invalid_input as the
  /// constructor), to be shared by the complexes of several fields on the same mesh.
  template <class NamedParameters = parameters::Default_named_parameters>
  static std::shared_ptr<const internal::Mesh_connectivity> make_connectivity(const TriangleMesh& tm,
                                                                          const NamedParameters& np = parameters::default_values())
  {
    const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
    const auto fim = CGAL::get_initialized_face_index_map(tm, np);
    internal::check_mesh_connectivity(tm, vim, fim);
    auto M = std::make_shared<internal::Mesh_connectivity>();
    M->rings = internal::make_vertex_rings(tm, vim);
    M->complex = internal::make_triangle_complex(tm, vim, internal::edge_index_map_of(tm, np), fim);
    M->euler_characteristic = static_cast<long>(num_vertices(tm)) - static_cast<long>(num_edges(tm)) +
                              static_cast<long>(num_faces(tm));
    return M;
  }

  /// The same on a connectivity made by `make_connectivity(tm, np)` (the selection builds the
  /// complexes of its eight candidates on one: its checks and arrays were a quarter of each).
  template <class NamedParameters = parameters::Default_named_parameters>
  Morse_smale_complex(std::shared_ptr<const internal::Mesh_connectivity> mesh, const TriangleMesh& tm,
                      const Eigen::VectorXd& f, const NamedParameters& = parameters::default_values())
    : f_(f), mesh_(std::move(mesh))
  {
    if(!mesh_ || mesh_->rings.size() != num_vertices(tm))
      internal::throw_invalid_input("the connectivity given is not that of the mesh");
    if(static_cast<std::size_t>(f.size()) != num_vertices(tm))
      internal::throw_invalid_input("the field has " + std::to_string(f.size()) + " values for " +
                                    std::to_string(num_vertices(tm)) + " vertices");
    for(Eigen::Index i = 0; i < f.size(); ++i)
      if(!std::isfinite(f[i]))
        internal::throw_invalid_input("the field is not finite at vertex " + std::to_string(i));
    euler_characteristic_ = mesh_->euler_characteristic;
    internal::Stopwatch clock;
    classify();
    timings_.classification = clock.lap();
    std::vector<std::size_t> by_order(static_cast<std::size_t>(f.size()));
    std::iota(by_order.begin(), by_order.end(), std::size_t(0));
    std::sort(by_order.begin(), by_order.end(), Vertex_order(f_));
    rank_.resize(by_order.size());
    for(std::size_t r = 0; r < by_order.size(); ++r) rank_[by_order[r]] = r;
    gradient_ = internal::process_lower_stars(mesh_->complex, rank_);
    timings_.gradient = clock.lap();
    rebuild(clock);
    check_in_debug("construction");
  }

  /// The field, the order and the rings the complex was built on.
  const Eigen::VectorXd& field() const { return f_; }
  Vertex_order order() const { return Vertex_order(f_); }
  const internal::Vertex_umbrellas& rings() const { return mesh_->rings; }

  const std::vector<Critical_point>& critical_points() const { return critical_points_; }
  Critical_point_type type(std::size_t v) const { return type_[v]; }

  /// Numbers of maxima, minima and saddles (saddles with multiplicity), interior and border.
  std::size_t number_of_maxima(bool border = false) const { return count(Critical_point_type::maximum, border); }
  std::size_t number_of_minima(bool border = false) const { return count(Critical_point_type::minimum, border); }
  std::size_t number_of_saddles(bool border = false) const { return count(Critical_point_type::saddle, border); }

  /// The nodes of the complex: critical vertices (minima), edges (saddles), faces (maxima).
  const std::vector<std::size_t>& minima() const { return minima_; }
  const std::vector<std::size_t>& saddles() const { return saddles_; }
  const std::vector<std::size_t>& maxima() const { return maxima_; }
  const std::vector<Separatrix>& separatrices() const { return separatrices_; }
  const internal::Triangle_complex& triangle_complex() const { return mesh_->complex; }
  /// The connectivity it was built on (shared).
  const std::shared_ptr<const internal::Mesh_connectivity>& connectivity() const { return mesh_; }
  const internal::Discrete_gradient& gradient() const { return gradient_; }

  /// The minimum whose ascending manifold holds vertex v; the maximum (a face) whose
  /// descending manifold holds face f.
  std::size_t minimum_basin(std::size_t v) const { ensure_basins(); return vertex_basin_[v]; }
  std::size_t maximum_basin(std::size_t f) const { ensure_basins(); return face_basin_[f]; }

  /// Cells of the complex as face sets: every face is in exactly one cell; a cell thinner than
  /// a face may hold none (it still has its extrema and saddles).
  std::size_t number_of_cells() const { ensure_cells(); return cell_faces_.size(); }
  std::size_t cell(std::size_t f) const { ensure_cells(); return face_cell_[f]; }
  const std::vector<std::size_t>& cell_faces(std::size_t c) const { ensure_cells(); return cell_faces_[c]; }
  /// The cell of flag 6t + 2k + j of the barycentric subdivision: face t, its edge k (from
  /// vertex k−1 to vertex k), vertex k (j = 0) or k−1 (j = 1). Cells are exact on flags.
  std::size_t flag_cell(std::size_t fl) const { ensure_cells(); return flag_cell_[fl]; }
  /// The maximum (face) and minimum (vertex) of cell c.
  std::size_t cell_maximum(std::size_t c) const { ensure_cells(); return cell_maximum_[c]; }
  std::size_t cell_minimum(std::size_t c) const { ensure_cells(); return cell_minimum_[c]; }
  /// The saddles (edges) on the border of cell c: two, or one met twice.
  const std::vector<std::size_t>& cell_saddles(std::size_t c) const { ensure_cells(); return cell_saddles_[c]; }

  /// The quasi-dual complex (Dong et al. 2006; Huang et al. 2008 §3.4, §4): nodes = extrema,
  /// one quad per saddle, one edge per cell (the max–min diagonal). Quad k belongs to saddle
  /// `saddles()[k]`; its corners, in cyclic order, are a maximum face, a minimum vertex, a
  /// maximum face, a minimum vertex (a corner repeats when a saddle meets an extremum twice).
  std::size_t number_of_quasi_dual_quads() const { ensure_quasi_dual(); return quasi_dual_corners_.size(); }
  const std::array<std::size_t, 4>& quasi_dual_corners(std::size_t k) const { ensure_quasi_dual(); return quasi_dual_corners_[k]; }
  /// The quasi-dual quad holding face f: each cell is split between its two saddles by graph
  /// distance, so the diagonals are the borders of these face sets (mesh edge paths). Each quad
  /// is one connected face set; a quad thinner than a face (a saddle–extremum pair of very low
  /// persistence, which cancellation removes) holds none.
  std::size_t quasi_dual_quad(std::size_t f) const { ensure_quasi_dual(); return face_quad_[f]; }
  const std::vector<std::size_t>& quasi_dual_faces(std::size_t k) const { ensure_quasi_dual(); return quad_faces_[k]; }

  /// Seconds per phase: of the construction, then of the last simplify() or anti_cancel()
  /// (cancellation and the rebuilt separatrices). Basins, cells and the quasi-dual complex are
  /// built on first use (their accessors, check_invariants()): `cells` and `quasi_dual` time
  /// that build. The lazy build makes the accessors unsafe to call concurrently before it.
  const Morse_smale_timings& timings() const { return timings_; }

  /// V − E + F of the mesh.
  long euler_characteristic() const { return euler_characteristic_; }

  /// Checks the invariants of the complex (ALGORITHMS.md §4.10); returns an empty string when
  /// all hold, else a description of the first violation: the PL Morse sum (border points one
  /// half) and the critical cells' sum equal χ; the pairing is consistent; each saddle has two
  /// descending and one ascending separatrix per face; no ascending separatrix crosses a
  /// descending one; each face is in one cell, each cell a quad, 2·(interior saddles) + (border
  /// saddles) cells; quasi-dual corners alternate, V' − E' + F' = χ, each quad connected.
  std::string check_invariants() const
  {
    ensure_quasi_dual();
    const long twice_sum =
      2 * (static_cast<long>(number_of_maxima()) - static_cast<long>(number_of_saddles()) + static_cast<long>(number_of_minima())) +
      (static_cast<long>(number_of_maxima(true)) - static_cast<long>(number_of_saddles(true)) + static_cast<long>(number_of_minima(true)));
    if(twice_sum != 2 * euler_characteristic_)
      return "Morse sum " + std::to_string(twice_sum) + "/2 differs from the Euler characteristic " +
             std::to_string(euler_characteristic_);
    // the gradient's critical cells: #min − #saddle + #max = χ
    const long gradient_sum = static_cast<long>(minima_.size()) - static_cast<long>(saddles_.size()) +
                              static_cast<long>(maxima_.size());
    if(gradient_sum != euler_characteristic_)
      return "critical cells give " + std::to_string(gradient_sum) + ", not the Euler characteristic " +
             std::to_string(euler_characteristic_);
    // every cell paired at most once, and pairs are mutual
    const internal::Discrete_gradient& G = gradient_;
    for(std::size_t v = 0; v < G.vertex_edge.size(); ++v)
      if(G.vertex_edge[v] != internal::no_cell && G.edge_vertex[G.vertex_edge[v]] != v)
        return "vertex " + std::to_string(v) + " is paired with an edge that is not paired back";
    for(std::size_t e = 0; e < G.edge_face.size(); ++e)
    {
      if(G.edge_face[e] != internal::no_cell && G.edge_vertex[e] != internal::no_cell)
        return "edge " + std::to_string(e) + " is paired twice";
      if(G.edge_face[e] != internal::no_cell && G.face_edge[G.edge_face[e]] != e)
        return "edge " + std::to_string(e) + " is paired with a face that is not paired back";
    }
    // separatrices: two descending per saddle; ascending and descending never share an edge
    std::vector<unsigned char> descending_edge(mesh_->complex.number_of_edges(), 0);
    std::size_t descending = 0;
    for(const Separatrix& s : separatrices_)
    {
      if(s.ascending) continue;
      ++descending;
      for(std::size_t k = 0; k + 1 < s.cells.size(); ++k)
        descending_edge[G.vertex_edge[s.cells[k]]] = 1;
      if(s.extremum == internal::no_cell || !G.is_critical_vertex(s.extremum))
        return "a descending separatrix of saddle edge " + std::to_string(s.saddle) + " does not end at a minimum";
    }
    if(descending != 2 * saddles_.size())
      return std::to_string(descending) + " descending separatrices for " + std::to_string(saddles_.size()) + " saddles";
    std::size_t ascending = 0, saddle_faces = 0;
    for(const Separatrix& s : separatrices_) ascending += s.ascending;
    for(std::size_t e : saddles_) saddle_faces += (mesh_->complex.edge_faces[e][1] == internal::no_cell) ? 1 : 2;
    if(ascending != saddle_faces)
      return std::to_string(ascending) + " ascending separatrices where the saddles have " + std::to_string(saddle_faces) + " faces";
    for(const Separatrix& s : separatrices_)
    {
      if(!s.ascending) continue;
      for(std::size_t k = 0; k + 1 < s.cells.size(); ++k)
        if(descending_edge[G.face_edge[s.cells[k]]])
          return "an ascending separatrix of saddle edge " + std::to_string(s.saddle) + " crosses a descending one";
    }
    // cells: each face in exactly one; each cell a quad (one maximum, one minimum, two saddles,
    // sides along the border included); without saddles the one cell has none
    for(std::size_t c = 0; c < cell_faces_.size(); ++c)
    {
      for(std::size_t fc : cell_faces_[c])
        if(face_cell_[fc] != c) return "face " + std::to_string(fc) + " is listed in two cells";
      if(!cell_is_quad_[c] && !saddles_.empty())
        return "cell " + std::to_string(c) + " is not a quad (" + std::to_string(cell_saddles_[c].size()) +
               " saddles, or several extrema of a kind)";
    }
    // counts on the doubled surface D (χ(D) = 2χ): interior critical cells count twice there,
    // border minima and border saddles once; no maximum lies on the border
    long min_border = 0, saddle_border = 0;
    for(std::size_t v : minima_) min_border += is_border_vertex(v);
    for(std::size_t e : saddles_) saddle_border += (mesh_->complex.edge_faces[e][1] == internal::no_cell);
    const long min_in = static_cast<long>(minima_.size()) - min_border;
    const long saddle_in = static_cast<long>(saddles_.size()) - saddle_border;
    const long max_in = static_cast<long>(maxima_.size());
    if(!saddles_.empty() && static_cast<long>(cell_faces_.size()) != 2 * saddle_in + saddle_border)
      return std::to_string(cell_faces_.size()) + " cells for " + std::to_string(saddle_in) + " interior and " +
             std::to_string(saddle_border) + " border saddles";
    // quasi-dual: corners alternate maximum / minimum (a border saddle's quad is the half of a
    // mirrored one: its second maximum is missing); V' − E' + F' = χ, on D
    for(std::size_t k = 0; k < quasi_dual_corners_.size(); ++k)
    {
      const auto& q = quasi_dual_corners_[k];
      const bool border = mesh_->complex.edge_faces[saddles_[k]][1] == internal::no_cell;
      if(!(gradient_.is_critical_face(q[0]) && gradient_.is_critical_vertex(q[1]) && gradient_.is_critical_vertex(q[3]) &&
           (border ? q[2] == internal::no_cell : gradient_.is_critical_face(q[2]))))
        return "quasi-dual quad " + std::to_string(k) + " does not alternate maxima and minima";
    }
    // every quasi-dual quad one connected set of faces (or none, when thinner than a face)
    std::vector<unsigned char> seen(mesh_->complex.number_of_faces(), 0);
    for(std::size_t k = 0; k < quad_faces_.size(); ++k)
    {
      if(quad_faces_[k].empty()) continue;   // a quad thinner than a face (a pair of low persistence)
      std::vector<std::size_t> stack{quad_faces_[k].front()};
      seen[stack.back()] = 1;
      std::size_t reached = 0;
      while(!stack.empty())
      {
        const std::size_t t = stack.back();
        stack.pop_back();
        ++reached;
        for(std::size_t e : mesh_->complex.face_edges[t])
        {
          const std::size_t u = mesh_->complex.other_face(e, t);
          if(u != internal::no_cell && !seen[u] && face_quad_[u] == k) { seen[u] = 1; stack.push_back(u); }
        }
      }
      if(reached != quad_faces_[k].size()) return "quasi-dual quad " + std::to_string(k) + " is not connected";
    }
    if(!saddles_.empty() && 2 * (min_in + max_in) + min_border - 2 * static_cast<long>(cell_faces_.size()) +
                                2 * saddle_in + saddle_border != 2 * euler_characteristic_)
      return "the quasi-dual complex does not have the Euler characteristic of the mesh";
    return std::string();
  }

private:
  // Sign changes of "above the centre" around the link (a cycle inside, a path on the border).
  void classify()
  {
    const std::size_t n = mesh_->rings.size();
    const Vertex_order before(f_);
    type_.assign(n, Critical_point_type::regular);
    for(std::size_t i = 0; i < n; ++i)
    {
      const std::size_t b = mesh_->rings.begin(i), e = mesh_->rings.end(i);
      int changes = 0;
      bool first_above = before(i, mesh_->rings.neighbor[b]);
      bool above = first_above;
      for(std::size_t s = b + 1; s < e; ++s)
      {
        const bool a = before(i, mesh_->rings.neighbor[s]);
        if(a != above) ++changes;
        above = a;
      }
      const bool border = mesh_->rings.is_border(i);
      if(!border && above != first_above) ++changes;     // close the cycle
      Critical_point_type t = Critical_point_type::regular;
      int multiplicity = 1;
      if(changes == 0)
        t = first_above ? Critical_point_type::minimum : Critical_point_type::maximum;
      else if(!border && changes >= 4)
      {
        t = Critical_point_type::saddle;
        multiplicity = changes / 2 - 1;
      }
      else if(border && changes >= 2)
      {
        t = Critical_point_type::saddle;   // the mirrored link has 2·changes sign changes
        multiplicity = changes - 1;
      }
      type_[i] = t;
      if(t != Critical_point_type::regular)
        critical_points_.push_back(Critical_point{i, t, multiplicity, border});
    }
  }

  // The descending gradient path from vertex v (to a minimum) and the ascending one from face
  // t (to a maximum face: no face is paired with a border edge, so it never leaves the mesh).
  Separatrix descending_path(std::size_t saddle, std::size_t v) const
  {
    Separatrix s{saddle, false, {v}, internal::no_cell};
    while(!gradient_.is_critical_vertex(s.cells.back()))
      s.cells.push_back(mesh_->complex.other_vertex(gradient_.vertex_edge[s.cells.back()], s.cells.back()));
    s.extremum = s.cells.back();
    return s;
  }

  Separatrix ascending_path(std::size_t saddle, std::size_t t) const
  {
    Separatrix s{saddle, true, {t}, internal::no_cell};
    while(true)
    {
      const std::size_t u = s.cells.back();
      if(gradient_.is_critical_face(u)) { s.extremum = u; break; }
      const std::size_t next = mesh_->complex.other_face(gradient_.face_edge[u], u);
      if(next == internal::no_cell) break;      // cannot happen (border edges pair with vertices); check_invariants() would say
      s.cells.push_back(next);
    }
    return s;
  }

  void trace_separatrices()
  {
    const internal::Discrete_gradient& G = gradient_;
    const internal::Triangle_complex& C = mesh_->complex;
    minima_.clear();
    saddles_.clear();
    maxima_.clear();
    separatrices_.clear();
    for(std::size_t v = 0; v < C.number_of_vertices(); ++v)
      if(G.is_critical_vertex(v)) minima_.push_back(v);
    for(std::size_t e = 0; e < C.number_of_edges(); ++e)
      if(G.is_critical_edge(e)) saddles_.push_back(e);
    for(std::size_t fc = 0; fc < C.number_of_faces(); ++fc)
      if(G.is_critical_face(fc)) maxima_.push_back(fc);
    for(std::size_t e : saddles_)
    {
      for(std::size_t v : C.edge_vertices[e]) separatrices_.push_back(descending_path(e, v));
      for(std::size_t fc : C.edge_faces[e])
        if(fc != internal::no_cell) separatrices_.push_back(ascending_path(e, fc));
    }
  }

  // Field values of the nodes: a cell takes the value of its highest vertex.
  double vertex_value(std::size_t v) const { return f_[static_cast<Eigen::Index>(v)]; }
  double saddle_value(std::size_t e) const
  { return (std::max)(vertex_value(mesh_->complex.edge_vertices[e][0]), vertex_value(mesh_->complex.edge_vertices[e][1])); }
  double maximum_value(std::size_t t) const
  {
    const auto& fv = mesh_->complex.face_vertices[t];
    return (std::max)({vertex_value(fv[0]), vertex_value(fv[1]), vertex_value(fv[2])});
  }

  // The legal cancellation of saddle e with an extremum of its `ascending` side of least
  // persistence: the extremum is joined to e by exactly one separatrix. False if none is legal.
  // whether extremum x (a minimum's vertex, or a maximum's face: any of its vertices) is marked in `keep`
  bool is_marked(bool ascending, std::size_t x, const std::vector<char>& keep) const
  {
    if(keep.empty()) return false;
    if(!ascending) return x < keep.size() && keep[x] != 0;
    for(std::size_t v : mesh_->complex.face_vertices[x])
      if(v < keep.size() && keep[v] != 0) return true;
    return false;
  }

  bool cancellation_candidate(std::size_t e, bool ascending, double& persistence, Separatrix& path) const
  {
    // On a border the cancellation must be one of the doubled surface: a border saddle has a
    // mirror pair of ascending separatrices (no ascending cancellation), and an interior saddle
    // cannot take a border minimum (its mirror image reaches the same one).
    const bool border_saddle = mesh_->complex.edge_faces[e][1] == internal::no_cell;
    if(ascending && border_saddle) return false;
    std::vector<Separatrix> paths;
    if(ascending)
    {
      for(std::size_t fc : mesh_->complex.edge_faces[e])
        if(fc != internal::no_cell) paths.push_back(ascending_path(e, fc));
    }
    else
      for(std::size_t v : mesh_->complex.edge_vertices[e]) paths.push_back(descending_path(e, v));
    bool found = false;
    for(std::size_t k = 0; k < paths.size(); ++k)
    {
      const Separatrix& sp = paths[k];
      if(sp.extremum == internal::no_cell) continue;
      std::size_t joining = 0;
      for(const Separatrix& other : paths) joining += (other.extremum == sp.extremum);
      if(joining != 1) continue;   // joined twice: cancelling would make a loop
      if(!ascending && !border_saddle && is_border_vertex(sp.extremum)) continue;
      const double p = ascending ? maximum_value(sp.extremum) - saddle_value(e) : saddle_value(e) - vertex_value(sp.extremum);
      if(!found || p < persistence || (p == persistence && sp.extremum < path.extremum))
      {
        persistence = p;
        path = sp;
        found = true;
      }
    }
    return found;
  }

  // Cancels by reversing the unique gradient path between the saddle and the extremum.
  void reverse_path(const Separatrix& sp)
  {
    internal::Discrete_gradient& G = gradient_;
    const internal::Triangle_complex& C = mesh_->complex;
    if(sp.ascending)
    {
      // σ, t0, e(t0), t1, e(t1), ..., t_k = maximum  →  (σ, t0), (e(t0), t1), ..., (e(t_{k-1}), t_k)
      std::size_t edge_to_pair = sp.saddle;
      for(std::size_t t : sp.cells)
      {
        const std::size_t next_edge = G.face_edge[t];   // no_cell at the maximum
        G.face_edge[t] = edge_to_pair;
        G.edge_face[edge_to_pair] = t;
        edge_to_pair = next_edge;
      }
    }
    else
    {
      // σ, v0, e(v0), v1, ..., v_k = minimum  →  (v0, σ), (v1, e(v0)), ..., (v_k, e(v_{k-1}))
      std::size_t edge_to_pair = sp.saddle;
      for(std::size_t v : sp.cells)
      {
        const std::size_t next_edge = G.vertex_edge[v];
        G.vertex_edge[v] = edge_to_pair;
        G.edge_vertex[edge_to_pair] = v;
        edge_to_pair = next_edge;
      }
    }
    (void)C;
  }

public:
  /// Persistence simplification: legal saddle–extremum cancellations in increasing order of
  /// persistence |f(saddle) − f(extremum)|, while the persistence is below
  /// `persistence_threshold` × (max f − min f) and there are more than `target_saddles`
  /// saddles. Only cancellations of the mirrored double are made on a border, and none of an
  /// extremum marked in `keep` (indexed by vertex; a maximum by any vertex of its face).
  /// Separatrices are rebuilt (cells on next use); returns the cancelled persistences, in the
  /// (non-decreasing) order of cancellation.
  std::vector<double> simplify(double persistence_threshold, std::size_t target_saddles = 0, const std::vector<char>& keep = {})
  {
    if(!(persistence_threshold >= 0) || !std::isfinite(persistence_threshold))
      internal::throw_invalid_input("the persistence threshold must be finite and non-negative");
    const double range = f_.size() ? f_.maxCoeff() - f_.minCoeff() : 0.;
    const double limit = persistence_threshold * range;
    // a lazy queue: a saddle's entry is a lower bound of its current persistence (cancelling a
    // pair only moves the other saddles' extrema further away), so stale entries are re-pushed
    typedef std::tuple<double, std::size_t, bool> Entry;   // persistence, saddle, ascending
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for(std::size_t e : saddles_)
      for(bool asc : {true, false})
      {
        double p;
        Separatrix sp;
        if(cancellation_candidate(e, asc, p, sp)) queue.emplace(p, e, asc);
      }
    internal::Stopwatch clock;
    std::vector<double> cancelled;
    std::size_t saddles = saddles_.size();
    while(!queue.empty() && saddles > target_saddles)
    {
      const auto [p0, e, asc] = queue.top();
      queue.pop();
      if(p0 > limit) break;
      if(!gradient_.is_critical_edge(e)) continue;        // already cancelled
      double p;
      Separatrix sp;
      if(!cancellation_candidate(e, asc, p, sp)) continue;
      if(p > p0) { queue.emplace(p, e, asc); continue; }  // stale: its extremum moved away
      if(is_marked(asc, sp.extremum, keep)) continue;
      reverse_path(sp);
      cancelled.push_back(p);
      --saddles;
#ifdef CGAL_SQ_CHECK_EVERY_STEP
      internal::Stopwatch step;
      rebuild(step);
      check_in_debug("a cancellation");
#endif
    }
    timings_.cancellation = clock.lap();
    rebuild(clock);
    check_in_debug("simplification");
    return cancelled;
  }

  /// Removes extrema met by fewer than `min_valence` separatrices (an extremum with one or two
  /// arcs is a corner of valence one or two in the quasi-dual layout: a quad folded onto itself
  /// or a flat corner), whatever their persistence: each is cancelled with the saddle of its
  /// arcs of lowest persistence whose cancellation is legal (interior only). Repeated until none
  /// is left that can be cancelled; returns the number of cancellations. Extrema on the border
  /// (border minima, maxima of border saddles) are kept: a corner of valence one or two is right
  /// there. So are extrema of valence two on a vertex marked in `keep` (indexed by vertex; a
  /// maximum by any vertex of its face): on a thin tube every extremum meets two saddles, and
  /// cancelling them all leaves the tube inside one patch, which the grid then cuts off.
  std::size_t remove_low_valence_extrema(std::size_t min_valence = 3, const std::vector<char>& keep = {})
  {
    internal::Stopwatch clock;
    std::size_t removed = 0;
    for(std::size_t round = 0; round < 4 * saddles_.size() + 4; ++round)
    {
      std::map<std::pair<bool, std::size_t>, std::vector<std::size_t>> arcs_at;   // (ascending, extremum) → saddles
      for(const Separatrix& sp : separatrices_)
        if(sp.extremum != internal::no_cell) arcs_at[{sp.ascending, sp.extremum}].push_back(sp.saddle);
      std::size_t round_removed = 0;
      std::set<std::size_t> touched, border_maxima;   // maxima of border saddles go onto the border
      for(const Separatrix& sp : separatrices_)
        if(sp.ascending && mesh_->complex.edge_faces[sp.saddle][1] == internal::no_cell) border_maxima.insert(sp.extremum);
      for(const auto& [key, arc_saddles] : arcs_at)
      {
        const auto [ascending, x] = key;
        if(arc_saddles.size() >= min_valence || touched.count(x + (ascending ? mesh_->complex.number_of_vertices() : 0))) continue;
        if(!ascending && is_border_vertex(x)) continue;
        if(ascending && border_maxima.count(x)) continue;
        if(arc_saddles.size() == 2 && is_marked(ascending, x, keep)) continue;
        bool found = false;
        double best = 0;
        Separatrix best_path;
        for(std::size_t e : arc_saddles)
        {
          if(!gradient_.is_critical_edge(e) || touched.count(mesh_->complex.number_of_vertices() + mesh_->complex.number_of_faces() + e)) continue;
          if(mesh_->complex.edge_faces[e][1] == internal::no_cell) continue;
          std::vector<Separatrix> paths;
          if(ascending) for(std::size_t fc : mesh_->complex.edge_faces[e]) paths.push_back(ascending_path(e, fc));
          else for(std::size_t v : mesh_->complex.edge_vertices[e]) paths.push_back(descending_path(e, v));
          std::size_t joining = 0;
          for(const Separatrix& sp : paths) joining += sp.extremum == x;
          if(joining != 1) continue;   // both arcs of the saddle end at x: cancelling makes a loop
          for(const Separatrix& sp : paths)
          {
            if(sp.extremum != x) continue;
            const double p = ascending ? maximum_value(x) - saddle_value(e) : saddle_value(e) - vertex_value(x);
            if(!found || p < best) { found = true; best = p; best_path = sp; }
          }
        }
        if(!found) continue;
        touched.insert(x + (ascending ? mesh_->complex.number_of_vertices() : 0));
        touched.insert(mesh_->complex.number_of_vertices() + mesh_->complex.number_of_faces() + best_path.saddle);
        reverse_path(best_path);
        ++round_removed;
      }
      if(round_removed == 0) break;
      removed += round_removed;
      timings_.cancellation += clock.lap();
      rebuild(clock);
    }
    check_in_debug("removal of low-valence extrema");
    return removed;
  }

  /// On a mesh with border: removes the border nodes of the quasi-dual layout that one quad meets
  /// (a border minimum reached by one interior saddle, the maximum of a border saddle reached by
  /// one interior saddle) where the border makes no corner (`corner`, indexed by vertex, unset at
  /// the minimum's vertex and at both ends of the border saddle): such a node is a quad corner of
  /// 180° or more, a quad that no relaxation opens. The border minimum is cancelled with one of
  /// its border saddles, the border saddle with one of its minima (each the legal cancellation of
  /// least persistence, never a minimum on a corner), which leaves the maximum inside, to be
  /// removed with remove_low_valence_extrema if it has fewer than three arcs. Repeated until none
  /// is left that can be cancelled; returns the number of cancellations.
  ///
  /// With `points` (indexed by vertex), a cancellation is also refused when the border side it
  /// makes of three (the border saddle's two paths and the minimum's other border path) strays
  /// from its chord by more than `max_bend` times the chord's length (0.1: an arc of about 45°):
  /// a hole's border left with a few nodes is cut across by the quads.
  std::size_t remove_flat_border_nodes(const std::vector<char>& corner,
                                       const std::vector<std::array<double, 3>>& points = {}, double max_bend = 0.1)
  {
    auto is_corner = [&](std::size_t v) { return v < corner.size() && corner[v] != 0; };
    internal::Stopwatch clock;
    std::size_t removed = 0;
    for(std::size_t round = 0; round < saddles_.size() + 1; ++round)
    {
      std::map<std::size_t, std::size_t> interior_arcs_min, interior_arcs_max;
      std::map<std::size_t, std::vector<std::size_t>> border_saddles_of_min;
      std::vector<std::pair<std::size_t, std::size_t>> border_saddle_max;   // (border saddle, its maximum)
      for(const Separatrix& sp : separatrices_)
      {
        if(sp.extremum == internal::no_cell) continue;
        const bool border = mesh_->complex.edge_faces[sp.saddle][1] == internal::no_cell;
        if(!sp.ascending && border) border_saddles_of_min[sp.extremum].push_back(sp.saddle);
        else if(!sp.ascending) ++interior_arcs_min[sp.extremum];
        else if(border) border_saddle_max.push_back({sp.saddle, sp.extremum});
        else ++interior_arcs_max[sp.extremum];
      }
      std::set<std::size_t> touched_saddles, touched_minima;
      // the cancellation of border saddle e with minimum x, if legal: its persistence
      auto persistence_with = [&](std::size_t e, std::size_t x, double& p, Separatrix& path) {
        if(!gradient_.is_critical_edge(e) || touched_saddles.count(e)) return false;
        for(std::size_t v : mesh_->complex.edge_vertices[e])
          if(is_corner(v)) return false;   // its maximum may be the corner's node
        std::vector<Separatrix> paths;
        for(std::size_t v : mesh_->complex.edge_vertices[e]) paths.push_back(descending_path(e, v));
        std::size_t joining = 0;
        for(const Separatrix& sp : paths) joining += sp.extremum == x;
        if(joining != 1) return false;
        for(const Separatrix& sp : paths)
          if(sp.extremum == x) path = sp;
        p = saddle_value(e) - vertex_value(x);
        if(points.empty()) return true;
        // the side made of three: e's two paths and x's other border path, from the other end of
        // e to the other saddle of x
        std::vector<std::size_t> side;
        std::size_t from = internal::no_cell, to = internal::no_cell;
        for(const Separatrix& sp : paths)
        {
          side.insert(side.end(), sp.cells.begin(), sp.cells.end());
          if(sp.extremum != x) from = sp.extremum;
        }
        for(std::size_t other : border_saddles_of_min[x])
          if(other != e)
            for(std::size_t v : mesh_->complex.edge_vertices[other])
            {
              const Separatrix sp = descending_path(other, v);
              if(sp.extremum != x || sp.cells.empty()) continue;
              side.insert(side.end(), sp.cells.begin(), sp.cells.end());
              to = sp.cells.front();
            }
        if(from == internal::no_cell || to == internal::no_cell) return true;
        const auto& A = points[from];
        const auto& B = points[to];
        const std::array<double, 3> AB{B[0] - A[0], B[1] - A[1], B[2] - A[2]};
        const double ab2 = AB[0] * AB[0] + AB[1] * AB[1] + AB[2] * AB[2];
        double far2 = 0;
        for(std::size_t v : side)
        {
          const auto& X = points[v];
          const std::array<double, 3> AX{X[0] - A[0], X[1] - A[1], X[2] - A[2]};
          const double t = ab2 > 0 ? (std::min)(1., (std::max)(0., (AX[0] * AB[0] + AX[1] * AB[1] + AX[2] * AB[2]) / ab2)) : 0.;
          double d2 = 0;
          for(int k = 0; k < 3; ++k) d2 += (AX[k] - t * AB[k]) * (AX[k] - t * AB[k]);
          far2 = (std::max)(far2, d2);
        }
        return far2 <= max_bend * max_bend * ab2;
      };
      auto cancel = [&](const Separatrix& path) {
        touched_saddles.insert(path.saddle);
        for(std::size_t v : mesh_->complex.edge_vertices[path.saddle])
        {
          const Separatrix sp = descending_path(path.saddle, v);
          if(sp.extremum != internal::no_cell) touched_minima.insert(sp.extremum);
        }
        reverse_path(path);
      };
      std::size_t round_removed = 0;
      for(const auto& [x, border_saddles] : border_saddles_of_min)
      {
        if(interior_arcs_min[x] != 1 || is_corner(x) || touched_minima.count(x)) continue;
        bool found = false;
        double best = 0;
        Separatrix best_path;
        for(std::size_t e : border_saddles)
        {
          double p;
          Separatrix path;
          if(persistence_with(e, x, p, path) && (!found || p < best)) { found = true; best = p; best_path = path; }
        }
        if(!found) continue;
        cancel(best_path);
        ++round_removed;
      }
      for(const auto& [e, x] : border_saddle_max)
      {
        if(interior_arcs_max[x] != 1 || touched_saddles.count(e)) continue;
        bool found = false;
        double best = 0;
        Separatrix best_path;
        for(std::size_t v : mesh_->complex.edge_vertices[e])
        {
          const std::size_t m = descending_path(e, v).extremum;
          double p;
          Separatrix path;
          if(m == internal::no_cell || is_corner(m) || touched_minima.count(m)) continue;
          if(persistence_with(e, m, p, path) && (!found || p < best)) { found = true; best = p; best_path = path; }
        }
        if(!found) continue;
        cancel(best_path);
        ++round_removed;
      }
      if(round_removed == 0) break;
      removed += round_removed;
      timings_.cancellation += clock.lap();
      rebuild(clock);
    }
    check_in_debug("removal of flat border nodes");
    return removed;
  }

  /// On a mesh with border: leaves every maximum reached by one border saddle at most, as the
  /// quasi-dual atlas needs (it moves that maximum onto the border, onto the saddle). A maximum
  /// reached by several keeps the one of shortest ascending separatrix; the others are cancelled
  /// with a border minimum of theirs (a cancellation of the doubled surface). Where none can be
  /// (a small hole has one border minimum and one border saddle, whose two descending paths end
  /// at that minimum), the last face of one ascending separatrix before it meets another's becomes
  /// a maximum of its own, with a new saddle between it and the old one (an anti-cancellation):
  /// without it, a mesh with many small holes (CGAL's elephant-with-holes, 106 holes of six
  /// edges) had no valid layout at all. Repeated until none is left that can be separated;
  /// returns the number of cancellations and splits.
  std::size_t separate_border_saddles()
  {
    internal::Stopwatch clock;
    std::size_t removed = 0;
    for(std::size_t round = 0; round < saddles_.size() + 1; ++round)
    {
      std::map<std::size_t, std::vector<std::pair<std::size_t, std::size_t>>> at_max;   // max → (length, separatrix)
      for(std::size_t k = 0; k < separatrices_.size(); ++k)
      {
        const Separatrix& sp = separatrices_[k];
        if(sp.ascending && sp.extremum != internal::no_cell && mesh_->complex.edge_faces[sp.saddle][1] == internal::no_cell)
          at_max[sp.extremum].push_back({sp.cells.size(), k});
      }
      std::size_t round_removed = 0;
      for(auto& [x, list] : at_max)
      {
        if(list.size() < 2) continue;
        std::sort(list.begin(), list.end());
        bool done = false;
        for(std::size_t i = 1; i < list.size() && !done; ++i)
        {
          const std::size_t e = separatrices_[list[i].second].saddle;
          double p;
          Separatrix sp;
          if(!gradient_.is_critical_edge(e) || !cancellation_candidate(e, false, p, sp)) continue;
          reverse_path(sp);
          done = true;   // the paths of the others may have changed: one per maximum and round
        }
        // none cancels: on the longest path with a face of its own before it meets another's,
        // the last such face becomes the new maximum (the largest basin that separates them: the
        // atlas puts that maximum on an endpoint of the saddle whose faces all flow into it)
        for(std::size_t i = list.size(); i-- > 0 && !done;)
        {
          const Separatrix& sp = separatrices_[list[i].second];
          std::set<std::size_t> others{x};
          for(std::size_t j = 0; j < list.size(); ++j)
            if(j != i) others.insert(separatrices_[list[j].second].cells.begin(), separatrices_[list[j].second].cells.end());
          std::size_t k = 0;
          while(k < sp.cells.size() && !others.count(sp.cells[k])) ++k;
          if(k == 0) continue;
          const std::size_t t = sp.cells[k - 1], paired = gradient_.face_edge[t];
          if(paired == internal::no_cell) continue;
          gradient_.face_edge[t] = internal::no_cell;
          gradient_.edge_face[paired] = internal::no_cell;
          done = true;
        }
        round_removed += done;
      }
      if(round_removed == 0) break;
      removed += round_removed;
      timings_.cancellation += clock.lap();
      rebuild(clock);
    }
    check_in_debug("separation of border saddles");
    return removed;
  }

  /// Anti-cancellation (Huang et al. 2008 §4): every extremum met by more than `max_valence`
  /// cells is split in two, with a new saddle between them, where the separatrices arriving at
  /// it have merged about half and half: one gradient pair on that merged path is undone, so
  /// its cells become a new extremum and a new saddle. Repeated while it helps (a few rounds);
  /// returns the number of splits.
  std::size_t anti_cancel(std::size_t max_valence = 7)
  {
    if(max_valence < 3) internal::throw_invalid_input("anti_cancel needs a valence limit of at least 3");
    internal::Stopwatch clock;
    std::size_t splits = 0;
    for(int round = 0; round < 8; ++round)
    {
      ensure_cells();
      std::vector<std::size_t> max_valence_of(mesh_->complex.number_of_faces(), 0), min_valence_of(mesh_->complex.number_of_vertices(), 0);
      for(std::size_t c = 0; c < cell_faces_.size(); ++c)
      {
        ++max_valence_of[cell_maximum_[c]];
        ++min_valence_of[cell_minimum_[c]];
      }
      std::size_t round_splits = 0;
      for(bool maxima : {true, false})
      {
        const std::vector<std::size_t>& extrema = maxima ? maxima_ : minima_;
        for(std::size_t x : extrema)
        {
          const std::size_t valence = maxima ? max_valence_of[x] : min_valence_of[x];
          if(valence <= max_valence) continue;
          // how many separatrices into x pass through each cell of their paths
          std::map<std::size_t, std::size_t> through;
          for(const Separatrix& sp : separatrices_)
            if(sp.ascending == maxima && sp.extremum == x)
              for(std::size_t k = 0; k + 1 < sp.cells.size(); ++k) ++through[sp.cells[k]];
          std::size_t best = internal::no_cell, best_gap = 0;
          for(const auto& [cell, count] : through)
          {
            if(count < 2 || count + 2 > valence) continue;
            const std::size_t gap = count * 2 > valence ? count * 2 - valence : valence - count * 2;
            if(best == internal::no_cell || gap < best_gap) { best = cell; best_gap = gap; }
          }
          if(best == internal::no_cell) continue;
          internal::Discrete_gradient& G = gradient_;
          if(maxima)
          {
            const std::size_t e = G.face_edge[best];
            G.face_edge[best] = internal::no_cell;
            G.edge_face[e] = internal::no_cell;
          }
          else
          {
            const std::size_t e = G.vertex_edge[best];
            G.vertex_edge[best] = internal::no_cell;
            G.edge_vertex[e] = internal::no_cell;
          }
          ++round_splits;
        }
      }
      if(round_splits == 0) break;
      splits += round_splits;
      timings_.cancellation += clock.lap();
      rebuild(clock);
    }
    check_in_debug("anti-cancellation");
    return splits;
  }

private:
  // Flags of the barycentric subdivision: flag 6t + 2k + j is (vertex, edge e_k, face t) with
  // e_k = (v_{k-1}, v_k) and the vertex v_k (j = 0) or v_{k-1} (j = 1).
  std::size_t flag_vertex(std::size_t fl) const
  {
    const std::size_t t = fl / 6, k = (fl % 6) / 2;
    return mesh_->complex.face_vertices[t][(fl % 2 == 0) ? k : (k + 2) % 3];
  }
  std::size_t flag_edge(std::size_t fl) const { return mesh_->complex.face_edges[fl / 6][(fl % 6) / 2]; }
  std::size_t flag_of(std::size_t t, std::size_t e, std::size_t v) const
  {
    for(std::size_t k = 0; k < 3; ++k)
      if(mesh_->complex.face_edges[t][k] == e) return 6 * t + 2 * k + (mesh_->complex.face_vertices[t][k] == v ? 0 : 1);
    return internal::no_cell;
  }
  // The three flags sharing a side with flag fl: across (mid e, centre t), across (v, centre t),
  // across the half (v, mid e) of edge e into the other face (no_cell on the border).
  std::array<std::size_t, 3> flag_neighbors(std::size_t fl) const
  {
    const std::size_t t = fl / 6, k = (fl % 6) / 2;
    const std::size_t same_edge = fl ^ 1;
    // the flag of the same vertex on the other edge of t through it
    const std::size_t same_vertex = (fl % 2 == 0) ? 6 * t + 2 * ((k + 1) % 3) + 1 : 6 * t + 2 * ((k + 2) % 3);
    const std::size_t e = mesh_->complex.face_edges[t][k], u = mesh_->complex.other_face(e, t);
    return {same_edge, same_vertex, u == internal::no_cell ? internal::no_cell : flag_of(u, e, flag_vertex(fl))};
  }

  // Makes every face set {t : label[t] == l} connected: the smaller pieces of a label (thin
  // parts cut off by the majority rule) join the neighbouring main piece (largest piece of its
  // label) with which they share the most edges. Labels of no_cell are left alone.
  void make_face_sets_connected(std::vector<std::size_t>& label) const
  {
    const internal::Triangle_complex& C = mesh_->complex;
    const std::size_t none = internal::no_cell, n = C.number_of_faces();
    std::size_t labels = 0;
    for(std::size_t l : label) if(l != none) labels = (std::max)(labels, l + 1);
    std::vector<std::size_t> piece(n), piece_size, piece_label, stack, main_piece(labels);
    std::vector<std::pair<std::size_t, std::size_t>> contact;   // (label, shared edges) of one stray piece
    std::vector<unsigned char> visited(n, 0);
    for(int round = 0; round < 16; ++round)
    {
      std::fill(piece.begin(), piece.end(), none);
      piece_size.clear();
      piece_label.clear();
      for(std::size_t seed = 0; seed < n; ++seed)
      {
        if(piece[seed] != none || label[seed] == none) continue;
        const std::size_t id = piece_size.size();
        piece_size.push_back(0);
        piece_label.push_back(label[seed]);
        piece[seed] = id;
        stack.assign(1, seed);
        while(!stack.empty())
        {
          const std::size_t t = stack.back();
          stack.pop_back();
          ++piece_size[id];
          for(std::size_t e : C.face_edges[t])
          {
            const std::size_t u = C.other_face(e, t);
            if(u != none && piece[u] == none && label[u] == label[t]) { piece[u] = id; stack.push_back(u); }
          }
        }
      }
      std::fill(main_piece.begin(), main_piece.end(), none);   // each label's largest piece (the first on a tie)
      for(std::size_t id = 0; id < piece_size.size(); ++id)
      {
        std::size_t& m = main_piece[piece_label[id]];
        if(m == none || piece_size[id] > piece_size[m]) m = id;
      }
      // each stray piece joins the main piece it shares most edges with
      std::vector<std::size_t> new_label(piece_size.size(), none);
      std::vector<unsigned char> done(piece_size.size(), 0);
      bool changed = false;
      for(std::size_t seed = 0; seed < n; ++seed)
      {
        const std::size_t id = piece[seed];
        if(id == none || done[id] || main_piece[piece_label[id]] == id) continue;
        done[id] = 1;
        contact.clear();
        std::vector<std::size_t> faces{seed};
        visited[seed] = 1;
        for(std::size_t head = 0; head < faces.size(); ++head)
        {
          const std::size_t t = faces[head];
          for(std::size_t e : C.face_edges[t])
          {
            const std::size_t u = C.other_face(e, t);
            if(u == none || label[u] == none) continue;
            if(piece[u] == id)
            {
              if(!visited[u]) { visited[u] = 1; faces.push_back(u); }
              continue;
            }
            if(main_piece[label[u]] != piece[u]) continue;   // join a label's main piece only: no oscillation
            auto it = std::find_if(contact.begin(), contact.end(), [&](const auto& c) { return c.first == label[u]; });
            if(it == contact.end()) contact.emplace_back(label[u], 1);
            else ++it->second;
          }
        }
        for(std::size_t t : faces) visited[t] = 0;
        std::size_t best = none, best_count = 0;
        for(const auto& [l, count] : contact)
          if(count > best_count || (count == best_count && l < best)) { best = l; best_count = count; }
        new_label[id] = best;
        changed = changed || best != none;
      }
      if(!changed) break;
      for(std::size_t t = 0; t < n; ++t)
        if(piece[t] != none && new_label[piece[t]] != none) label[t] = new_label[piece[t]];
    }
  }

  // Basins by the gradient forests.
  void build_basins() const
  {
    const internal::Discrete_gradient& G = gradient_;
    const internal::Triangle_complex& C = mesh_->complex;
    const std::size_t none = internal::no_cell;
    vertex_basin_.assign(C.number_of_vertices(), none);
    std::vector<std::size_t> path;
    for(std::size_t v = 0; v < C.number_of_vertices(); ++v)
    {
      std::size_t w = v;
      path.clear();
      while(vertex_basin_[w] == none && !G.is_critical_vertex(w))
      {
        path.push_back(w);
        w = C.other_vertex(G.vertex_edge[w], w);
      }
      const std::size_t root = vertex_basin_[w] != none ? vertex_basin_[w] : w;
      vertex_basin_[w] = root;
      for(std::size_t x : path) vertex_basin_[x] = root;
    }
    face_basin_.assign(C.number_of_faces(), none);
    std::vector<unsigned char> known(C.number_of_faces(), 0);
    for(std::size_t fc = 0; fc < C.number_of_faces(); ++fc)
    {
      std::size_t t = fc, root = none;
      path.clear();
      while(true)
      {
        if(known[t]) { root = face_basin_[t]; break; }
        path.push_back(t);
        if(G.is_critical_face(t)) { root = t; break; }
        const std::size_t next = C.other_face(G.face_edge[t], t);
        if(next == none) break;                     // leaves through the border
        t = next;
      }
      for(std::size_t x : path) { face_basin_[x] = root; known[x] = 1; }
    }
  }

  // Cells = connected face sets of equal (maximum, minimum), on the basins.
  void build_cells() const
  {
    const internal::Discrete_gradient& G = gradient_;
    const internal::Triangle_complex& C = mesh_->complex;
    const std::size_t none = internal::no_cell;
    // Cells, exactly, on the barycentric subdivision: its triangles are the flags (v, e, t),
    // v ∈ e ⊂ t, six per face. There both kinds of separatrices are edge paths: a descending one
    // runs along the halves (v, mid e) of its mesh edges, an ascending one along the segments
    // (mid e, centre t) through the faces it crosses. Cells are the flag components they leave;
    // each face then goes to the cell that holds most of its six flags (the lowest on a tie),
    // so a cell thinner than a face may keep no face at all.
    std::vector<unsigned char> primal_wall(C.number_of_edges(), 0), dual_wall(C.number_of_edges(), 0);
    for(std::size_t e : saddles_) primal_wall[e] = dual_wall[e] = 1;
    for(const Separatrix& sep : separatrices_)
    {
      if(!sep.ascending)
        for(std::size_t k = 0; k + 1 < sep.cells.size(); ++k) primal_wall[G.vertex_edge[sep.cells[k]]] = 1;
      else
        for(std::size_t t : sep.cells)
          if(!G.is_critical_face(t)) dual_wall[G.face_edge[t]] = 1;
    }
    // flag 6t + 2k + j: face t, its edge e_k = (v_{k-1}, v_k), vertex v_k (j = 0) or v_{k-1} (j = 1)
    const std::size_t number_of_flags = 6 * C.number_of_faces();
    std::vector<std::size_t> root(number_of_flags);
    std::iota(root.begin(), root.end(), std::size_t(0));
    auto find = [&](std::size_t x) { while(root[x] != x) x = root[x] = root[root[x]]; return x; };
    auto unite = [&](std::size_t a, std::size_t b) {
      a = find(a); b = find(b);
      if(a != b) root[(std::max)(a, b)] = (std::min)(a, b);
    };
    for(std::size_t t = 0; t < C.number_of_faces(); ++t)
      for(std::size_t k = 0; k < 3; ++k)
      {
        const std::size_t base = 6 * t + 2 * k;
        const std::size_t e = C.face_edges[t][k];
        if(!dual_wall[e]) unite(base, base + 1);                      // across (mid e, centre t)
        // across (v_k, centre t): flag (v_k, e_k, t) and (v_k, e_{k+1}, t), always open
        unite(base, 6 * t + 2 * ((k + 1) % 3) + 1);
        // across the half (v, mid e) of the mesh edge e, into the other face
        const std::size_t u = C.other_face(e, t);
        if(u != none && u > t && !primal_wall[e])
          for(std::size_t j = 0; j < 2; ++j)
            unite(base + j, flag_of(u, e, flag_vertex(base + j)));
      }
    // number the cells by their lowest flag; give faces to the majority cell
    std::vector<std::size_t> cell_of_root(number_of_flags, none);
    flag_cell_.assign(number_of_flags, none);
    std::size_t cells = 0;
    for(std::size_t fl = 0; fl < number_of_flags; ++fl)
    {
      const std::size_t r = find(fl);
      if(cell_of_root[r] == none) cell_of_root[r] = cells++;
      flag_cell_[fl] = cell_of_root[r];
    }
    face_cell_.assign(C.number_of_faces(), none);
    for(std::size_t t = 0; t < C.number_of_faces(); ++t)
    {
      std::size_t best = none, best_count = 0;
      for(std::size_t a = 6 * t; a < 6 * t + 6; ++a)
      {
        std::size_t count = 0;
        for(std::size_t b = 6 * t; b < 6 * t + 6; ++b) count += flag_cell_[a] == flag_cell_[b];
        if(count > best_count || (count == best_count && flag_cell_[a] < best)) { best = flag_cell_[a]; best_count = count; }
      }
      face_cell_[t] = best;
    }
    make_face_sets_connected(face_cell_);
    cell_faces_.assign(cells, {});
    for(std::size_t t = 0; t < C.number_of_faces(); ++t) cell_faces_[face_cell_[t]].push_back(t);
    // each cell's maximum, minimum and saddles, read off its flags
    cell_maximum_.assign(cells, none);
    cell_minimum_.assign(cells, none);
    cell_saddles_.assign(cells, {});
    cell_is_quad_.assign(cells, 1);
    for(std::size_t fl = 0; fl < number_of_flags; ++fl)
    {
      const std::size_t c = flag_cell_[fl];
      const std::size_t mx = face_basin_[fl / 6], mn = vertex_basin_[flag_vertex(fl)];
      if(cell_maximum_[c] == none) cell_maximum_[c] = mx;
      if(cell_minimum_[c] == none) cell_minimum_[c] = mn;
      if(cell_maximum_[c] != mx || cell_minimum_[c] != mn) cell_is_quad_[c] = 0;
      const std::size_t e = flag_edge(fl);
      if(G.is_critical_edge(e) && std::find(cell_saddles_[c].begin(), cell_saddles_[c].end(), e) == cell_saddles_[c].end())
        cell_saddles_[c].push_back(e);
    }
    for(std::size_t c = 0; c < cells; ++c)
      if(cell_saddles_[c].empty() || cell_saddles_[c].size() > 2) cell_is_quad_[c] = 0;
  }

  // Quasi-dual quads from the four flags at each saddle edge's midpoint, and the face sets:
  // every cell split between its saddles by a multi-source breadth-first search over its faces.
  void build_quasi_dual() const
  {
    const internal::Triangle_complex& C = mesh_->complex;
    const std::size_t none = internal::no_cell;
    quasi_dual_corners_.clear();
    for(std::size_t k = 0; k < saddles_.size(); ++k)
    {
      const std::size_t e = saddles_[k];
      const std::size_t a = C.edge_vertices[e][0], b = C.edge_vertices[e][1];
      const std::size_t t0 = C.edge_faces[e][0], t1 = C.edge_faces[e][1];
      const std::size_t M0 = face_basin_[t0], M1 = t1 == none ? none : face_basin_[t1];
      quasi_dual_corners_.push_back({M0, vertex_basin_[a], M1, vertex_basin_[b]});
    }
    // Each cell is split between its saddles by a breadth-first search over its flags from the
    // four flags at every saddle's midpoint; the diagonals of the cells are the fronts where the
    // searches meet. A face goes to the quad that holds most of its six flags.
    const std::size_t number_of_flags = 6 * C.number_of_faces();
    std::vector<std::size_t> flag_quad(number_of_flags, none), queue;
    for(std::size_t k = 0; k < saddles_.size(); ++k)
    {
      const std::size_t e = saddles_[k];
      for(std::size_t t : C.edge_faces[e])
        if(t != none)
          for(std::size_t v : C.edge_vertices[e])
          {
            const std::size_t fl = flag_of(t, e, v);
            if(flag_quad[fl] == none) { flag_quad[fl] = k; queue.push_back(fl); }
          }
    }
    for(std::size_t head = 0; head < queue.size(); ++head)
    {
      const std::size_t fl = queue[head];
      for(std::size_t g : flag_neighbors(fl))
        if(g != none && flag_quad[g] == none && flag_cell_[g] == flag_cell_[fl])
        {
          flag_quad[g] = flag_quad[fl];
          queue.push_back(g);
        }
    }
    face_quad_.assign(C.number_of_faces(), none);
    for(std::size_t t = 0; t < C.number_of_faces(); ++t)
    {
      std::size_t best = none, best_count = 0;
      for(std::size_t a = 6 * t; a < 6 * t + 6; ++a)
      {
        if(flag_quad[a] == none) continue;
        std::size_t count = 0;
        for(std::size_t b = 6 * t; b < 6 * t + 6; ++b) count += flag_quad[a] == flag_quad[b];
        if(count > best_count || (count == best_count && flag_quad[a] < best)) { best = flag_quad[a]; best_count = count; }
      }
      face_quad_[t] = best;
    }
    make_face_sets_connected(face_quad_);
    quad_faces_.assign(saddles_.size(), {});
    for(std::size_t t = 0; t < C.number_of_faces(); ++t)
      if(face_quad_[t] != none) quad_faces_[face_quad_[t]].push_back(t);
  }

  // Everything that follows from the gradient: the separatrices now; the basins, cells and
  // quasi-dual complex on first use, each only when asked for (a construction followed by
  // simplify() builds them once; the quasi-dual atlas needs no quasi-dual face sets).
  void rebuild(internal::Stopwatch& clock)
  {
    trace_separatrices();
    timings_.separatrices = clock.lap();
    basins_ready_ = cells_ready_ = quasi_dual_ready_ = false;
    timings_.cells = timings_.quasi_dual = 0;
  }

  void ensure_basins() const
  {
    if(basins_ready_) return;
    internal::Stopwatch clock;
    build_basins();
    timings_.cells += clock.lap();
    basins_ready_ = true;
  }
  void ensure_cells() const
  {
    if(cells_ready_) return;
    ensure_basins();
    internal::Stopwatch clock;
    build_cells();
    timings_.cells += clock.lap();
    cells_ready_ = true;
  }
  void ensure_quasi_dual() const
  {
    if(quasi_dual_ready_) return;
    ensure_cells();
    internal::Stopwatch clock;
    build_quasi_dual();
    timings_.quasi_dual = clock.lap();
    quasi_dual_ready_ = true;
  }

  // Debug builds (or CGAL_SQ_CHECK_INVARIANTS) check every invariant after each operation.
  void check_in_debug(const char* after) const
  {
#if !defined(NDEBUG) || defined(CGAL_SQ_CHECK_INVARIANTS)
    const std::string violation = check_invariants();
    if(!violation.empty())
      throw Quadrangulation_failure(std::string("Spectral_quadrangulation: Morse-Smale invariant broken after ") +
                                    after + ": " + violation);
#else
    (void)after;
#endif
  }

  bool is_border_vertex(std::size_t v) const
  {
    for(std::size_t e : mesh_->complex.vertex_edges[v])
      if(mesh_->complex.edge_faces[e][1] == internal::no_cell) return true;
    return false;
  }

  std::size_t count(Critical_point_type t, bool border) const
  {
    std::size_t c = 0;
    for(const Critical_point& p : critical_points_)
      if(p.type == t && p.on_border == border) c += static_cast<std::size_t>(p.multiplicity);
    return c;
  }

  Eigen::VectorXd f_;
  std::vector<std::size_t> rank_;
  std::shared_ptr<const internal::Mesh_connectivity> mesh_;
  internal::Discrete_gradient gradient_;
  std::vector<std::size_t> minima_, saddles_, maxima_;
  std::vector<Separatrix> separatrices_;
  // built on first use (ensure_basins(), ensure_cells(), ensure_quasi_dual()), hence mutable
  mutable bool basins_ready_ = false, cells_ready_ = false, quasi_dual_ready_ = false;
  mutable std::vector<std::size_t> vertex_basin_, face_basin_, face_cell_, flag_cell_, cell_maximum_, cell_minimum_;
  mutable std::vector<std::vector<std::size_t>> cell_saddles_;
  mutable std::vector<std::array<std::size_t, 4>> quasi_dual_corners_;
  mutable Morse_smale_timings timings_;
  mutable std::vector<std::size_t> face_quad_;
  mutable std::vector<std::vector<std::size_t>> quad_faces_;
  mutable std::vector<unsigned char> cell_is_quad_;
  mutable std::vector<std::vector<std::size_t>> cell_faces_;
  std::vector<Critical_point_type> type_;
  std::vector<Critical_point> critical_points_;
  long euler_characteristic_ = 0;
};

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
