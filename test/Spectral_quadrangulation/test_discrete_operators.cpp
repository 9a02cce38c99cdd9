// Stage 1: cotan stiffness, lumped mass with size control, exp-map frames, Taylor operators,
// input checks.
#define BOOST_TEST_MODULE discrete_operators
#include <boost/test/unit_test.hpp>


#include <CGAL/Spectral_quadrangulation/direction_field.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>

#include "test_meshes.h"

#include <CGAL/Polyhedron_3.h>
#include <CGAL/Polyhedron_items_with_id_3.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/property_map.h>

#include <cstdlib>
#include <string>
#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/global_control.h>
#endif

#include <cmath>
#include <random>
#include <set>

namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;
using namespace sq_test;

namespace {

Eigen::VectorXd sample(const Mesh& m, double (*f)(double, double, double))
{
  Eigen::VectorXd v(m.number_of_vertices());
  for(auto x : m.vertices()) v[x] = f(m.point(x).x(), m.point(x).y(), m.point(x).z());
  return v;
}

double max_abs(const Eigen::SparseMatrix<double>& M)
{
  double r = 0;
  for(Eigen::Index k = 0; k < M.outerSize(); ++k)
    for(Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it) r = std::max(r, std::abs(it.value()));
  return r;
}

double mesh_area(const Mesh& m)
{
  double a = 0;
  for(auto f : m.faces())
  {
    auto h = m.halfedge(f);
    a += std::sqrt(CGAL::squared_area(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h)))));
  }
  return a;
}

} // namespace

BOOST_AUTO_TEST_SUITE(stiffness_and_mass)

BOOST_AUTO_TEST_CASE(symmetric_kernel_and_area)
{
  for(const Mesh& m : {unit_sphere(3), torus(30, 12), planar_grid(7, 5, 2., 1., true), irregular_planar_mesh(10, 8, 3, 200, 5)})
  {
    const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
    const Eigen::SparseMatrix<double> Kt = ops.K.transpose();
    BOOST_TEST(max_abs(ops.K - Kt) <= 1e-14 * max_abs(ops.K));
    const Eigen::VectorXd k1 = ops.K * Eigen::VectorXd::Ones(ops.K.cols());
    BOOST_TEST(k1.lpNorm<Eigen::Infinity>() <= 1e-12 * max_abs(ops.K));
    BOOST_TEST(ops.D.sum() == mesh_area(m), boost::test_tools::tolerance(1e-12));
    BOOST_TEST(ops.total_area == mesh_area(m), boost::test_tools::tolerance(1e-12));
    BOOST_TEST((ops.D.array() > 0).all());
    BOOST_TEST(ops.D.allFinite());
  }
}

BOOST_AUTO_TEST_CASE(flat_torus_is_five_point_stencil)
{
  const int nx = 12, ny = 9;
  const double h = 0.25;
  const SQ::Discrete_operators ops = flat_torus_operators(nx, ny, h);
  for(int v = 0; v < nx * ny; ++v)
  {
    const int i = v % nx, j = v / nx;
    for(int jj = 0; jj < ny; ++jj)
      for(int ii = 0; ii < nx; ++ii)
      {
        const int di = std::min((ii - i + nx) % nx, (i - ii + nx) % nx);
        const int dj = std::min((jj - j + ny) % ny, (j - jj + ny) % ny);
        const double expected = (di == 0 && dj == 0) ? 4. : (di + dj == 1 ? -1. : 0.);
        BOOST_TEST(ops.K.coeff(v, jj * nx + ii) == expected, boost::test_tools::tolerance(1e-12));
      }
    BOOST_TEST(ops.D[v] == h * h, boost::test_tools::tolerance(1e-12));
  }
  BOOST_TEST(ops.total_area == nx * ny * h * h, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(neumann_border_rows)
{
  // On a border the missing triangle's cot term vanishes: a corner of a right-triangle grid
  // (two legs, no diagonal) gets weights 1/2 to each grid neighbour.
  const Mesh m = planar_grid(4, 4);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  // vertex 0 = (0,0): neighbours 1 = (1,0) and 5 = (0,1), face {0,1,6} and {0,6,5}
  BOOST_TEST(ops.K.coeff(0, 1) == -0.5, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(ops.K.coeff(0, 5) == -0.5, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(std::abs(ops.K.coeff(0, 6)) <= 1e-12);
  BOOST_TEST(ops.K.coeff(0, 0) == 1., boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(sizing_scales_mass_only)
{
  const Mesh m = unit_sphere(2);
  std::vector<double> hs(m.number_of_vertices());
  for(auto v : m.vertices()) hs[v] = 0.5 + std::abs(m.point(v).z());
  auto sizing = CGAL::make_property_map(hs);
  const SQ::Discrete_operators plain = SQ::compute_discrete_operators(m);
  const SQ::Discrete_operators sized = SQ::compute_discrete_operators(m, SQP::sizing_map(sizing));
  for(auto v : m.vertices())
  {
    BOOST_TEST(sized.D[v] == plain.area[v] / (hs[v] * hs[v]), boost::test_tools::tolerance(1e-14));
    BOOST_TEST(sized.area[v] == plain.area[v], boost::test_tools::tolerance(1e-14));
  }
  BOOST_TEST(max_abs(sized.K - plain.K) == 0.);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(taylor_operators)

// Exact reproduction of constants, linear and quadratic functions on planar meshes, in frames
// given by random directions, at every vertex (interior, border, corner; all valences).
BOOST_AUTO_TEST_CASE(planar_polynomial_reproduction)
{
  std::set<std::size_t> valences_interior, valences_border;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0., 2. * CGAL_PI);
  for(unsigned seed = 1; seed <= 3; ++seed)
    for(const Mesh& m : {irregular_planar_mesh(9, 7, seed, 300, 6), planar_grid(6, 5, 1.5, 1., true), planar_grid(5, 6)})
    {
      std::vector<double> psi(m.number_of_vertices());
      std::vector<Vector> dirs(m.number_of_vertices());
      for(auto v : m.vertices()) { psi[v] = angle(rng); dirs[v] = Vector(std::cos(psi[v]), std::sin(psi[v]), 0.); }
      const SQ::Discrete_operators ops =
        SQ::compute_discrete_operators(m, SQP::direction_map(CGAL::make_property_map(dirs)));
      BOOST_TEST(ops.number_of_regularized_fits == 0u);
      BOOST_TEST(ops.number_of_unprojectable_directions == 0u);
      // f = 0.3 + 1.1x − 0.7y + ½(α x² + 2β xy + γ y²)
      const double al = 1.3, be = -0.4, ga = 0.6;
      Eigen::VectorXd f(m.number_of_vertices());
      for(auto v : m.vertices())
      {
        const double x = m.point(v).x(), y = m.point(v).y();
        f[v] = 0.3 + 1.1 * x - 0.7 * y + 0.5 * (al * x * x + 2 * be * x * y + ga * y * y);
      }
      const Eigen::VectorXd one = Eigen::VectorXd::Ones(f.size());
      const Eigen::VectorXd c0 = ops.taylor.Q_0 * f, cu = ops.taylor.Q_u * f, cv = ops.taylor.Q_v * f,
                            cuu = ops.taylor.Q_uu * f, cuv = ops.taylor.Q_uv * f, cvv = ops.taylor.Q_vv * f;
      BOOST_TEST(((ops.taylor.Q_0 * one).array() - 1.).abs().maxCoeff() <= 1e-10);
      BOOST_TEST((ops.taylor.Q_u * one).lpNorm<Eigen::Infinity>() <= 1e-10);
      BOOST_TEST((ops.taylor.Q_uv * one).lpNorm<Eigen::Infinity>() <= 1e-10);
      for(auto v : m.vertices())
      {
        const double x = m.point(v).x(), y = m.point(v).y();
        const double c = std::cos(psi[v]), s = std::sin(psi[v]);
        const double gx = 1.1 + al * x + be * y, gy = -0.7 + be * x + ga * y;
        const double e_uu = c * c * al + 2 * c * s * be + s * s * ga;
        const double e_vv = s * s * al - 2 * c * s * be + c * c * ga;
        const double e_uv = -c * s * al + (c * c - s * s) * be + c * s * ga;
        BOOST_TEST(std::abs(c0[v] - f[v]) <= 1e-10);
        BOOST_TEST(std::abs(cu[v] - (c * gx + s * gy)) <= 1e-10);
        BOOST_TEST(std::abs(cv[v] - (-s * gx + c * gy)) <= 1e-10);
        BOOST_TEST(std::abs(cuu[v] - e_uu) <= 1e-10, "vertex " << v << " valence " << m.degree(v) << " border " << m.is_border(v) << " rings " << int(ops.fit_rings[v]));
        BOOST_TEST(std::abs(cuv[v] - e_uv) <= 1e-10);
        BOOST_TEST(std::abs(cvv[v] - e_vv) <= 1e-10);
        (m.is_border(v) ? valences_border : valences_interior).insert(m.degree(v));
      }
    }
  // the meshes above exercised every valence from 2 to 9 (border 2..5 and interior 3..9)
  for(std::size_t d = 3; d <= 9; ++d) BOOST_TEST(valences_interior.count(d) == 1u, "interior valence " << d);
  for(std::size_t d = 2; d <= 5; ++d) BOOST_TEST(valences_border.count(d) == 1u, "border valence " << d);
}

// The orientation term's Hessian rows: a 1-ring fit with the value pinned where the full fit
// took two rings at an interior vertex of valence ≥ 5, the Taylor rows elsewhere; exact on
// quadratics either way, and turned with the frames.
BOOST_AUTO_TEST_CASE(orientation_hessian_in_the_one_ring)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(0., 2. * CGAL_PI);
  std::size_t refitted = 0;
  for(unsigned seed = 1; seed <= 3; ++seed)
  {
    const Mesh m = irregular_planar_mesh(9, 7, seed, 300, 6);
    std::vector<Vector> dirs(m.number_of_vertices());
    for(auto v : m.vertices()) { const double a = angle(rng); dirs[v] = Vector(std::cos(a), std::sin(a), 0.); }
    SQ::Discrete_operators ops = SQ::compute_discrete_operators(m, SQP::direction_map(CGAL::make_property_map(dirs)));
    BOOST_TEST_REQUIRE(!ops.orientation_hessian.empty());
    Eigen::VectorXd psi(m.number_of_vertices());
    for(Eigen::Index i = 0; i < psi.size(); ++i) psi[i] = angle(rng);
    for(int turn = 0; turn < 2; ++turn)
    {
      if(turn == 1) SQ::orient_frames(ops, ops.frame_angle + psi);   // both operators turn
      const SQ::Hessian_operators& H = ops.orientation_hessian;
      const double al = 1.3, be = -0.4, ga = 0.6;
      Eigen::VectorXd f(m.number_of_vertices());
      for(auto v : m.vertices())
      {
        const double x = m.point(v).x(), y = m.point(v).y();
        f[v] = 0.3 + 1.1 * x - 0.7 * y + 0.5 * (al * x * x + 2 * be * x * y + ga * y * y);
      }
      const Eigen::VectorXd huu = H.Q_uu * f, huv = H.Q_uv * f, hvv = H.Q_vv * f;
      const Eigen::VectorXd tuu = ops.taylor.Q_uu * f, tuv = ops.taylor.Q_uv * f, tvv = ops.taylor.Q_vv * f;
      for(auto v : m.vertices())
      {
        // exact: the same values as the Taylor rows' (themselves exact, see above)
        BOOST_TEST(std::abs(huu[v] - tuu[v]) <= 1e-10);
        BOOST_TEST(std::abs(huv[v] - tuv[v]) <= 1e-10);
        BOOST_TEST(std::abs(hvv[v] - tvv[v]) <= 1e-10);
        std::set<Eigen::Index> ring{Eigen::Index(v)};
        for(auto w : CGAL::vertices_around_target(m.halfedge(v), m)) ring.insert(Eigen::Index(w));
        std::set<Eigen::Index> row, taylor_row;
        for(SQ::Taylor_operators::Matrix::InnerIterator it(H.Q_uv, Eigen::Index(v)); it; ++it) row.insert(it.col());
        for(SQ::Taylor_operators::Matrix::InnerIterator it(ops.taylor.Q_uv, Eigen::Index(v)); it; ++it) taylor_row.insert(it.col());
        const bool refit = ops.fit_rings[v] != 1 && !m.is_border(v) && m.degree(v) >= 5;
        if(refit)
        {
          BOOST_TEST((row == ring), "vertex " << v << ": " << row.size() << " columns, 1-ring " << ring.size());
          BOOST_TEST(taylor_row.size() > ring.size());
          refitted += turn == 0;
        }
        else
          BOOST_TEST((row == taylor_row));
      }
    }
  }
  BOOST_TEST(refitted > 0u);
}

BOOST_AUTO_TEST_CASE(rotation_identities)
{
  const Mesh m = torus(24, 10);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  Eigen::VectorXd f(m.number_of_vertices());
  for(auto v : m.vertices()) f[v] = std::sin(3 * m.point(v).x()) * std::cos(2 * m.point(v).y()) + m.point(v).z();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-CGAL_PI, CGAL_PI);
  Eigen::VectorXd psi(f.size()), psi2(f.size());
  for(Eigen::Index i = 0; i < f.size(); ++i) { psi[i] = angle(rng); psi2[i] = angle(rng); }
  const SQ::Taylor_operators R = SQ::rotate_frames(ops.taylor, psi);

  // against a refit in the rotated frames
  const SQ::internal::Point_geometry<Mesh, Mesh::Property_map<Vertex, Point>> geometry(m, m.points());
  const auto U = SQ::internal::make_vertex_umbrellas(m, get(CGAL::vertex_index, m), geometry);
  std::vector<unsigned char> rings;
  const SQ::Taylor_operators F = SQ::internal::fit_taylor_operators(U, ops.area, ops.frame_angle + psi, rings);
  const double scale = (ops.taylor.Q_uu * f).lpNorm<Eigen::Infinity>() + 1.;
  BOOST_TEST((R.Q_u * f - F.Q_u * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  BOOST_TEST((R.Q_v * f - F.Q_v * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  BOOST_TEST((R.Q_uu * f - F.Q_uu * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  BOOST_TEST((R.Q_uv * f - F.Q_uv * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  BOOST_TEST((R.Q_vv * f - F.Q_vv * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);

  // composition, and the invariants trace, determinant, gradient norm
  const SQ::Taylor_operators RR = SQ::rotate_frames(R, psi2);
  const SQ::Taylor_operators S = SQ::rotate_frames(ops.taylor, Eigen::VectorXd(psi + psi2));
  BOOST_TEST((RR.Q_uv * f - S.Q_uv * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  BOOST_TEST((RR.Q_u * f - S.Q_u * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  const Eigen::ArrayXd uu = ops.taylor.Q_uu * f, uv = ops.taylor.Q_uv * f, vv = ops.taylor.Q_vv * f;
  const Eigen::ArrayXd ruu = R.Q_uu * f, ruv = R.Q_uv * f, rvv = R.Q_vv * f;
  BOOST_TEST(((uu + vv) - (ruu + rvv)).abs().maxCoeff() <= 1e-12 * scale);
  BOOST_TEST(((uu * vv - uv * uv) - (ruu * rvv - ruv * ruv)).abs().maxCoeff() <= 1e-12 * scale * scale);
  // a quarter turn swaps u and v and flips c_uv
  const SQ::Taylor_operators Q = SQ::rotate_frames(ops.taylor, CGAL_PI / 2);
  BOOST_TEST((Q.Q_u * f - ops.taylor.Q_v * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  BOOST_TEST((Q.Q_uv * f + ops.taylor.Q_uv * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
  BOOST_TEST((Q.Q_uu * f - ops.taylor.Q_vv * f).lpNorm<Eigen::Infinity>() <= 1e-12 * scale);
}

// f = x² − y² on the unit sphere at (1,0,0), u along e_y: covariant Hessian diag(−4, −2).
BOOST_AUTO_TEST_CASE(sphere_hessian_converges)
{
  for(bool octahedron : {false, true})
  {
    double previous_error = 1e300;
    for(int level = 2; level <= 5; ++level)
    {
      const Mesh m = unit_sphere(level, octahedron);
      std::vector<Vector> dirs(m.number_of_vertices(), Vector(0, 1, 0));
      const SQ::Discrete_operators ops =
        SQ::compute_discrete_operators(m, SQP::direction_map(CGAL::make_property_map(dirs)));
      const Eigen::VectorXd f = sample(m, [](double x, double y, double) { return x * x - y * y; });
      Vertex p;
      for(auto v : m.vertices()) if(CGAL::squared_distance(m.point(v), Point(1, 0, 0)) < 1e-20) p = v;
      BOOST_REQUIRE(p != Vertex());
      const double huu = (ops.taylor.Q_uu * f)[p], huv = (ops.taylor.Q_uv * f)[p], hvv = (ops.taylor.Q_vv * f)[p];
      const double error = std::max({std::abs(huu + 4.), std::abs(hvv + 2.), std::abs(huv)});
      BOOST_TEST_MESSAGE("level " << level << (octahedron ? " octa" : " ico") << ": H = [" << huu << " " << huv
                                  << "; " << hvv << "], error " << error);
      BOOST_TEST(error < previous_error);
      previous_error = error;
    }
    BOOST_TEST(previous_error < 0.02);
  }
}

BOOST_AUTO_TEST_CASE(same_result_whatever_the_thread_count)
{
  const Mesh m = irregular_planar_mesh(40, 30, 9, 2000, 20);   // several fit blocks, all kinds of stencils
  const SQ::Discrete_operators a = SQ::compute_discrete_operators(m);
#ifdef CGAL_LINKED_WITH_TBB
  tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
#endif
  const SQ::Discrete_operators b = SQ::compute_discrete_operators(m);
  for(const auto& pair : {std::make_pair(&a.taylor.Q_uv, &b.taylor.Q_uv), std::make_pair(&a.taylor.Q_u, &b.taylor.Q_u)})
  {
    BOOST_TEST_REQUIRE(pair.first->nonZeros() == pair.second->nonZeros());
    BOOST_TEST(std::equal(pair.first->valuePtr(), pair.first->valuePtr() + pair.first->nonZeros(), pair.second->valuePtr()));
    BOOST_TEST(std::equal(pair.first->innerIndexPtr(), pair.first->innerIndexPtr() + pair.first->nonZeros(),
                          pair.second->innerIndexPtr()));
  }
  BOOST_TEST(a.fit_rings == b.fit_rings, boost::test_tools::per_element());
  const auto& ha = a.orientation_hessian.Q_uv;
  const auto& hb = b.orientation_hessian.Q_uv;
  BOOST_TEST_REQUIRE(ha.nonZeros() > 0);
  BOOST_TEST_REQUIRE(ha.nonZeros() == hb.nonZeros());
  BOOST_TEST(std::equal(ha.valuePtr(), ha.valuePtr() + ha.nonZeros(), hb.valuePtr()));
  BOOST_TEST(std::equal(ha.innerIndexPtr(), ha.innerIndexPtr() + ha.nonZeros(), hb.innerIndexPtr()));
}

BOOST_AUTO_TEST_CASE(fallback_coverage_no_nan)
{
  // valence 3 and 4 ("plus") vertices and slivers
  for(const Mesh& m : {irregular_planar_mesh(8, 8, 5, 150, 12), planar_grid(6, 6, 1., 1., true)})
  {
    Mesh bent = m;   // a curved copy, so the fits are not exact and conditioning matters
    for(auto v : bent.vertices())
    {
      const Point& q = bent.point(v);
      bent.point(v) = Point(q.x(), q.y(), 0.3 * std::sin(3 * q.x()) * std::cos(2 * q.y()));
    }
    const SQ::Discrete_operators ops = SQ::compute_discrete_operators(bent);
    std::size_t low_valence = 0, widened = 0;
    for(auto v : bent.vertices())
    {
      if(bent.degree(v) <= 4 && !bent.is_border(v)) ++low_valence;
      if(ops.fit_rings[v] != 1) ++widened;
      if(bent.degree(v) <= 4 || bent.is_border(v)) BOOST_TEST(ops.fit_rings[v] != 1);
    }
    BOOST_TEST(low_valence > 0u);
    BOOST_TEST(widened == ops.number_of_widened_fits);
    BOOST_TEST(ops.number_of_regularized_fits == 0u);
    const Eigen::VectorXd f = sample(bent, [](double x, double y, double z) { return x * y + z; });
    for(const auto* Q : {&ops.taylor.Q_0, &ops.taylor.Q_u, &ops.taylor.Q_v, &ops.taylor.Q_uu, &ops.taylor.Q_uv, &ops.taylor.Q_vv})
    {
      BOOST_TEST((*Q * f).allFinite());
      BOOST_TEST(Eigen::MatrixXd(*Q).allFinite());
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(input_checks)

namespace {

struct Snapshot
{
  std::size_t v, f, e;
  std::vector<Point> points;
  explicit Snapshot(const Mesh& m) : v(m.number_of_vertices()), f(m.number_of_faces()), e(m.number_of_edges())
  {
    for(auto x : m.vertices()) points.push_back(m.point(x));
  }
  bool same(const Mesh& m) const
  {
    Snapshot s(m);
    if(s.v != v || s.f != f || s.e != e) return false;
    for(std::size_t i = 0; i < points.size(); ++i)
      if(!(s.points[i] == points[i]) && !(std::isnan(points[i].x()) && std::isnan(s.points[i].x()))) return false;
    return true;
  }
};

template <class NP = SQP::Default_named_parameters>
void expect_invalid(const Mesh& m, const std::string& fragment, const NP& np = SQP::default_values())
{
  const Snapshot before(m);
  bool thrown = false;
  try { SQ::compute_discrete_operators(m, np); }
  catch(const SQ::Invalid_input& e)
  {
    thrown = true;
    BOOST_TEST(std::string(e.what()).find(fragment) != std::string::npos, "message: " << e.what());
  }
  BOOST_TEST(thrown, "no Invalid_input for: " << fragment);
  BOOST_TEST(before.same(m));
}

} // namespace

BOOST_AUTO_TEST_CASE(bad_meshes)
{
  expect_invalid(Mesh(), "empty");

  Mesh quad;
  {
    auto a = quad.add_vertex(Point(0, 0, 0)), b = quad.add_vertex(Point(1, 0, 0)),
         c = quad.add_vertex(Point(1, 1, 0)), d = quad.add_vertex(Point(0, 1, 0));
    quad.add_face(a, b, c, d);
  }
  expect_invalid(quad, "face 0 has 4 vertices");

  Mesh flat = planar_grid(2, 2);
  flat.point(Vertex(4)) = Point(0.25, 0., 0.);   // centre moved onto the bottom edge: a zero-area face
  expect_invalid(flat, "zero area");

  Mesh nan = planar_grid(2, 2);
  nan.point(Vertex(3)) = Point(std::nan(""), 0., 0.);
  expect_invalid(nan, "vertex 3 has a non-finite coordinate");

  Mesh isolated = planar_grid(2, 2);
  isolated.add_vertex(Point(5, 5, 5));
  expect_invalid(isolated, "vertex 9 is isolated");

  // a bow tie: two fans meet at vertex 0
  Mesh bowtie;
  {
    auto o = bowtie.add_vertex(Point(0, 0, 0));
    auto a = bowtie.add_vertex(Point(1, 0, 0)), b = bowtie.add_vertex(Point(1, 1, 0));
    auto c = bowtie.add_vertex(Point(-1, 0, 0)), d = bowtie.add_vertex(Point(-1, -1, 0));
    BOOST_REQUIRE(bowtie.add_face(o, a, b) != Mesh::null_face());
    BOOST_REQUIRE(bowtie.add_face(o, c, d) != Mesh::null_face());
  }
  expect_invalid(bowtie, "vertex 0 is non-manifold");
}

BOOST_AUTO_TEST_CASE(bad_parameters)
{
  const Mesh m = planar_grid(3, 3);
  std::vector<double> hs(m.number_of_vertices(), 1.);
  hs[5] = 0.;
  expect_invalid(m, "sizing_map gives 0", SQP::sizing_map(CGAL::make_property_map(hs)));
  hs[5] = -2.;
  expect_invalid(m, "at vertex 5", SQP::sizing_map(CGAL::make_property_map(hs)));
  Mesh t = flat_torus(4, 4, 1.);
  auto len = flat_torus_lengths(t, 4, 4, 1.);
  len[*t.edges().begin()] = 0.;
  expect_invalid(t, "zero, negative or non-finite length", SQP::edge_length_map(len));
}

BOOST_AUTO_TEST_SUITE_END()

// Real meshes: CGAL's data set always; ../shared/data when CMake found it (own ctest entry).
BOOST_AUTO_TEST_SUITE(real_meshes)

namespace {

void check_real_mesh(const std::string& file)
{
  Mesh m;
  BOOST_TEST_REQUIRE(CGAL::IO::read_polygon_mesh(file, m), "reading " << file);
  BOOST_TEST_REQUIRE(CGAL::is_triangle_mesh(m));
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(ops.K.cols());
  BOOST_TEST((ops.K * one).lpNorm<Eigen::Infinity>() <= 1e-10 * max_abs(ops.K), file);
  BOOST_TEST(ops.total_area == mesh_area(m), boost::test_tools::tolerance(1e-10));
  BOOST_TEST(ops.number_of_regularized_fits <= m.number_of_vertices() / 1000, file << ": "
             << ops.number_of_regularized_fits << " regularised fits");
  // constants are reproduced and have no derivatives, whatever the stencil
  BOOST_TEST(((ops.taylor.Q_0 * one).array() - 1.).abs().maxCoeff() <= 1e-8, file);
  for(const auto* Q : {&ops.taylor.Q_u, &ops.taylor.Q_v, &ops.taylor.Q_uu, &ops.taylor.Q_uv, &ops.taylor.Q_vv})
    BOOST_TEST((*Q * one).lpNorm<Eigen::Infinity>() <= 1e-6 * max_abs(*Q), file);
  Eigen::VectorXd x(m.number_of_vertices());
  for(auto v : m.vertices()) x[v] = m.point(v).x();
  for(const auto* Q : {&ops.taylor.Q_u, &ops.taylor.Q_v, &ops.taylor.Q_uu, &ops.taylor.Q_uv, &ops.taylor.Q_vv})
    BOOST_TEST((*Q * x).allFinite(), file);
}

} // namespace

BOOST_AUTO_TEST_CASE(cgal_data)
{
  for(const char* name : {"elephant", "fandisk", "cow", "bunny00", "knot1", "mech-holes-shark"})
    check_real_mesh(CGAL::data_file_path(std::string("meshes/") + name + ".off"));
}

BOOST_AUTO_TEST_CASE(shared_data)
{
  const char* dir = std::getenv("SQ_SHARED_DATA_DIR");
  BOOST_TEST_REQUIRE(dir != nullptr, "SQ_SHARED_DATA_DIR is not set");
  for(const char* name : {"rocker-arm", "pegasus", "gargoyle", "torus", "face", "flatmesh", "joint", "beetle", "dome",
                          "fandisk", "modular_universal_joint", "elephant-50kv"})
    check_real_mesh(std::string(dir) + "/" + name + ".off");
}

// The same stage on Polyhedron_3 (with and without ids) as on Surface_mesh: K and D entry for
// entry, the Taylor operators up to each vertex's frame (compared through rotation invariants).
BOOST_AUTO_TEST_CASE(polyhedron_matches_surface_mesh)
{
  const std::string file = CGAL::data_file_path("meshes/elephant.off");
  Mesh sm;
  BOOST_TEST_REQUIRE(CGAL::IO::read_polygon_mesh(file, sm));
  typedef CGAL::Polyhedron_3<K, CGAL::Polyhedron_items_with_id_3> Poly_id;
  typedef CGAL::Polyhedron_3<K> Poly;
  Poly_id pid;
  Poly p;
  BOOST_TEST_REQUIRE(CGAL::IO::read_polygon_mesh(file, pid));
  BOOST_TEST_REQUIRE(CGAL::IO::read_polygon_mesh(file, p));
  const SQ::Discrete_operators a = SQ::compute_discrete_operators(sm);
  const SQ::Discrete_operators b = SQ::compute_discrete_operators(pid);
  const SQ::Discrete_operators c = SQ::compute_discrete_operators(p);
  BOOST_TEST(max_abs(a.K - b.K) <= 1e-12 * max_abs(a.K));
  BOOST_TEST(max_abs(a.K - c.K) <= 1e-12 * max_abs(a.K));
  BOOST_TEST((a.D - b.D).lpNorm<Eigen::Infinity>() <= 1e-15);
  Eigen::VectorXd f(sm.number_of_vertices());
  for(auto v : sm.vertices()) f[v] = std::sin(7 * sm.point(v).x()) + sm.point(v).y() * sm.point(v).z();
  auto invariants = [&](const SQ::Discrete_operators& o) {
    const Eigen::ArrayXd u = o.taylor.Q_u * f, v = o.taylor.Q_v * f, uu = o.taylor.Q_uu * f, uv = o.taylor.Q_uv * f,
                         vv = o.taylor.Q_vv * f;
    Eigen::MatrixXd r(f.size(), 3);
    r << (u * u + v * v).matrix(), (uu + vv).matrix(), (uu * vv - uv * uv).matrix();
    return r;
  };
  const Eigen::MatrixXd ia = invariants(a), ib = invariants(b), ic = invariants(c);
  BOOST_TEST((ia - ib).cwiseAbs().maxCoeff() <= 1e-8 * (1. + ia.cwiseAbs().maxCoeff()));
  BOOST_TEST((ia - ic).cwiseAbs().maxCoeff() <= 1e-8 * (1. + ia.cwiseAbs().maxCoeff()));
}

BOOST_AUTO_TEST_SUITE_END()
