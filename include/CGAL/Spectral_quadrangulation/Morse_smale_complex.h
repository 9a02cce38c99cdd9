// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 4 (Huang et al. 2008 §3, §4; Dong et al. 2006): the piecewise-linear Morse–Smale
// complex of a scalar field given at the vertices of a triangle mesh. This header reads only
// the mesh connectivity and the field, so the stage is proven on analytic fields alone.
//
// Present state: the strict total order and the classification of critical points (interior
// and border, saddles with multiplicity), with the Euler-characteristic invariant. Separatrices,
// cells, cancellation and the quasi-dual complex build on it.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_MORSE_SMALE_COMPLEX_H
#define CGAL_SPECTRAL_QUADRANGULATION_MORSE_SMALE_COMPLEX_H

#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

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

/// The Morse–Smale complex of a field on a triangle mesh (the critical points, for now).
/// \tparam TriangleMesh a model of `FaceListGraph`, pure triangle and manifold
template <class TriangleMesh>
class Morse_smale_complex
{
public:
  /// Builds the complex of `f` (one value per vertex, indexed by the vertex index map of `np`).
  /// \throws Invalid_input if `f` has the wrong size or a non-finite value, or if the mesh is
  ///   empty, not pure triangle or non-manifold.
  template <class NamedParameters = parameters::Default_named_parameters>
  Morse_smale_complex(const TriangleMesh& tm, const Eigen::VectorXd& f,
                      const NamedParameters& np = parameters::default_values())
    : f_(f)
  {
    const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
    internal::check_mesh_connectivity(tm, vim, CGAL::get_initialized_face_index_map(tm, np));
    if(static_cast<std::size_t>(f.size()) != num_vertices(tm))
      internal::throw_invalid_input("the field has " + std::to_string(f.size()) + " values for " +
                                    std::to_string(num_vertices(tm)) + " vertices");
    for(Eigen::Index i = 0; i < f.size(); ++i)
      if(!std::isfinite(f[i]))
        internal::throw_invalid_input("the field is not finite at vertex " + std::to_string(i));
    rings_ = internal::make_vertex_rings(tm, vim);
    euler_characteristic_ = static_cast<long>(num_vertices(tm)) - static_cast<long>(num_edges(tm)) +
                            static_cast<long>(num_faces(tm));
    classify();
  }

  /// The field, the order and the rings the complex was built on.
  const Eigen::VectorXd& field() const { return f_; }
  Vertex_order order() const { return Vertex_order(f_); }
  const internal::Vertex_umbrellas& rings() const { return rings_; }

  const std::vector<Critical_point>& critical_points() const { return critical_points_; }
  Critical_point_type type(std::size_t v) const { return type_[v]; }

  /// Numbers of maxima, minima and saddles (saddles with multiplicity), interior and border.
  std::size_t number_of_maxima(bool border = false) const { return count(Critical_point_type::maximum, border); }
  std::size_t number_of_minima(bool border = false) const { return count(Critical_point_type::minimum, border); }
  std::size_t number_of_saddles(bool border = false) const { return count(Critical_point_type::saddle, border); }

  /// V − E + F of the mesh.
  long euler_characteristic() const { return euler_characteristic_; }

  /// Checks the invariants that hold at this stage; returns an empty string when all hold, else
  /// a description of the first violation. Invariant 1: the Morse sum, border critical points
  /// counting one half, equals the Euler characteristic.
  std::string check_invariants() const
  {
    const long twice_sum =
      2 * (static_cast<long>(number_of_maxima()) - static_cast<long>(number_of_saddles()) + static_cast<long>(number_of_minima())) +
      (static_cast<long>(number_of_maxima(true)) - static_cast<long>(number_of_saddles(true)) + static_cast<long>(number_of_minima(true)));
    if(twice_sum != 2 * euler_characteristic_)
      return "Morse sum " + std::to_string(twice_sum) + "/2 differs from the Euler characteristic " +
             std::to_string(euler_characteristic_);
    return std::string();
  }

private:
  // Sign changes of "above the centre" around the link (a cycle inside, a path on the border).
  void classify()
  {
    const std::size_t n = rings_.size();
    const Vertex_order before(f_);
    type_.assign(n, Critical_point_type::regular);
    for(std::size_t i = 0; i < n; ++i)
    {
      const std::size_t b = rings_.begin(i), e = rings_.end(i);
      int changes = 0;
      bool first_above = before(i, rings_.neighbor[b]);
      bool above = first_above;
      for(std::size_t s = b + 1; s < e; ++s)
      {
        const bool a = before(i, rings_.neighbor[s]);
        if(a != above) ++changes;
        above = a;
      }
      const bool border = rings_.is_border(i);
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

  std::size_t count(Critical_point_type t, bool border) const
  {
    std::size_t c = 0;
    for(const Critical_point& p : critical_points_)
      if(p.type == t && p.on_border == border) c += static_cast<std::size_t>(p.multiplicity);
    return c;
  }

  Eigen::VectorXd f_;
  internal::Vertex_umbrellas rings_;
  std::vector<Critical_point_type> type_;
  std::vector<Critical_point> critical_points_;
  long euler_characteristic_ = 0;
};

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
