// Orientation control (Huang et al. 2008 §3.3, Figure 5): a torus of revolution (radii 1 and 1/4,
// as the data set's torus.off) with a direction field that makes an angle (default 45°) with its parallels.
// The quads' edges follow the field; the program prints the mean angle between output edges and
// the field, modulo 90°, with and without the field, and which complex gave the quads. Along a
// user field the package sums two perpendicular stripe fields and sizes the quads so that they
// can follow it (larger outside, like the distance to the axis), see the manual's orientation section.
// Measured: 44° without, 5.5° with the field at 45° (9.7° with the paper's Hessian term);
// along the parallels (0°) 1.5°; at 20° 15.1° (the same torus read from a file gives 8.9°: at
// 20° the result hinges on where the waves' defects fall).
//
// usage: direction_field_quadrangulation [ANGLE_DEGREES]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <CGAL/spectral_quadrangulation.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
typedef Mesh::Vertex_index Vertex;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

const double R = 1.0, r = 0.25;   // the torus' radii

// n × m quads of the (u, v) grid, each cut into two triangles
Mesh torus(int n, int m)
{
  Mesh t;
  std::vector<Vertex> v;
  for(int i = 0; i < n; ++i)
    for(int j = 0; j < m; ++j)
    {
      const double u = 2 * CGAL_PI * i / n, w = 2 * CGAL_PI * j / m;
      v.push_back(t.add_vertex(K::Point_3((R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u), r * std::sin(w))));
    }
  auto at = [&](int i, int j) { return v[std::size_t(((i + n) % n) * m + (j + m) % m)]; };
  for(int i = 0; i < n; ++i)
    for(int j = 0; j < m; ++j)
    {
      t.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      t.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return t;
}

// The unit tangents of the parallel (along u) and of the meridian (along v) at p.
void tangents(const K::Point_3& p, K::Vector_3& along_u, K::Vector_3& along_v)
{
  const double u = std::atan2(p.y(), p.x());
  const double rho = std::hypot(p.x(), p.y()), w = std::atan2(p.z(), rho - R);
  along_u = K::Vector_3(-std::sin(u), std::cos(u), 0);
  along_v = K::Vector_3(-std::sin(w) * std::cos(u), -std::sin(w) * std::sin(u), std::cos(w));
}

// Mean over the output edges of the angle between the edge and the field at its midpoint, mod 90°.
double mean_deviation(const Mesh& q, double angle)
{
  double sum = 0;
  for(auto e : q.edges())
  {
    const K::Point_3 a = q.point(q.source(q.halfedge(e))), b = q.point(q.target(q.halfedge(e)));
    K::Vector_3 tu, tv;
    tangents(CGAL::midpoint(a, b), tu, tv);
    const K::Vector_3 d = b - a;
    const double x = d * tu, y = d * tv;   // the edge in the tangent frame
    double t = std::atan2(y, x) - angle;
    t = std::fmod(std::fmod(t, 0.5 * CGAL_PI) + 0.5 * CGAL_PI, 0.5 * CGAL_PI);   // in [0, 90°)
    sum += (std::min)(t, 0.5 * CGAL_PI - t);
  }
  return sum / double(q.number_of_edges()) * 180. / CGAL_PI;
}

int main(int argc, char** argv)
{
  const double degrees = argc > 1 ? std::atof(argv[1]) : 45.;
  const double angle = degrees * CGAL_PI / 180.;
  Mesh mesh = torus(128, 32);
  // the field: the parallels' direction turned by `angle` in the tangent plane
  auto field = mesh.add_property_map<Vertex, K::Vector_3>("v:direction", CGAL::NULL_VECTOR).first;
  for(Vertex v : mesh.vertices())
  {
    K::Vector_3 tu, tv;
    tangents(mesh.point(v), tu, tv);
    field[v] = std::cos(angle) * tu + std::sin(angle) * tv;
  }
  try
  {
    Mesh free_quads, oriented;
    CGAL::spectral_quadrangulate(mesh, free_quads, SQP::number_of_faces(3000));
    // a direction map turns orientation on (orientation_weight 0.5 by default)
    const auto report = CGAL::spectral_quadrangulate(mesh, oriented, SQP::number_of_faces(3000).direction_map(field));
    const double before = mean_deviation(free_quads, angle), after = mean_deviation(oriented, angle);
    std::cout << "field at " << degrees << "° from the parallels: mean edge deviation " << before << "° without it, "
              << after << "° with it (" << oriented.number_of_faces() << " quads from the "
              << (report.primal_complex ? "primal" : "quasi-dual") << " complex, " << report.iterations
              << " iterations of the constrained eigenproblem)\n";
    for(auto f : oriented.faces())
      if(oriented.degree(f) != 4) return 2;
    return 0;
  }
  catch(const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
