// Meshes generated for the tests (and the benchmark): grids, flat tori, embedded tori, spheres.
#ifndef SQ_TEST_MESHES_H
#define SQ_TEST_MESHES_H

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/iterator.h>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace sq_test {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_3 Point;
typedef K::Vector_3 Vector;
typedef CGAL::Surface_mesh<Point> Mesh;
typedef Mesh::Vertex_index Vertex;

inline Mesh from_soup(const std::vector<Point>& points, const std::vector<std::array<std::size_t, 3>>& tris)
{
  Mesh m;
  std::vector<Vertex> vs;
  for(const Point& p : points) vs.push_back(m.add_vertex(p));
  for(const auto& t : tris) m.add_face(vs[t[0]], vs[t[1]], vs[t[2]]);
  return m;
}

/// Planar grid of nx × ny squares over [0,w]×[0,h], each split by one diagonal; `union_jack`
/// alternates the diagonal so that half of the vertices have a valence-4 "plus" stencil.
inline Mesh planar_grid(int nx, int ny, double w = 1., double h = 1., bool union_jack = false)
{
  std::vector<Point> P;
  std::vector<std::array<std::size_t, 3>> T;
  auto id = [&](int i, int j) { return static_cast<std::size_t>(j * (nx + 1) + i); };
  for(int j = 0; j <= ny; ++j)
    for(int i = 0; i <= nx; ++i) P.emplace_back(w * i / nx, h * j / ny, 0.);
  for(int j = 0; j < ny; ++j)
    for(int i = 0; i < nx; ++i)
    {
      const std::size_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if(!union_jack || (i + j) % 2 == 0) { T.push_back({a, b, c}); T.push_back({a, c, d}); }
      else { T.push_back({a, b, d}); T.push_back({b, c, d}); }
    }
  return from_soup(P, T);
}

/// Flat torus: an nx × ny right-triangle grid of spacing h with periodic connectivity. The
/// points are the unwrapped grid (z = 0); the metric comes from `flat_torus_lengths`.
inline Mesh flat_torus(int nx, int ny, double h)
{
  std::vector<Point> P;
  std::vector<std::array<std::size_t, 3>> T;
  auto id = [&](int i, int j) { return static_cast<std::size_t>(((j + ny) % ny) * nx + (i + nx) % nx); };
  for(int j = 0; j < ny; ++j)
    for(int i = 0; i < nx; ++i) P.emplace_back(h * i, h * j, 0.);
  for(int j = 0; j < ny; ++j)
    for(int i = 0; i < nx; ++i)
    {
      const std::size_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      T.push_back({a, b, c});
      T.push_back({a, c, d});
    }
  return from_soup(P, T);
}

/// Edge lengths of the flat torus of `flat_torus(nx, ny, h)`: periodic differences.
inline Mesh::Property_map<Mesh::Edge_index, double> flat_torus_lengths(Mesh& m, int nx, int ny, double h)
{
  auto len = m.add_property_map<Mesh::Edge_index, double>("e:length", 0.).first;
  const double a = nx * h, b = ny * h;
  for(auto e : m.edges())
  {
    const Point& p = m.point(m.vertex(e, 0));
    const Point& q = m.point(m.vertex(e, 1));
    double dx = std::abs(q.x() - p.x()), dy = std::abs(q.y() - p.y());
    dx = std::min(dx, a - dx);
    dy = std::min(dy, b - dy);
    len[e] = std::sqrt(dx * dx + dy * dy);
  }
  return len;
}

/// Torus of revolution (radii R > r) on an nu × nv grid.
inline Mesh torus(int nu, int nv, double R = 1., double r = 0.4)
{
  std::vector<Point> P;
  std::vector<std::array<std::size_t, 3>> T;
  auto id = [&](int i, int j) { return static_cast<std::size_t>(((j + nv) % nv) * nu + (i + nu) % nu); };
  for(int j = 0; j < nv; ++j)
    for(int i = 0; i < nu; ++i)
    {
      const double u = 2. * CGAL_PI * i / nu, v = 2. * CGAL_PI * j / nv;
      P.emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  for(int j = 0; j < nv; ++j)
    for(int i = 0; i < nu; ++i)
    {
      const std::size_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      T.push_back({a, b, c});
      T.push_back({a, c, d});
    }
  return from_soup(P, T);
}

/// Unit sphere by midpoint subdivision of the icosahedron (level L: 10·4^L + 2 vertices),
/// rotated so that an original (valence-5) vertex sits at (1,0,0). With `octahedron`, the
/// octahedron is subdivided instead and (1,0,0) is a valence-4 "plus" vertex.
inline Mesh unit_sphere(int levels, bool octahedron = false)
{
  std::vector<Point> P;
  std::vector<std::array<std::size_t, 3>> T;
  if(octahedron)
  {
    P = {Point(1, 0, 0), Point(-1, 0, 0), Point(0, 1, 0), Point(0, -1, 0), Point(0, 0, 1), Point(0, 0, -1)};
    T = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  }
  else
  {
    const double f = (1. + std::sqrt(5.)) / 2.;
    const double c = f / std::sqrt(1. + f * f), s = 1. / std::sqrt(1. + f * f);   // rotation about y
    const double raw[12][3] = {{-1, f, 0}, {1, f, 0}, {-1, -f, 0}, {1, -f, 0}, {0, -1, f}, {0, 1, f},
                               {0, -1, -f}, {0, 1, -f}, {f, 0, -1}, {f, 0, 1}, {-f, 0, -1}, {-f, 0, 1}};
    for(const auto& q : raw) P.emplace_back(q[0] * c + q[2] * s, q[1], -q[0] * s + q[2] * c);
    T = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6},
         {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10},
         {8, 6, 7}, {9, 8, 1}};
  }
  auto unit = [](const Point& p) {
    const double l = std::sqrt(p.x() * p.x() + p.y() * p.y() + p.z() * p.z());
    return Point(p.x() / l, p.y() / l, p.z() / l);
  };
  for(Point& p : P) p = unit(p);
  for(int level = 0; level < levels; ++level)
  {
    std::map<std::pair<std::size_t, std::size_t>, std::size_t> mid;
    auto midpoint = [&](std::size_t a, std::size_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if(it != mid.end()) return it->second;
      P.push_back(unit(CGAL::midpoint(P[a], P[b])));
      mid[key] = P.size() - 1;
      return P.size() - 1;
    };
    std::vector<std::array<std::size_t, 3>> T2;
    for(const auto& t : T)
    {
      const std::size_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      T2.push_back({t[0], ab, ca});
      T2.push_back({t[1], bc, ab});
      T2.push_back({t[2], ca, bc});
      T2.push_back({ab, bc, ca});
    }
    T.swap(T2);
  }
  return from_soup(P, T);
}

/// A planar mesh with every kind of vertex the Taylor fit must survive: a perturbed grid whose
/// interior edges are flipped at random (valences 3 to 9+), with a few 1-to-3 splits placed
/// near an edge (valence-3 vertices and slivers).
inline Mesh irregular_planar_mesh(int nx, int ny, unsigned seed, int flips, int sliver_splits)
{
  Mesh m = planar_grid(nx, ny);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2 / nx, 0.2 / nx);
  for(auto v : m.vertices())
    if(!m.is_border(v))
    {
      const Point& p = m.point(v);
      m.point(v) = Point(p.x() + jitter(rng), p.y() + jitter(rng), 0.);
    }
  auto orient = [](const Point& a, const Point& b, const Point& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  };
  std::vector<Mesh::Edge_index> edges(m.edges().begin(), m.edges().end());
  for(int f = 0; f < flips; ++f)
  {
    const auto e = edges[rng() % edges.size()];
    const auto h = m.halfedge(e);
    if(m.is_border(e)) continue;
    const auto a = m.source(h), b = m.target(h);
    const auto c = m.target(m.next(h)), d = m.target(m.next(m.opposite(h)));
    if(c == d || m.degree(a) <= 3 || m.degree(b) <= 3) continue;
    bool exists = false;
    for(auto w : CGAL::vertices_around_target(m.halfedge(c), m)) exists = exists || (w == d);
    if(exists) continue;
    // the flipped triangles (c, d, b)... must stay positively oriented and not too thin
    const Point &pa = m.point(a), &pb = m.point(b), &pc = m.point(c), &pd = m.point(d);
    if(orient(pd, pb, pc) <= 1e-3 / (nx * ny) || orient(pc, pa, pd) <= 1e-3 / (nx * ny)) continue;
    CGAL::Euler::flip_edge(h, m);
  }
  std::vector<Mesh::Face_index> faces(m.faces().begin(), m.faces().end());
  for(int s = 0; s < sliver_splits && s < static_cast<int>(faces.size()); ++s)
  {
    const auto f = faces[(rng() % faces.size())];
    if(!m.is_valid(f) || m.is_removed(f)) continue;
    const auto h = m.halfedge(f);
    const Point &pa = m.point(m.source(h)), &pb = m.point(m.target(h)), &pc = m.point(m.target(m.next(h)));
    // barycentric (0.499, 0.499, 0.002): just inside edge ab, making two slivers
    const Point p(0.499 * pa.x() + 0.499 * pb.x() + 0.002 * pc.x(), 0.499 * pa.y() + 0.499 * pb.y() + 0.002 * pc.y(), 0.);
    const auto hn = CGAL::Euler::add_center_vertex(h, m);
    m.point(m.target(hn)) = p;
  }
  return m;
}

#ifdef CGAL_SPECTRAL_QUADRANGULATION_DISCRETE_OPERATORS_H
/// Stage 1 on the flat torus nx × ny of spacing h, with its periodic metric.
inline CGAL::Spectral_quadrangulation::Discrete_operators flat_torus_operators(int nx, int ny, double h)
{
  Mesh m = flat_torus(nx, ny, h);
  auto len = flat_torus_lengths(m, nx, ny, h);
  return CGAL::Spectral_quadrangulation::compute_discrete_operators(
    m, CGAL::Spectral_quadrangulation::parameters::edge_length_map(len));
}
#endif

} // namespace sq_test

#endif
