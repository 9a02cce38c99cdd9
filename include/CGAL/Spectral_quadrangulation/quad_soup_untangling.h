// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The last repair of the extraction (ALGORITHMS.md §6.1): the quads still inverted after the
// relaxation, the collapses and the fit are untangled by moving the points around them together,
// on the input surface, by a descent on an energy of their corners that folds make unbounded.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_QUAD_SOUP_UNTANGLING_H
#define CGAL_SPECTRAL_QUADRANGULATION_QUAD_SOUP_UNTANGLING_H

#include <CGAL/Spectral_quadrangulation/quad_extraction.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Untangles the quads of `soup` that are inverted (scaled Jacobian ≤ 0, as
/// `internal::quad_scaled_jacobian()`), its points lying on the input surface (`geometry.point`
/// over `complex`). The inverted quads sharing a point make a cluster, with the quads within two
/// rings of them; its points move one after the other, each a step down the numerical gradient
/// of an energy of its quads' corners, in its tangent plane, or along the input border for a point
/// of the soup's border: first the untangling and smoothing energy of Escobar et al. (2003), which
/// grows without bound as a corner folds over, then, if that did not help, a penalty of the small
/// corners alone (see the code). The step (a third of the point's mean edge, halved until the
/// energy falls) goes back onto the input, not onto another sheet, nor over a crease, nor farther
/// than 1.5 mean edges from where the point was on entry. 40 sweeps over the cluster; of the
/// places they went through, the best is kept if its quads have fewer inverted ones than before
/// and a worst quad no worse, or as many and a better worst one. Up to `rounds` rounds, until one
/// keeps nothing. Why: the relaxation's searches move one point at a time to where its own worst
/// quad is best; a quad squeezed between points that must move together (at a node of valence
/// 6–7, along a hole's rim) stays folded (default call: gargoyle 3 inverted quads → 0, beetle
/// 24 → 5, face.off 8 → 3, mech-holes-shark 8 → 7, rocker-arm and flatmesh 1 → 0). The soup border's corners (turns over 30°), the points on a border that
/// is not a manifold's and on interior edges of `feature_polylines` (vertex paths of `complex`)
/// stay. The connectivity is untouched. Returns the number of point moves kept.
inline std::size_t untangle_quad_soup(Quad_soup& soup, const internal::Triangle_complex& complex,
                                      const Layout_geometry& geometry,
                                      const std::vector<std::vector<std::size_t>>& feature_polylines = {},
                                      int rounds = 8)
{
  typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
  typedef K::Point_3 P;
  typedef K::Vector_3 Vec;
  const std::size_t nq = soup.quads.size(), np = soup.points.size();
  if(nq == 0 || geometry.point.empty() || complex.number_of_faces() == 0 || rounds <= 0) return 0;
  auto at = [&](std::size_t i) { return P(soup.points[i][0], soup.points[i][1], soup.points[i][2]); };
  auto put = [&](std::size_t i, const P& x) { soup.points[i] = {x.x(), x.y(), x.z()}; };
  const internal::Soup_on_input S(soup, complex, geometry, feature_polylines);
  const std::vector<std::vector<std::size_t>>& quads_at = S.quads_at;
  const std::vector<std::vector<std::size_t>>& along = S.along;   // neighbours on the soup's border
  std::vector<char> fixed(np, 0);   // and the soup border's corners stay too
  for(std::size_t i = 0; i < np; ++i) fixed[i] = S.stays[i] || S.corner[i];
  // the input's normal at each point (its nearest triangle's) and at each quad (their sum)
  auto normal_at = [&](const P& p) { return S.normal_at(p); };
  std::vector<Vec> point_normal(np), quad_normal(nq);
  for(std::size_t i = 0; i < np; ++i) point_normal[i] = normal_at(at(i));
  soup.quad_normal.resize(nq);
  auto renew_normal = [&](std::size_t k) {
    const auto& q = soup.quads[k];
    const Vec sum = point_normal[q[0]] + point_normal[q[1]] + point_normal[q[2]] + point_normal[q[3]];
    const double length = std::sqrt(sum.squared_length());
    quad_normal[k] = length > 0 ? sum / length : sum;
    soup.quad_normal[k] = {sum.x(), sum.y(), sum.z()};
  };
  for(std::size_t k = 0; k < nq; ++k) renew_normal(k);

  // Two energies of a quad's corners (a, b: the corner's edges, σ = (a × b) · n, n the quad's
  // input normal), tried in this order on each cluster:
  // - untangling and smoothing (Escobar et al. 2003): (|a|² + |b|²) / 2h(σ), h(σ) = (σ +
  //   √(σ² + 4δ²)) / 2, δ a hundredth of the quad's mean squared edge: 1 at a square corner,
  //   growing without bound as σ falls below 0, so a descent opens folds and evens the quads;
  // - a penalty of the small corners alone, (0.5 − J)² below 0.5 and 100 (0.05 − J)² more below
  //   0.05 (J the scaled Jacobian σ / |a||b|), which leaves fair quads be (better where a fold sits
  //   among quads already poor: beetle 7 → 5 after the first).
  bool smoothing = true;
  std::vector<double> delta(nq, 0);
  for(std::size_t k = 0; k < nq; ++k)
    for(int c = 0; c < 4; ++c)
      delta[k] += 0.0025 * (at(soup.quads[k][(c + 1) % 4]) - at(soup.quads[k][c])).squared_length();
  auto penalty = [&](std::size_t k) {
    const auto& q = soup.quads[k];
    double e = 0;
    for(int c = 0; c < 4; ++c)
    {
      const Vec a = at(q[(c + 1) % 4]) - at(q[c]), b = at(q[(c + 3) % 4]) - at(q[c]);
      const double sigma = CGAL::cross_product(a, b) * quad_normal[k];
      if(smoothing)
      {
        const double h = 0.5 * (sigma + std::sqrt(sigma * sigma + 4 * delta[k] * delta[k]));
        e += (a.squared_length() + b.squared_length()) / (2 * h);
        continue;
      }
      const double length = std::sqrt(a.squared_length() * b.squared_length());
      const double J = length > 0 ? sigma / length : -1.;
      if(J < 0.5) e += (0.5 - J) * (0.5 - J);
      if(J < 0.05) e += 100 * (0.05 - J) * (0.05 - J);
    }
    return e;
  };
  auto energy = [&](std::size_t i) {
    double e = 0;
    for(std::size_t k : quads_at[i]) e += penalty(k);
    return e;
  };
  std::vector<double> reach(np, 0);   // mean edge at each point
  for(std::size_t i = 0; i < np; ++i)
  {
    int n = 0;
    for(std::size_t k : quads_at[i])
      for(int c = 0; c < 4; ++c)
        if(soup.quads[k][c] == i) reach[i] += std::sqrt((at(soup.quads[k][(c + 1) % 4]) - at(i)).squared_length()), ++n;
    if(n > 0) reach[i] /= n;
  }
  const std::vector<std::array<double, 3>> start = soup.points;

  // one step of point i down the gradient of its quads' penalty
  auto step = [&](std::size_t i) {
    const double e0 = energy(i);
    if(e0 == 0 || !(reach[i] > 0)) return;
    const P p = at(i), p0(start[i][0], start[i][1], start[i][2]);
    const bool slides = !along[i].empty();
    const Vec n = point_normal[i];
    std::vector<Vec> directions;
    if(slides)
    {
      const Vec t = at(along[i][1]) - at(along[i][0]);
      const double length = std::sqrt(t.squared_length());
      if(!(length > 0)) return;
      directions.push_back(t / length);
    }
    else
    {
      const Vec any = std::abs(n.x()) < 0.6 ? Vec(1, 0, 0) : Vec(0, 1, 0);
      Vec e1 = CGAL::cross_product(n, any);
      const double length = std::sqrt(e1.squared_length());
      if(!(length > 0)) return;
      e1 = e1 / length;
      directions.push_back(e1);
      directions.push_back(CGAL::cross_product(n, e1));
    }
    const double h = 1e-4 * reach[i];
    Vec gradient(0, 0, 0);
    for(const Vec& d : directions)
    {
      put(i, p + h * d);
      const double plus = energy(i);
      put(i, p - h * d);
      const double minus = energy(i);
      gradient = gradient + ((plus - minus) / (2 * h)) * d;
    }
    put(i, p);
    const double g = std::sqrt(gradient.squared_length());
    if(!(g > 0)) return;
    const std::array<P, 2> ends = slides ? std::array<P, 2>{at(along[i][0]), at(along[i][1])} : std::array<P, 2>{p, p};
    for(double s = 0.3; s > 0.005; s *= 0.5)
    {
      const P y = p - (s * reach[i] / g) * gradient;
      const P x = slides ? S.border_tree.closest_point_and_index(y).first : S.input_tree.closest_point_and_index(y).first;
      if((x - y).squared_length() > CGAL::square(0.5 * s * reach[i])) continue;   // onto another sheet
      if((x - p0).squared_length() > CGAL::square(1.5 * reach[i])) continue;     // too far from its place
      if(slides && !internal::apart_from_border_neighbours(p, x, ends)) continue;
      const Vec m = normal_at(x);
      if(!slides && m * n < 0.8) continue;                                          // over a crease
      put(i, x);
      if(energy(i) < e0)
      {
        point_normal[i] = m;
        for(std::size_t k : quads_at[i]) renew_normal(k);
        return;
      }
      put(i, p);
    }
  };

  std::size_t moved = 0;
  for(int round = 0; round < rounds; ++round)
  {
    // clusters: the inverted quads joined through shared points (union–find), two rings around
    std::vector<std::size_t> inverted;
    for(std::size_t k = 0; k < nq; ++k)
      if(!(internal::quad_scaled_jacobian(soup, k) > 0)) inverted.push_back(k);
    if(inverted.empty()) break;
    std::vector<std::size_t> parent(inverted.size());
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    auto root = [&](std::size_t x) {
      while(parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    std::map<std::size_t, std::size_t> owner;   // point → an inverted quad at it
    for(std::size_t b = 0; b < inverted.size(); ++b)
      for(std::size_t v : soup.quads[inverted[b]])
      {
        const auto it = owner.emplace(v, b).first;
        parent[root(b)] = root(it->second);
      }
    std::map<std::size_t, std::set<std::size_t>> cluster_points;   // by root, in quad order
    for(std::size_t b = 0; b < inverted.size(); ++b)
      cluster_points[root(b)].insert(soup.quads[inverted[b]].begin(), soup.quads[inverted[b]].end());
    bool kept_any = false;
    for(auto& [r, points] : cluster_points)
    {
      for(int ring = 0; ring < 2; ++ring)
      {
        std::set<std::size_t> grown(points);
        for(std::size_t v : points)
          for(std::size_t k : quads_at[v]) grown.insert(soup.quads[k].begin(), soup.quads[k].end());
        points.swap(grown);
      }
      std::set<std::size_t> quads;
      for(std::size_t v : points) quads.insert(quads_at[v].begin(), quads_at[v].end());
      auto score = [&](std::size_t& count, double& worst) {
        count = 0, worst = 1;
        for(std::size_t k : quads)
        {
          const double J = internal::quad_scaled_jacobian(soup, k);
          count += !(J > 0);
          worst = (std::min)(worst, J);
        }
      };
      // fewer inverted quads and a worst one no worse, or as many and a better worst one
      auto better = [](std::size_t count, double worst, std::size_t than_count, double than_worst) {
        return (count < than_count && worst >= than_worst) || (count <= than_count && worst > than_worst);
      };
      std::size_t count_before;
      double worst_before;
      score(count_before, worst_before);
      std::vector<std::pair<std::size_t, std::array<double, 3>>> old;
      for(std::size_t v : points) old.emplace_back(v, soup.points[v]);
      auto put_back = [&](const std::vector<std::pair<std::size_t, std::array<double, 3>>>& places) {
        for(const auto& [v, x] : places)
        {
          soup.points[v] = x;
          point_normal[v] = normal_at(at(v));
        }
        for(std::size_t k : quads) renew_normal(k);
      };
      for(int m = 0; m < 2; ++m)   // the two energies
      {
        smoothing = m == 0;
        // the best places the sweeps went through are kept (the energy and the scaled Jacobian
        // differ, and a descent can pass a better state: mech-holes-shark 8 → 7)
        std::size_t best_count = count_before;
        double best_worst = worst_before;
        std::vector<std::pair<std::size_t, std::array<double, 3>>> best;
        for(int sweep = 0; sweep < 40; ++sweep)
        {
          for(std::size_t v : points)
            if(!fixed[v]) step(v);
          std::size_t count;
          double worst;
          score(count, worst);
          if(!better(count, worst, best_count, best_worst)) continue;
          best_count = count, best_worst = worst;
          best.clear();
          for(std::size_t v : points) best.emplace_back(v, soup.points[v]);
        }
        if(!best.empty())
        {
          put_back(best);
          kept_any = true;
          for(const auto& [v, x] : old) moved += soup.points[v] != x;
          break;
        }
        put_back(old);
      }
    }
    if(!kept_any) break;
  }
  return moved;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
