// Fields and readers shared by the tests: analytic fields, random smooth fields, mesh input.
#ifndef SQ_TEST_FIELDS_H
#define SQ_TEST_FIELDS_H

#include <boost/test/unit_test.hpp>

#include "test_meshes.h"

#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace sq_test {

// a generic rotation, so that no analytic critical point or nodal line meets a vertex
inline Point rotated(const Point& p)
{
  const double a = 0.3, b = 0.7, c = 1.1;
  const double x1 = std::cos(a) * p.x() - std::sin(a) * p.y(), y1 = std::sin(a) * p.x() + std::cos(a) * p.y();
  const double y2 = std::cos(b) * y1 - std::sin(b) * p.z(), z2 = std::sin(b) * y1 + std::cos(b) * p.z();
  const double x3 = std::cos(c) * x1 + std::sin(c) * z2, z3 = -std::sin(c) * x1 + std::cos(c) * z2;
  return Point(x3, y2, z3);
}

template <class F>
inline Eigen::VectorXd sample(const Mesh& m, F f)
{
  Eigen::VectorXd v(m.number_of_vertices());
  for(auto x : m.vertices()) v[x] = f(m.point(x));
  return v;
}

// Huang et al. Figure 2: cos πx cos πy on the flat torus [0,2)², sampled at (i + ½)h so that the
// analytic critical points fall between vertices (the mesh is flat_torus(N, N, 2/N))
inline Eigen::VectorXd figure_2_field(int N, double eps = 0., unsigned seed = 0)
{
  const double h = 2. / N;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-1., 1.);
  Eigen::VectorXd f(N * N);
  for(int v = 0; v < N * N; ++v)
  {
    const int i = v % N, j = v / N;
    f[v] = std::cos(CGAL_PI * (i + 0.5) * h) * std::cos(CGAL_PI * (j + 0.5) * h) + eps * noise(rng);
  }
  return f;
}

// f = Σ random smooth modes of low frequency (a "random smooth field"); `frequency` scales the
// wave numbers (over the bounding box's size)
inline Eigen::VectorXd random_field(const Mesh& m, std::mt19937& rng, int modes = 5, double frequency = 6.)
{
  std::normal_distribution<double> g(0., 1.);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.number_of_vertices());
  CGAL::Bbox_3 box;
  for(auto v : m.vertices()) box += m.point(v).bbox();
  const double size = std::max({box.xmax() - box.xmin(), box.ymax() - box.ymin(), box.zmax() - box.zmin()});
  for(int k = 0; k < modes; ++k)
  {
    const double kx = g(rng) * frequency / size, ky = g(rng) * frequency / size, kz = g(rng) * frequency / size, phase = g(rng),
                 amp = g(rng);
    for(auto v : m.vertices())
    {
      const Point& p = m.point(v);
      f[v] += amp * std::cos(kx * p.x() + ky * p.y() + kz * p.z() + phase);
    }
  }
  return f;
}

inline Mesh read(const std::string& file)
{
  Mesh m;
  BOOST_TEST_REQUIRE(CGAL::IO::read_polygon_mesh(file, m), "reading " << file);
  return m;
}

} // namespace sq_test

#endif
