// Stage 7: quality figures of quad meshes whose figures are known exactly.
#define BOOST_TEST_MODULE quad_mesh_quality
#include <boost/test/unit_test.hpp>

#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/copy_face_graph.h>

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <vector>

namespace SQ = CGAL::Spectral_quadrangulation;
typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_3 Point;
typedef CGAL::Surface_mesh<Point> Mesh;
typedef Mesh::Vertex_index Vertex;

namespace {

// nx × ny unit squares; `split` cuts square (0,0) into two triangles
Mesh quad_grid(int nx, int ny, bool split = false)
{
  Mesh m;
  std::vector<Vertex> v;
  for(int j = 0; j <= ny; ++j)
    for(int i = 0; i <= nx; ++i) v.push_back(m.add_vertex(Point(i, j, 0)));
  auto id = [&](int i, int j) { return v[j * (nx + 1) + i]; };
  for(int j = 0; j < ny; ++j)
    for(int i = 0; i < nx; ++i)
    {
      if(split && i == 0 && j == 0)
      {
        m.add_face(id(0, 0), id(1, 0), id(1, 1));
        m.add_face(id(0, 0), id(1, 1), id(0, 1));
      }
      else
        m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

// torus of revolution as nu × nv quads (all vertices of valence 4)
Mesh quad_torus(int nu, int nv)
{
  Mesh m;
  std::vector<Vertex> v;
  for(int j = 0; j < nv; ++j)
    for(int i = 0; i < nu; ++i)
    {
      const double u = 2 * CGAL_PI * i / nu, w = 2 * CGAL_PI * j / nv;
      v.push_back(m.add_vertex(Point((2 + std::cos(w)) * std::cos(u), (2 + std::cos(w)) * std::sin(u), std::sin(w))));
    }
  auto id = [&](int i, int j) { return v[((j + nv) % nv) * nu + (i + nu) % nu]; };
  for(int j = 0; j < nv; ++j)
    for(int i = 0; i < nu; ++i) m.add_face(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  return m;
}

// the surface of the cube [0,n]³ as n×n quads per side (8 corners of valence 3)
Mesh quad_cube(int n)
{
  Mesh m;
  std::map<std::array<int, 3>, Vertex> index;
  auto vertex = [&](int x, int y, int z) {
    const std::array<int, 3> key{x, y, z};
    auto it = index.find(key);
    if(it != index.end()) return it->second;
    return index[key] = m.add_vertex(Point(x, y, z));
  };
  // each side: origin o, axes a, b with a × b pointing outwards
  const std::array<std::array<int, 9>, 6> sides{{{0, 0, 0, 0, 1, 0, 1, 0, 0},  {0, 0, n, 1, 0, 0, 0, 1, 0},
                                                 {0, 0, 0, 1, 0, 0, 0, 0, 1},  {0, n, 0, 0, 0, 1, 1, 0, 0},
                                                 {0, 0, 0, 0, 0, 1, 0, 1, 0},  {n, 0, 0, 0, 1, 0, 0, 0, 1}}};
  for(const auto& s : sides)
    for(int j = 0; j < n; ++j)
      for(int i = 0; i < n; ++i)
      {
        auto at = [&](int a, int b) {
          return vertex(s[0] + a * s[3] + b * s[6], s[1] + a * s[4] + b * s[7], s[2] + a * s[5] + b * s[8]);
        };
        BOOST_REQUIRE(m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)) != Mesh::null_face());
      }
  return m;
}

} // namespace

BOOST_AUTO_TEST_CASE(regular_grid)
{
  const Mesh m = quad_grid(5, 4);
  const SQ::Quad_mesh_quality q = SQ::compute_quad_mesh_quality(m);
  BOOST_TEST(q.faces == 20u);
  BOOST_TEST(q.quads == 20u);
  BOOST_TEST(q.faces_by_degree.size() == 1u);
  BOOST_TEST(q.irregular_interior == 0u);
  BOOST_TEST(q.irregular_boundary == 0u);   // corners of valence 2, sides of valence 3
  BOOST_TEST(q.angle_deviation_mean <= 1e-12);
  BOOST_TEST(q.angle_min == 90., boost::test_tools::tolerance(1e-12));
  BOOST_TEST(q.scaled_jacobian_min == 1., boost::test_tools::tolerance(1e-12));
  BOOST_TEST(q.edge_length_cv <= 1e-12);
  BOOST_TEST(q.inverted_quads == 0u);
  BOOST_TEST(q.euler_characteristic == 1);
  BOOST_TEST(!q.closed);
  BOOST_TEST(q.manifold);
}

BOOST_AUTO_TEST_CASE(closed_surfaces)
{
  const SQ::Quad_mesh_quality cube = SQ::compute_quad_mesh_quality(quad_cube(3));
  BOOST_TEST(cube.quads == 54u);
  BOOST_TEST(cube.irregular_interior == 8u);   // the corners, of valence 3
  BOOST_TEST(cube.euler_characteristic == 2);
  BOOST_TEST(cube.closed);
  BOOST_TEST(cube.manifold);
  BOOST_TEST(cube.scaled_jacobian_min == 1., boost::test_tools::tolerance(1e-12));
  const SQ::Quad_mesh_quality torus = SQ::compute_quad_mesh_quality(quad_torus(24, 12));
  BOOST_TEST(torus.irregular_interior == 0u);
  BOOST_TEST(torus.euler_characteristic == 0);
  BOOST_TEST(torus.closed);
  BOOST_TEST(torus.scaled_jacobian_min > 0.9);   // slightly non-planar, nearly rectangular quads
  BOOST_TEST(torus.edge_length_cv > 0.);
}

BOOST_AUTO_TEST_CASE(mixed_and_inverted)
{
  const SQ::Quad_mesh_quality mixed = SQ::compute_quad_mesh_quality(quad_grid(3, 3, true));
  BOOST_TEST(mixed.faces_by_degree.at(3) == 2u);
  BOOST_TEST(mixed.faces_by_degree.at(4) == 8u);
  BOOST_TEST(mixed.quads == 8u);
  BOOST_TEST(mixed.irregular_boundary == 1u);   // the corner (0,0) now has valence 3

  Mesh folded = quad_grid(3, 3);
  // push the interior vertex (1,1) past its neighbour (2,2): the quads around it fold over
  folded.point(Vertex(5)) = Point(2.5, 2.5, 0.);
  const SQ::Quad_mesh_quality q = SQ::compute_quad_mesh_quality(folded);
  BOOST_TEST(q.inverted_quads >= 1u);
  BOOST_TEST(q.scaled_jacobian_min <= 0.);
  BOOST_TEST(q.angle_deviation_mean > 0.);
}

BOOST_AUTO_TEST_CASE(quads_turned_over_against_the_reference)
{
  // a grid whose quads face down (every corner fine about the quad's own normal) over a reference
  // facing up: only the reference tells that all of them are inverted
  Mesh down = quad_grid(3, 2);
  CGAL::Polygon_mesh_processing::reverse_face_orientations(down);
  Mesh up = quad_grid(3, 2);
  CGAL::Polygon_mesh_processing::triangulate_faces(up);
  const SQ::Quad_mesh_quality alone = SQ::compute_quad_mesh_quality(down);
  BOOST_TEST(alone.inverted_quads == 0u);
  BOOST_TEST(alone.scaled_jacobian_min == 1., boost::test_tools::tolerance(1e-12));
  const SQ::Quad_mesh_quality against = SQ::compute_quad_mesh_quality_with_reference(down, up);
  BOOST_TEST(against.inverted_quads == 6u);
  BOOST_TEST(against.scaled_jacobian_min == -1., boost::test_tools::tolerance(1e-12));
  BOOST_TEST(against.scaled_jacobian_mean == -1., boost::test_tools::tolerance(1e-12));
  const SQ::Quad_mesh_quality along = SQ::compute_quad_mesh_quality_with_reference(quad_grid(3, 2), up);
  BOOST_TEST(along.inverted_quads == 0u);
  BOOST_TEST(along.scaled_jacobian_min == 1., boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(same_figures_on_polyhedron)
{
  const Mesh sm = quad_torus(16, 8);
  CGAL::Polyhedron_3<K> poly;
  CGAL::copy_face_graph(sm, poly);
  const SQ::Quad_mesh_quality a = SQ::compute_quad_mesh_quality(sm), b = SQ::compute_quad_mesh_quality(poly);
  BOOST_TEST(a.quads == b.quads);
  BOOST_TEST(a.irregular_interior == b.irregular_interior);
  BOOST_TEST(a.euler_characteristic == b.euler_characteristic);
  BOOST_TEST(a.scaled_jacobian_min == b.scaled_jacobian_min, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(a.edge_length_cv == b.edge_length_cv, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(distance_to_a_reference)
{
  // the quad grid against its own triangulation: zero; against the grid lifted by 0.1: 0.1 / diagonal
  const Mesh quads = quad_grid(4, 4);
  Mesh triangles = quad_grid(4, 4);
  CGAL::Polygon_mesh_processing::triangulate_faces(triangles);
  const SQ::Quad_mesh_quality same = SQ::compute_quad_mesh_quality_with_reference(quads, triangles);
  BOOST_TEST(same.hausdorff_relative <= 1e-12);
  BOOST_TEST(same.mean_distance_relative <= 1e-12);
  Mesh lifted = triangles;
  for(auto v : lifted.vertices())
  {
    const Point& p = lifted.point(v);
    lifted.point(v) = Point(p.x(), p.y(), 0.1);
  }
  const SQ::Quad_mesh_quality off = SQ::compute_quad_mesh_quality_with_reference(quads, lifted);
  const double diagonal = std::sqrt(4. * 4. + 4. * 4.);
  BOOST_TEST(off.hausdorff_relative == 0.1 / diagonal, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(off.mean_distance_relative == 0.1 / diagonal, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(std::isnan(SQ::compute_quad_mesh_quality(quads).hausdorff_relative));
  // the same figures on every call (the samples are seeded or fixed)
  Mesh bumpy = triangles;
  for(auto v : bumpy.vertices())
  {
    const Point& p = bumpy.point(v);
    bumpy.point(v) = Point(p.x(), p.y(), 0.05 * std::sin(3 * p.x()) * std::cos(2 * p.y()));
  }
  const SQ::Quad_mesh_quality first = SQ::compute_quad_mesh_quality_with_reference(quads, bumpy);
  const SQ::Quad_mesh_quality second = SQ::compute_quad_mesh_quality_with_reference(quads, bumpy);
  BOOST_TEST(first.hausdorff_relative > 0.);
  BOOST_TEST(first.hausdorff_relative == second.hausdorff_relative);
  BOOST_TEST(first.mean_distance_relative == second.mean_distance_relative);
}
