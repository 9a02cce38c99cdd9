// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Closest points on a set of triangles or segments, for the distances between layouts, quads
// and the input (quad_extraction.h, spectral_quadrangulation.h, quad_mesh_quality.h).
#ifndef CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_CLOSEST_POINTS_H
#define CGAL_SPECTRAL_QUADRANGULATION_INTERNAL_CLOSEST_POINTS_H

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Cartesian_converter.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>

#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

// Closest points on a set of triangles or segments (Epick's), searched in plain double arithmetic:
// Epick's filtered sphere–box tests, which only prune the search, took a third of the time of the
// distances between layouts and input. (The relaxation keeps its own Epick trees: where a point is
// closest to an edge, which of the two faces comes back is a tie that the tree decides, and its
// normal steers the relaxation's choices.)
template <class Object>
class Closest_points
{
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  typedef CGAL::Simple_cartesian<double> D;
  typedef std::conditional_t<std::is_same<Object, K::Triangle_3>::value, D::Triangle_3, D::Segment_3> D_object;
  typedef typename std::vector<D_object>::const_iterator Iterator;
  typedef std::conditional_t<std::is_same<Object, K::Triangle_3>::value, CGAL::AABB_triangle_primitive<D, Iterator>,
                             CGAL::AABB_segment_primitive<D, Iterator>>
    Primitive;
  typedef CGAL::AABB_tree<CGAL::AABB_traits<D, Primitive>> Tree;

public:
  /// Builds the tree at once, so that it can be searched from several threads; without
  /// `accelerate`, no search structure for the first guesses (cheaper for a few searches).
  explicit Closest_points(const std::vector<Object>& objects, bool accelerate = true)
  {
    const CGAL::Cartesian_converter<K, D> to;
    converted_.reserve(objects.size());
    for(const Object& o : objects) converted_.push_back(to(o));
    if(converted_.empty()) return;
    tree_.insert(converted_.begin(), converted_.end());
    tree_.build();
    if(accelerate) tree_.accelerate_distance_queries();
  }
  Closest_points(const Closest_points&) = delete;
  Closest_points& operator=(const Closest_points&) = delete;

  bool empty() const { return converted_.empty(); }
  /// The closest point and the index of the object it lies on.
  std::pair<K::Point_3, std::size_t> closest_point_and_index(const K::Point_3& p) const
  {
    const auto hit = tree_.closest_point_and_primitive(D::Point_3(p.x(), p.y(), p.z()));
    return {K::Point_3(hit.first.x(), hit.first.y(), hit.first.z()), static_cast<std::size_t>(hit.second - converted_.begin())};
  }
  double squared_distance(const K::Point_3& p) const { return tree_.squared_distance(D::Point_3(p.x(), p.y(), p.z())); }

private:
  std::vector<D_object> converted_;
  Tree tree_;
};

} // namespace internal
} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
