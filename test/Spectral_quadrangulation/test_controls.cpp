// Stage 2b and the automatic inputs (issue 4): the constrained eigenproblem (orientation,
// alignment, node constraints), direction fields, feature lines, and the size and shape of the
// selected eigenfunction.
#define BOOST_TEST_MODULE controls
#include <boost/test/unit_test.hpp>

#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/constrained_eigenproblem.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/direction_field.h>
#include <CGAL/Spectral_quadrangulation/direction_sizing.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/eigenfunction_selection.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>
#include <CGAL/Spectral_quadrangulation/feature_lines.h>

#include "test_fields.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;
using namespace sq_test;

namespace {

const double pi = CGAL_PI;

// The flat torus [0,2π)² (N × N, h = 2π/N) with every frame's u axis at angle theta from e_x:
// the operators' frames start on each ring's first edge, whose angle is known from the grid,
// and are turned by the exact rotation identities.
SQ::Discrete_operators flat_torus_with_direction(int N, double theta)
{
  const double h = 2 * pi / N;
  SQ::Discrete_operators ops = flat_torus_operators(N, N, h);
  Eigen::VectorXd psi(N * N);
  for(int v = 0; v < N * N; ++v)
  {
    const int w = static_cast<int>(ops.reference_neighbor[static_cast<std::size_t>(v)]);
    int dx = w % N - v % N, dy = w / N - v / N;
    if(dx > 1) dx -= N;
    if(dx < -1) dx += N;
    if(dy > 1) dy -= N;
    if(dy < -1) dy += N;
    psi[v] = theta - std::atan2(double(dy), double(dx));
  }
  ops.taylor = SQ::rotate_frames(ops.taylor, psi);
  ops.orientation_hessian = SQ::rotate_frames(ops.orientation_hessian, psi);
  ops.frame_angle = psi;
  return ops;
}

Eigen::VectorXd torus_field(int N, double (*g)(double, double))
{
  const double h = 2 * pi / N;
  Eigen::VectorXd f(N * N);
  for(int v = 0; v < N * N; ++v) f[v] = g((v % N) * h, (v / N) * h);
  return f;
}

// Relative D-norm of what `f` has outside span(B) (B's columns), by least squares (D is uniform
// on the flat torus).
double outside_span(const Eigen::MatrixXd& B, const Eigen::VectorXd& f)
{
  const Eigen::VectorXd c = B.colPivHouseholderQr().solve(f);
  return (f - B * c).norm() / f.norm();
}

// Mean angle (degrees, in [0°, 45°]) between the principal directions of the fitted Hessians and
// the frames' u axes, weighted by the Hessian's anisotropy (where it has no direction, none counts).
double mean_principal_angle(const SQ::Discrete_operators& ops, const Eigen::VectorXd& f)
{
  const Eigen::VectorXd uu = ops.taylor.Q_uu * f, uv = ops.taylor.Q_uv * f, vv = ops.taylor.Q_vv * f;
  double sum = 0, weight = 0;
  for(Eigen::Index i = 0; i < f.size(); ++i)
  {
    const double a = std::hypot(uu[i] - vv[i], 2 * uv[i]);
    double angle = 0.5 * std::atan2(2 * uv[i], uu[i] - vv[i]);   // of a principal direction
    angle = std::fmod(std::abs(angle), pi / 2);
    if(angle > pi / 4) angle = pi / 2 - angle;
    sum += a * angle;
    weight += a;
  }
  return sum / weight * 180 / pi;
}

// The surface of the cube [−1,1]³, an n × n grid of squares per side, each split by a diagonal.
Mesh cube_mesh(int n)
{
  std::vector<Point> P;
  std::vector<std::array<std::size_t, 3>> T;
  std::map<std::array<int, 3>, std::size_t> index;
  auto id = [&](std::array<int, 3> c) {
    auto it = index.find(c);
    if(it != index.end()) return it->second;
    P.emplace_back(2. * c[0] / n - 1, 2. * c[1] / n - 1, 2. * c[2] / n - 1);
    return index[c] = P.size() - 1;
  };
  for(int axis = 0; axis < 3; ++axis)
    for(int side = 0; side < 2; ++side)
      for(int i = 0; i < n; ++i)
        for(int j = 0; j < n; ++j)
        {
          auto corner = [&](int a, int b) {
            std::array<int, 3> c;
            c[axis] = side * n;
            c[(axis + 1) % 3] = a;
            c[(axis + 2) % 3] = b;
            return id(c);
          };
          const std::size_t p = corner(i, j), q = corner(i + 1, j), r = corner(i + 1, j + 1), s = corner(i, j + 1);
          if(side == 1) { T.push_back({p, q, r}); T.push_back({p, r, s}); }   // outward normals
          else { T.push_back({p, r, q}); T.push_back({p, s, r}); }
        }
  return from_soup(P, T);
}

// Share of a feature line covered by arcs of the complex of f running along it: the pieces of
// separatrices (vertex paths, or face paths through the face centroids) whose both ends are
// within `tolerance` of the line, projected on it (`chart` maps a point to its abscissa along the
// line and its distance to it; the abscissa is periodic of `period`, the line's length).
template <class Chart>
double covered_share(const Mesh& m, const Eigen::VectorXd& f, std::size_t target_saddles, Chart chart, double tolerance,
                     double period)
{
  SQ::Morse_smale_complex<Mesh> msc(m, f);
  msc.simplify(1.0, target_saddles);
  std::vector<std::pair<double, double>> pieces;
  for(const auto& s : msc.separatrices())
  {
    std::vector<Point> path;
    for(std::size_t c : s.cells)
    {
      if(!s.ascending) { path.push_back(m.point(Vertex(static_cast<Mesh::size_type>(c)))); continue; }
      double x = 0, y = 0, z = 0;
      for(auto v : CGAL::vertices_around_face(m.halfedge(Mesh::Face_index(static_cast<Mesh::size_type>(c))), m))
      { x += m.point(v).x() / 3; y += m.point(v).y() / 3; z += m.point(v).z() / 3; }
      path.emplace_back(x, y, z);
    }
    for(std::size_t k = 0; k + 1 < path.size(); ++k)
    {
      const auto [s0, d0] = chart(path[k]);
      const auto [s1, d1] = chart(path[k + 1]);
      if(d0 > tolerance || d1 > tolerance || std::abs(s1 - s0) > 0.5 * period) continue;
      pieces.emplace_back(std::min(s0, s1), std::max(s0, s1));
    }
  }
  std::sort(pieces.begin(), pieces.end());
  double covered = 0, lo = -1e300, hi = -1e300;
  for(const auto& [a, b] : pieces)
  {
    if(a > hi) { covered += hi - lo; lo = a; hi = b; }
    else hi = std::max(hi, b);
  }
  covered += hi - lo;
  return covered / period;
}

} // namespace

BOOST_AUTO_TEST_SUITE(constrained_eigenproblem)

BOOST_AUTO_TEST_CASE(assembly_is_eigens_expression_bit_for_bit)
{
  // A = L·R + w1·G1ᵀG1 + w2·G2ᵀG2 on random sparse factors (entries in one term only, rows of G
  // empty, explicit zeros): the same pattern and the same doubles as Eigen's expression, so the
  // factorization and the outputs do not change with the faster assembly
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(-1., 1.);
  std::uniform_int_distribution<int> index(0, 59);
  typedef Eigen::SparseMatrix<double> M;
  typedef Eigen::SparseMatrix<double, Eigen::RowMajor> RM;
  auto random_matrix = [&](int per_column, bool zeros) {
    std::vector<Eigen::Triplet<double>> t;
    for(int j = 0; j < 60; ++j)
      for(int k = 0; k < per_column; ++k) t.emplace_back(index(rng), j, zeros && k == 0 ? 0. : value(rng));
    M m(60, 60);
    m.setFromTriplets(t.begin(), t.end());
    return m;
  };
  const M L = random_matrix(3, true), R = random_matrix(4, false);
  RM G1 = random_matrix(5, false), G2 = random_matrix(2, true);
  G2.prune([](Eigen::Index r, Eigen::Index, double) { return r % 3 != 0; });   // some rows empty
  G1.makeCompressed();
  G2.makeCompressed();
  const double w1 = 0.3, w2 = 1.7;
  M expected = L * R;
  expected += w1 * M(M(M(G1).transpose()) * M(G1));
  expected += w2 * M(M(M(G2).transpose()) * M(G2));
  expected.makeCompressed();
  const M A = SQ::internal::product_plus_grams(L, R, {{w1, &G1}, {w2, &G2}});
  BOOST_TEST_REQUIRE(A.nonZeros() == expected.nonZeros());
  BOOST_TEST(std::equal(A.outerIndexPtr(), A.outerIndexPtr() + 61, expected.outerIndexPtr()));
  BOOST_TEST(std::equal(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros(), expected.innerIndexPtr()));
  std::size_t differing = 0;
  for(Eigen::Index k = 0; k < A.nonZeros(); ++k) differing += A.valuePtr()[k] != expected.valuePtr()[k];
  BOOST_TEST(differing == 0u);
  // without Gram terms: the product alone
  const M P = SQ::internal::product_plus_grams(L, R, {});
  BOOST_TEST((P - M(L * R)).norm() == 0.);
  // the lower triangle alone (for the solvers that read no more): the same entries, bit for bit
  const M lower = SQ::internal::product_plus_grams(L, R, {{w1, &G1}, {w2, &G2}}, true);
  const M expected_lower = expected.triangularView<Eigen::Lower>();
  BOOST_TEST_REQUIRE(lower.nonZeros() == expected_lower.nonZeros());
  BOOST_TEST(lower.nonZeros() < expected.nonZeros());
  BOOST_TEST(std::equal(lower.outerIndexPtr(), lower.outerIndexPtr() + 61, expected_lower.outerIndexPtr()));
  BOOST_TEST(std::equal(lower.innerIndexPtr(), lower.innerIndexPtr() + lower.nonZeros(), expected_lower.innerIndexPtr()));
  BOOST_TEST(std::equal(lower.valuePtr(), lower.valuePtr() + lower.nonZeros(), expected_lower.valuePtr()));
  // which solvers get the lower triangle only
  static_assert(SQ::internal::Reads_lower_triangle<SQ::Eigen_sparse_linear_solver>::value);
#ifdef CGAL_SQ_USE_CHOLMOD
  static_assert(SQ::internal::Reads_lower_triangle<SQ::Cholmod_sparse_linear_solver>::value);
#endif
  static_assert(!SQ::internal::Reads_lower_triangle<
                CGAL::Eigen_solver_traits<Eigen::ConjugateGradient<M, Eigen::Lower | Eigen::Upper>>>::value);
  static_assert(!SQ::internal::Reads_lower_triangle<
                CGAL::Eigen_solver_traits<Eigen::SimplicialLDLT<M, Eigen::Upper>>>::value);
}

BOOST_AUTO_TEST_CASE(any_triangle_the_solver_reads)
{
  // CHOLMOD (the default) gets A's lower triangle alone; a solver reading its upper triangle gets
  // the whole matrix: the same minimum either way (the sphere's l = 3 space twisted by a field)
  const Mesh m = unit_sphere(3);
  std::vector<Vector> dirs(m.number_of_vertices());
  for(auto v : m.vertices()) dirs[v] = Vector(-m.point(v).y(), m.point(v).x(), 0.3);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m, SQP::direction_map(CGAL::make_property_map(dirs)));
  const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 16, 0.);
  SQ::Constrained_eigenproblem_options o;
  o.orientation_weight = 2.;
  const Eigen::VectorXd start = band.vectors.col(10);
  const SQ::Constrained_eigenfunction lower = SQ::solve_constrained_eigenproblem(ops, 12., start, o);
  typedef CGAL::Eigen_solver_traits<Eigen::SimplicialLDLT<CGAL::Eigen_sparse_matrix<double>::EigenType, Eigen::Upper>> Upper_solver;
  const SQ::Constrained_eigenfunction upper =
    SQ::solve_constrained_eigenproblem(ops, 12., start, o, SQP::sparse_linear_solver(Upper_solver()));
  BOOST_TEST(lower.converged);
  BOOST_TEST(upper.converged);
  BOOST_TEST(lower.orientation_energy > 0.);
  BOOST_TEST(std::abs(lower.mu - upper.mu) <= 1e-6 * std::abs(lower.mu), lower.mu << " vs " << upper.mu);
}

BOOST_AUTO_TEST_CASE(residual_identity_and_plain_inverse_iteration)
{
  // T3.1: ‖L̂ φ_i‖² = (λ − λ_i)² for D-normalised eigenpairs; T3.2: without penalties the iteration
  // converges into the eigenspace nearest λ (the sphere's l = 2 space, μ ≈ 6, for λ = 8 < 9)
  const Mesh m = unit_sphere(3);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 16, 0.);
  for(std::size_t i = 1; i < band.size(); ++i)
  {
    const double li = band.values[Eigen::Index(i)];
    const double r = SQ::spectral_residual(ops, 8., band.vectors.col(Eigen::Index(i)));
    // (the band is accurate to its solver tolerance, ~1e−8 relative)
    BOOST_TEST(std::abs(r - (8. - li) * (8. - li)) <= 1e-6 * (1. + (8. - li) * (8. - li)));
  }
  BOOST_TEST_REQUIRE(std::abs(band.values[4] - 6.) < 0.1);
  BOOST_TEST_REQUIRE(std::abs(band.values[9] - 12.) < 0.3);
  std::mt19937 rng(3);
  Eigen::VectorXd start = random_field(m, rng, 8);
  SQ::Constrained_eigenproblem_options o;
  o.orientation_weight = 0;
  o.alignment_weight = 0;
  o.max_iterations = 200;
  const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, 8., start, o);
  BOOST_TEST(R.converged);
  BOOST_TEST(std::abs(R.f.cwiseProduct(ops.D).dot(R.f) - 1.) < 1e-12);
  const Eigen::MatrixXd l2 = band.vectors.middleCols(4, 5);
  const Eigen::VectorXd inside = l2 * (l2.transpose() * ops.D.asDiagonal() * R.f);
  BOOST_TEST((R.f - inside).cwiseProduct(ops.D.cwiseSqrt()).norm() < 1e-5);
  BOOST_TEST(std::abs(R.residual_energy - (8. - band.values[5]) * (8. - band.values[5])) < 0.05);
  // the rate is ((8 − 6)/(8 − 12))² = ¼: 1e−7 within ~15 steps
  BOOST_TEST(R.iterations <= 25u);
}

BOOST_AUTO_TEST_CASE(orientation_on_the_flat_torus)
{
  // T3.3: λ = 25, d = e_x, primal frames. cos5x, sin5x, cos5y, sin5y have f_xy ≡ 0; the (3,4)
  // and (4,3) modes of the same cluster do not. From a mix of the whole cluster the solution lies
  // in the span of the first four, and its complex's arcs are axis-parallel.
  const int N = 64;
  const double h = 2 * pi / N;
  const SQ::Discrete_operators ops = flat_torus_with_direction(N, 0.);
  std::vector<Eigen::VectorXd> modes;
  std::vector<std::pair<int, int>> ab = {{5, 0}, {0, 5}, {3, 4}, {4, 3}};
  for(auto [a, b] : ab)
    for(int phase = 0; phase < 4; ++phase)
    {
      Eigen::VectorXd f(N * N);
      for(int v = 0; v < N * N; ++v)
      {
        const double x = (v % N) * h, y = (v / N) * h;
        f[v] = ((phase & 1) ? std::sin(a * x) : std::cos(a * x)) * ((phase & 2) ? std::sin(b * y) : std::cos(b * y));
      }
      if(f.norm() > 1e-6) modes.push_back(f);
    }
  BOOST_TEST_REQUIRE(modes.size() == 12u);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0., 1.);
  Eigen::VectorXd start = Eigen::VectorXd::Zero(N * N);
  for(const auto& f : modes) start += g(rng) * f;
  Eigen::MatrixXd B(N * N, 4);
  // modes 0–3 are cos5x, sin5x, cos5y, sin5y (the phases with sin(0·t) vanish)
  for(int k = 0; k < 4; ++k) B.col(k) = modes[static_cast<std::size_t>(k)];
  SQ::Constrained_eigenproblem_options o;
  o.frame_rotation = 0.;
  const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, 25., start, o);
  BOOST_TEST(R.converged);
  BOOST_TEST(R.iterations <= 50u);
  BOOST_TEST(outside_span(B, R.f) < 0.01, "outside " << outside_span(B, R.f));
  BOOST_TEST(outside_span(B, start) > 0.5);   // the start was not already there
  BOOST_TEST(R.orientation_energy < 1e-6 * (ops.taylor.Q_uv * start).squaredNorm());

  // its complex: every arc runs from its saddle to its extremum along an axis (chord within 5°)
  const Mesh m = flat_torus(N, N, h);
  SQ::Morse_smale_complex<Mesh> msc(m, R.f);
  msc.simplify(1e-3, 0);
  BOOST_TEST_REQUIRE(!msc.separatrices().empty());
  std::size_t off_axis = 0;
  for(const auto& s : msc.separatrices())
  {
    if(s.ascending || s.cells.size() < 2) continue;
    const int a = static_cast<int>(s.cells.front()), b = static_cast<int>(s.cells.back());
    int dx = b % N - a % N, dy = b / N - a / N;
    dx = (dx + 3 * N / 2) % N - N / 2;
    dy = (dy + 3 * N / 2) % N - N / 2;
    const double angle = std::atan2(std::abs(double(dy)), std::abs(double(dx))) * 180 / pi;
    if(std::min(angle, 90 - angle) > 5 + 180 / pi * std::atan(1. / std::max(1., std::hypot(dx, dy)))) ++off_axis;
  }
  BOOST_TEST(off_axis == 0u);
}

BOOST_AUTO_TEST_CASE(quasi_dual_orientation_on_the_flat_torus)
{
  // quasi-dual frames (d turned by π/4): c_u'v' = ½(c_vv − c_uu) vanishes on the products of the
  // (5,5) space (squares whose quasi-dual edges follow d = e_x), not on (1,7) or (7,1): from a mix
  // of the λ = 50 cluster the solution lies in the (5,5) space, and its complex is the product's
  // 2·5 × 2·5 pattern of 100 saddles
  const int N = 64;
  const double h = 2 * pi / N;
  const SQ::Discrete_operators ops = flat_torus_with_direction(N, 0.);
  Eigen::VectorXd start(N * N);
  Eigen::MatrixXd B(N * N, 4);
  for(int v = 0; v < N * N; ++v)
  {
    const double x = (v % N) * h, y = (v / N) * h;
    start[v] = std::cos(5 * x) * std::cos(5 * y + 0.3) + std::cos(x) * std::cos(7 * y) + 0.7 * std::cos(7 * x + 1) * std::cos(y);
    B(v, 0) = std::cos(5 * x) * std::cos(5 * y);
    B(v, 1) = std::cos(5 * x) * std::sin(5 * y);
    B(v, 2) = std::sin(5 * x) * std::cos(5 * y);
    B(v, 3) = std::sin(5 * x) * std::sin(5 * y);
  }
  SQ::Constrained_eigenproblem_options o;
  o.frame_rotation = pi / 4;
  const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, 50., start, o);
  BOOST_TEST(R.converged);
  BOOST_TEST(outside_span(B, R.f) < 1e-6, "outside " << outside_span(B, R.f));
  BOOST_TEST(outside_span(B, start) > 0.5);
  const Mesh m = flat_torus(N, N, h);
  const SQ::Morse_smale_complex<Mesh> msc(m, R.f);
  BOOST_TEST(msc.saddles().size() == 100u);
  BOOST_TEST(msc.number_of_maxima() + msc.number_of_minima() == 100u);
}

BOOST_AUTO_TEST_CASE(stripes_are_two_perpendicular_waves)
{
  // quasi-dual frames at θ = atan2(4, 3) − 45° (8.13°): the stripe fields vary along u' = θ + 45°
  // and v', i.e. they are the waves k = (3, 4) and (−4, 3) of the λ = 25 cluster, exact
  // eigenfunctions with no gradient across their frame; their sum cos a + cos b has
  // det(k1, k2) = 25 maxima, 25 minima and 50 saddles on [0, 2π)²
  const int N = 64;
  const double h = 2 * pi / N;
  const SQ::Discrete_operators ops = flat_torus_with_direction(N, std::atan2(4., 3.) - pi / 4);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0., 1.);
  Eigen::VectorXd start = Eigen::VectorXd::Zero(N * N);
  for(auto [a, b] : std::vector<std::pair<int, int>>{{5, 0}, {0, 5}, {3, 4}, {4, 3}, {3, -4}, {4, -3}})
  {
    const double p = g(rng), c = g(rng) * ((a == 3 && b == 4) || (a == 4 && b == -3) ? 0.3 : 1.);   // the two waves weak
    for(int v = 0; v < N * N; ++v) start[v] += c * std::cos(a * (v % N) * h + b * (v / N) * h + p);
  }
  auto wave_pair = [&](int a, int b) {
    Eigen::MatrixXd B(N * N, 2);
    for(int v = 0; v < N * N; ++v)
    {
      const double t = a * (v % N) * h + b * (v / N) * h;
      B(v, 0) = std::cos(t);
      B(v, 1) = std::sin(t);
    }
    return B;
  };
  const Eigen::MatrixXd K1 = wave_pair(3, 4), K2 = wave_pair(-4, 3);
  Eigen::MatrixXd both(N * N, 4);
  both << K1, K2;
  SQ::Constrained_eigenproblem_options o;
  o.frame_rotation = pi / 4;
  o.stripes = true;
  const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, 25., start, o);
  BOOST_TEST(R.converged);
  BOOST_TEST_REQUIRE(R.stripe_u.size() == N * N);
  BOOST_TEST(outside_span(K1, R.stripe_u) < 0.01, "u stripes outside (3,4): " << outside_span(K1, R.stripe_u));
  BOOST_TEST(outside_span(K2, R.stripe_v) < 0.01, "v stripes outside (-4,3): " << outside_span(K2, R.stripe_v));
  BOOST_TEST(outside_span(both, R.f) < 0.01);
  BOOST_TEST(outside_span(both, start) > 0.5);   // the start was not there
  // both waves, equally strong
  for(const Eigen::MatrixXd* B : {&K1, &K2})
  {
    const double share = 1 - std::pow(outside_span(*B, R.f), 2);
    BOOST_TEST(std::abs(share - 0.5) < 0.05, "share of one wave " << share);
  }
  const Mesh m = flat_torus(N, N, h);
  const SQ::Morse_smale_complex<Mesh> msc(m, R.f);
  BOOST_TEST(msc.saddles().size() == 50u);
  BOOST_TEST(msc.number_of_maxima() == 25u);
  BOOST_TEST(msc.number_of_minima() == 25u);
}

BOOST_AUTO_TEST_CASE(direction_sizing_flattens_a_torus_of_revolution)
{
  // the metric ρ²(dφ² + ds²) of a torus of revolution is flat once divided by ρ²: the field's
  // sizing is h ∝ ρ for any field at a constant angle to the parallels (no singularity)
  const Mesh m = torus(96, 40, 1., 0.4);
  for(double turn : {0., 20., 45.})
  {
    const double c = std::cos(turn * pi / 180), s = std::sin(turn * pi / 180);
    std::vector<Vector> field;
    std::vector<double> rho;
    for(auto v : m.vertices())
    {
      const Point& p = m.point(v);
      const double r = std::hypot(p.x(), p.y());
      const Vector parallel(-p.y() / r, p.x() / r, 0.);
      const Vector normal(p.x() - p.x() / r, p.y() - p.y() / r, p.z());   // from the core circle (R = 1)
      const Vector meridian = CGAL::cross_product(normal, parallel);
      field.push_back(c * parallel + s * meridian / std::sqrt(meridian.squared_length()));
      rho.push_back(r);
    }
    std::vector<double> h(m.number_of_vertices(), 0.);
    const SQ::Direction_sizing_report S =
      SQ::compute_direction_sizing(m, CGAL::make_property_map(field), CGAL::make_property_map(h));
    BOOST_TEST(S.singular_faces == 0u, turn << "°");
    double lo = 1e300, hi = 0;
    for(std::size_t i = 0; i < h.size(); ++i)
    {
      lo = std::min(lo, h[i] / rho[i]);
      hi = std::max(hi, h[i] / rho[i]);
    }
    BOOST_TEST(hi / lo < 1.03, turn << "°: h/ρ from " << lo << " to " << hi);
    BOOST_TEST(S.largest / S.smallest > 2.2);   // ρ from 0.6 to 1.4
  }
  // on a plane, one size; on a sphere the automatic field's eight cones are found (4χ quarters)
  const Mesh square = planar_grid(20, 20);
  std::vector<Vector> ex(square.number_of_vertices(), Vector(1, 0, 0));
  std::vector<double> h(square.number_of_vertices(), 0.);
  const SQ::Direction_sizing_report P = SQ::compute_direction_sizing(square, CGAL::make_property_map(ex), CGAL::make_property_map(h));
  BOOST_TEST(P.largest / P.smallest < 1 + 1e-9);
  const Mesh ball = unit_sphere(3);
  const SQ::Direction_field F = SQ::compute_direction_field(ball);
  Mesh copy = ball;
  auto d = copy.add_property_map<Vertex, Vector>("v:d", Vector(0, 0, 0)).first;
  SQ::direction_field_vectors(copy, F, d);
  std::vector<double> hs(ball.number_of_vertices(), 0.);
  const SQ::Direction_sizing_report B = SQ::compute_direction_sizing(copy, d, CGAL::make_property_map(hs));
  BOOST_TEST(B.total_index_quarters == 8);
  BOOST_TEST(B.singular_faces == std::size_t(F.number_of_singularities));
  BOOST_TEST(B.smallest >= 0.25);
  BOOST_TEST(B.largest <= 4.);
  // a fixed vector's tangent part vanishes at the poles: two singular vertices, not faces
  std::vector<Vector> ez(ball.number_of_vertices(), Vector(0, 0, 1));
  const SQ::Direction_sizing_report Z = SQ::compute_direction_sizing(ball, CGAL::make_property_map(ez), CGAL::make_property_map(hs));
  BOOST_TEST(Z.singular_vertices == 2u);
  BOOST_TEST(Z.singular_faces == 0u);
}

BOOST_AUTO_TEST_CASE(orientation_angle_decreases_with_the_weight)
{
  // H08 Figure 9 / T3.4: with d at 20° and 45° no eigenfunction of λ = 25 is oriented; the mean
  // angle between Hessian principal directions and d decreases as w1 grows, the residual grows
  const int N = 48;
  for(double theta_deg : {20., 45.})
  {
    const SQ::Discrete_operators ops = flat_torus_with_direction(N, theta_deg * pi / 180);
    std::mt19937 rng(11);
    std::normal_distribution<double> g(0., 1.);
    const double h = 2 * pi / N;
    Eigen::VectorXd start = Eigen::VectorXd::Zero(N * N);
    for(auto [a, b] : std::vector<std::pair<int, int>>{{5, 0}, {0, 5}, {3, 4}, {4, 3}})
    {
      const double p = g(rng), q = g(rng), c = g(rng);
      for(int v = 0; v < N * N; ++v) start[v] += c * std::cos(a * (v % N) * h + p) * std::cos(b * (v / N) * h + q);
    }
    double last_angle = 90, last_residual = -1;
    for(double w1 : {0.02, 0.1, 0.5, 2., 8.})
    {
      SQ::Constrained_eigenproblem_options o;
      o.orientation_weight = w1;
      o.max_iterations = 400;
      const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, 25., start, o);
      const double angle = mean_principal_angle(ops, R.f);
      BOOST_TEST(angle < last_angle + 1e-9, theta_deg << "° w1 " << w1 << ": " << angle << " after " << last_angle);
      BOOST_TEST(R.residual_energy > last_residual - 1e-9);
      last_angle = angle;
      last_residual = R.residual_energy;
    }
    BOOST_TEST(last_angle < 10., theta_deg << "°: " << last_angle);
  }
}

BOOST_AUTO_TEST_CASE(lanczos_takes_over_when_slow)
{
  // the Lanczos variant, taking over after 20 block iterations, reaches the minimum the block
  // iteration reaches on its own, in fewer steps (the same objective fᵀAf; the field itself may be
  // another of the minimum's phase-shifted copies: on a flat torus the minimum is degenerate)
  const int N = 48;
  const SQ::Discrete_operators ops = flat_torus_with_direction(N, 20 * pi / 180);
  const double h = 2 * pi / N;
  Eigen::VectorXd start = Eigen::VectorXd::Zero(N * N);
  for(auto [a, b] : std::vector<std::pair<int, int>>{{5, 0}, {0, 5}, {3, 4}, {4, 3}})
    for(int v = 0; v < N * N; ++v) start[v] += std::cos(a * (v % N) * h + 0.3 * a) * std::cos(b * (v / N) * h + 0.7 * b);
  SQ::Constrained_eigenproblem_options o;
  o.orientation_weight = 2.;
  o.max_iterations = 400;
  o.lanczos_after = 0;
  const SQ::Constrained_eigenfunction slow = SQ::solve_constrained_eigenproblem(ops, 25., start, o);
  BOOST_TEST_REQUIRE(slow.converged);
  BOOST_TEST_REQUIRE(slow.iterations > 20u, slow.iterations << " block iterations: not a slow case");
  BOOST_TEST(!slow.lanczos);
  o.lanczos_after = 20;
  const SQ::Constrained_eigenfunction fast = SQ::solve_constrained_eigenproblem(ops, 25., start, o);
  BOOST_TEST(fast.converged);
  BOOST_TEST(fast.lanczos);
  BOOST_TEST(fast.iterations < slow.iterations, fast.iterations << " vs " << slow.iterations);
  BOOST_TEST(std::abs(fast.mu - slow.mu) <= 1e-6 * std::abs(slow.mu), fast.mu << " vs " << slow.mu);
  BOOST_TEST(std::abs(fast.f.cwiseProduct(ops.D).dot(fast.f) - 1.) < 1e-12);
}

BOOST_AUTO_TEST_CASE(node_constraints_make_critical_points)
{
  // eq. 16: c_u = c_v = 0 at chosen vertices as hard constraints; the PL field is critical there
  const Mesh m = unit_sphere(4);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 6, 40.);
  SQ::Constrained_eigenproblem_options o;
  o.orientation_weight = 0;
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> pick(0, m.number_of_vertices() - 1);
  for(int k = 0; k < 5; ++k) o.node_vertices.push_back(pick(rng));
  o.node_vertices.push_back(o.node_vertices.front());   // a repeated vertex: dependent rows, dropped
  const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, band.values[0], band.vectors.col(0), o);
  BOOST_TEST(R.converged);
  BOOST_TEST(R.node_constraints == 12u);
  BOOST_TEST(R.dependent_node_constraints == 2u);
  const Eigen::VectorXd cu = ops.taylor.Q_u * R.f, cv = ops.taylor.Q_v * R.f;
  const double typical = std::sqrt((cu.squaredNorm() + cv.squaredNorm()) / double(cu.size()));
  SQ::Morse_smale_complex<Mesh> msc(m, R.f);
  for(std::size_t v : o.node_vertices)
  {
    BOOST_TEST(std::hypot(cu[Eigen::Index(v)], cv[Eigen::Index(v)]) < 1e-8 * typical);
    BOOST_TEST(msc.type(v) != SQ::Critical_point_type::regular, "vertex " << v);
  }
  // and the field is still close to the eigenspace
  BOOST_TEST(R.residual_energy < 0.05 * band.values[0] * band.values[0]);
}

BOOST_AUTO_TEST_CASE(alignment_on_a_square_and_a_torus)
{
  // A feature line far from every symmetry axis of the eigenfunctions near λ: with alignment
  // rows on it the complex of the solution has arcs running along it (≥ 95 % of its length,
  // against little without), and E_align falls as w2 grows.
  auto check = [](const Mesh& m, const SQ::Discrete_operators& ops, double lambda, const SQ::Feature_alignment& line,
                  const Eigen::VectorXd& start, std::size_t saddles, auto chart, double tolerance, double period,
                  const char* what) {
    double last = std::numeric_limits<double>::infinity();
    for(double w2 : {0., 0.25, 1., 4.})
    {
      SQ::Constrained_eigenproblem_options o;
      o.alignment = line;
      o.alignment_weight = w2;
      const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, lambda, start, o);
      SQ::Constrained_eigenproblem_options probe = o;
      probe.alignment_weight = 1;
      const double e_align = (SQ::internal::penalty_rows(ops, lambda, probe).align * R.f).squaredNorm();
      const double covered = period > 0 ? covered_share(m, R.f, saddles, chart, tolerance, period) : 0.;
      BOOST_TEST_MESSAGE(what << " w2 " << w2 << ": E_align " << e_align << " residual " << R.residual_energy << " iterations "
                              << R.iterations << " covered " << covered);
      BOOST_TEST(R.converged);
      BOOST_TEST(R.iterations <= 50u);
      BOOST_TEST(e_align <= last * (1 + 1e-9) + 1e-12, what << " w2 " << w2);
      last = e_align;
      if(period > 0 && w2 == 0.) BOOST_TEST(covered < 0.5, what << " unaligned already covers " << covered);
      if(period > 0 && w2 == 1.) BOOST_TEST(covered >= 0.95, what << " aligned covers " << covered);
    }
  };
  {
    // flat torus [0,2π)², d = e_x, primal frames, λ = 25: from cos5x + cos5y (+ a (3,4) mode) whose
    // horizontal axes are y = kπ/5, the circle y = π/15 off them; cos5x + ½cos5(y − π/15) is as
    // good an eigenfunction, so aligning is a pure phase shift (H08 §3.5). (At y = π/10, where
    // cos5y has no aligned part, only cos5x would be left: symmetric about every horizontal line.)
    const int N = 60;
    const double h = 2 * pi / N;
    const SQ::Discrete_operators ops = flat_torus_with_direction(N, 0.);
    const Mesh m = flat_torus(N, N, h);
    SQ::Feature_alignment line;
    for(int i = 0; i < N; ++i)
    {
      const std::size_t v = std::size_t(2 * N + i);   // row j = 2: y = 2h = π/15
      line.vertices.push_back(v);
      line.tangent_angle.push_back(ops.frame_angle[Eigen::Index(v)]);   // the frames are along e_x
      line.weight.push_back(h);
    }
    Eigen::VectorXd start(N * N);
    for(int v = 0; v < N * N; ++v)
    {
      const double x = (v % N) * h, y = (v / N) * h;
      start[v] = std::cos(5 * x) + std::cos(5 * y) + 0.3 * std::cos(3 * x) * std::cos(4 * y);
    }
    check(m, ops, 25., line, start, 100, [&](const Point& p) { return std::make_pair(p.x(), std::abs(p.y() - 2 * h)); },
          0.75 * h, 2 * pi, "flat torus");
  }
  {
    // torus of revolution, frames along the automatic field, the parallel circle at v = 2π·7/40:
    // E_align falls as w2 grows, but the eigenfunctions cos(ku)φ(v) have no free phase in v, and
    // the arcs stay off the circle (E_align 482 → 58 at w2 = 1, arcs along 11–19 % of it)
    const int nu = 96, nv = 40;
    const double R = 1, r = 0.4, v0 = 2 * pi * 7 / nv;
    Mesh m = torus(nu, nv, R, r);
    SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
    SQ::orient_frames(ops, SQ::compute_direction_field(m).angle);
    auto ecm = m.add_property_map<Mesh::Edge_index, bool>("e:f", false).first;
    auto v_of = [&](const Point& p) { return std::atan2(p.z(), std::hypot(p.x(), p.y()) - R); };
    for(auto e : m.edges())
      ecm[e] = std::abs(v_of(m.point(m.vertex(e, 0))) - v0) < 1e-6 && std::abs(v_of(m.point(m.vertex(e, 1))) - v0) < 1e-6;
    const SQ::Feature_lines L = SQ::chain_feature_lines(m, ecm);
    BOOST_TEST_REQUIRE(L.polylines.size() == 1u);
    const SQ::Feature_alignment line = SQ::feature_alignment(m, L);
    BOOST_TEST_REQUIRE(line.size() == std::size_t(nu));
    const double lambda = SQ::eigenvalue_for_patches(ops.total_area, 60);
    const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 4, lambda);
    check(m, ops, lambda, line, band.vectors.col(0), 60,
          [&](const Point& p) {
            double u = std::atan2(p.y(), p.x());
            if(u < 0) u += 2 * pi;
            double dv = std::abs(v_of(p) - v0);
            return std::make_pair(u, r * std::min(dv, 2 * pi - dv));
          },
          0.75 * 2 * pi * r / nv, 0., "torus");   // (no coverage claimed: see the note above)
  }
}

// The automatic field as frames, quasi-dual rotation, w1 = 0.5, w2 = 1 on the sharp edges:
// converged under the paper's rule within 50 iterations, and the field is better oriented.
void check_default_weights_converge(const std::string& name, Mesh m, std::size_t max_iterations = 50)
{
  {
    SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
    auto ecm = m.add_property_map<Mesh::Edge_index, bool>("e:f", false).first;
    const SQ::Feature_lines L = SQ::detect_feature_lines(m, 60., ecm);
    const SQ::Direction_field F = SQ::compute_direction_field(m, SQP::edge_is_constrained_map(ecm));
    SQ::orient_frames(ops, F.angle);
    const double lambda = SQ::eigenvalue_for_patches(ops.total_area, double(m.number_of_vertices()) / 9.);
    const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 8, lambda);
    SQ::Constrained_eigenproblem_options o;
    o.frame_rotation = pi / 4;
    o.orientation_weights = F.anisotropy;
    o.alignment = SQ::feature_alignment(m, L);
    const Eigen::Index nearest = [&] {
      Eigen::Index best = 0;
      for(Eigen::Index c = 1; c < band.values.size(); ++c)
        if(std::abs(band.values[c] - lambda) < std::abs(band.values[best] - lambda)) best = c;
      return best;
    }();
    const SQ::Constrained_eigenfunction R = SQ::solve_constrained_eigenproblem(ops, band.values[nearest], band.vectors.col(nearest), o);
    BOOST_TEST_MESSAGE(name << ": " << R.iterations << " iterations, E_orient " << R.orientation_energy << ", E_align "
                            << R.alignment_energy << ", residual " << R.residual_energy << ", " << R.seconds_factorization
                            << " + " << R.seconds_iteration << " s");
    BOOST_TEST(R.converged, name);
    BOOST_TEST(R.iterations <= max_iterations, name);
    const Eigen::VectorXd start = band.vectors.col(nearest);
    const double start_orient = (SQ::internal::penalty_rows(ops, band.values[nearest], o).orient * start).squaredNorm();
    BOOST_TEST(R.orientation_energy < start_orient, name << ": " << R.orientation_energy << " vs " << start_orient);
  }
}

BOOST_AUTO_TEST_CASE(real_meshes_converge_with_the_default_weights)
{
  for(const char* name : {"elephant", "fandisk"})
    check_default_weights_converge(name, read(CGAL::data_file_path(std::string("meshes/") + name + ".off")));
}

BOOST_AUTO_TEST_CASE(shared_data)
{
  const char* dir = std::getenv("SQ_SHARED_DATA_DIR");
  BOOST_TEST_REQUIRE(dir != nullptr);
  // (rocker-arm needs 61 block iterations; with the Lanczos variant taking over after 20, 23)
  for(const char* name : {"rocker-arm.off", "pegasus.off"})
    check_default_weights_converge(name, read(std::string(dir) + "/" + name), 50);
}

BOOST_AUTO_TEST_CASE(bad_input_is_named)
{
  const Mesh m = unit_sphere(2);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const Eigen::VectorXd f = Eigen::VectorXd::Ones(Eigen::Index(m.number_of_vertices()));
  SQ::Constrained_eigenproblem_options o;
  BOOST_CHECK_THROW(SQ::solve_constrained_eigenproblem(ops, -1., f, o), SQ::Invalid_input);
  BOOST_CHECK_THROW(SQ::solve_constrained_eigenproblem(ops, 1., Eigen::VectorXd::Ones(3), o), SQ::Invalid_input);
  o.orientation_weight = -1;
  BOOST_CHECK_THROW(SQ::solve_constrained_eigenproblem(ops, 1., f, o), SQ::Invalid_input);
  o.orientation_weight = 0.5;
  o.node_vertices = {m.number_of_vertices()};
  BOOST_CHECK_THROW(SQ::solve_constrained_eigenproblem(ops, 1., f, o), SQ::Invalid_input);
  o.node_vertices.clear();
  o.alignment.vertices = {0};
  BOOST_CHECK_THROW(SQ::solve_constrained_eigenproblem(ops, 1., f, o), SQ::Invalid_input);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(automatic_inputs)

BOOST_AUTO_TEST_CASE(direction_field_on_a_torus_of_revolution)
{
  // T7.1: principal directions are meridians and parallels; no singularity (χ = 0)
  const Mesh m = torus(96, 40, 1., 0.4);
  const SQ::Direction_field F = SQ::compute_direction_field(m);
  BOOST_TEST(F.number_of_singularities == 0u);
  BOOST_TEST(F.total_index_quarters == 0);
  Mesh copy = m;
  auto d = copy.add_property_map<Vertex, Vector>("v:d", Vector(0, 0, 0)).first;
  SQ::direction_field_vectors(copy, F, d);
  double worst = 0;
  for(auto v : copy.vertices())
  {
    const Point& p = copy.point(v);
    const Vector parallel(-p.y(), p.x(), 0.);
    const double c = std::abs(d[v] * parallel) / std::sqrt(parallel.squared_length() * d[v].squared_length());
    double angle = std::acos(std::min(1., c)) * 180 / pi;   // in [0°, 90°]
    angle = std::min(angle, 90 - angle);
    worst = std::max(worst, angle);
  }
  BOOST_TEST(worst < 5., "worst deviation from the parallels/meridians " << worst << "°");
}

BOOST_AUTO_TEST_CASE(direction_field_on_a_cube)
{
  // T7.2: 8 singularities of index +1/4, at the corners; the field follows the edges
  const Mesh m = cube_mesh(12);
  const SQ::Direction_field F = SQ::compute_direction_field(m);
  BOOST_TEST(F.total_index_quarters == 8);
  BOOST_TEST(F.number_of_singularities == 8u);
  for(auto f : m.faces())
  {
    if(F.face_index_quarters[f] == 0) continue;
    BOOST_TEST(F.face_index_quarters[f] == 1);
    // at a corner: every vertex of the face within two grid steps of one
    for(auto v : CGAL::vertices_around_face(m.halfedge(f), m))
    {
      const Point& p = m.point(v);
      BOOST_TEST(std::min({1 - std::abs(p.x()), 1 - std::abs(p.y()), 1 - std::abs(p.z())}) < 1e-9);
      int near = 0;
      for(double c : {p.x(), p.y(), p.z()}) near += (1 - std::abs(c)) <= 2. * 2. / 12 + 1e-9;
      BOOST_TEST(near == 3);
    }
  }
  // on a face, away from the corners, the cross is along the cube's axes
  Mesh copy = m;
  auto d = copy.add_property_map<Vertex, Vector>("v:d", Vector(0, 0, 0)).first;
  SQ::direction_field_vectors(copy, F, d);
  double worst = 0;
  for(auto v : copy.vertices())
  {
    const Point& p = copy.point(v);
    const double largest = std::max({std::abs(d[v].x()), std::abs(d[v].y()), std::abs(d[v].z())});
    if(std::abs(p.x()) > 0.5 && std::abs(p.y()) > 0.5 && std::abs(p.z()) > 0.5) continue;   // near a corner
    worst = std::max(worst, std::acos(std::min(1., largest / std::sqrt(d[v].squared_length()))) * 180 / pi);
  }
  BOOST_TEST(worst < 5., "worst deviation from the axes away from the corners " << worst << "°");
}

BOOST_AUTO_TEST_CASE(feature_lines_of_a_cube)
{
  // T7.3: detect_sharp_edges(60°) on a cube: 12 polylines between 8 corners of degree 3
  const Mesh m = cube_mesh(6);
  Mesh copy = m;
  auto ecm = copy.add_property_map<Mesh::Edge_index, bool>("e:feature", false).first;
  const SQ::Feature_lines L = SQ::detect_feature_lines(copy, 60., ecm);
  BOOST_TEST(L.polylines.size() == 12u);
  BOOST_TEST(L.corners.size() == 8u);
  for(std::size_t c : L.corners) BOOST_TEST(L.degree[c] == 3u);
  BOOST_TEST(L.number_of_edges == 12u * 6u);
  BOOST_TEST(std::abs(L.length - 24.) < 1e-9);
  for(const auto& pl : L.polylines) BOOST_TEST(pl.size() == 7u);
  // every degree-2 feature vertex gets an alignment row, along its edge
  const SQ::Feature_alignment A = SQ::feature_alignment(copy, L);
  BOOST_TEST(A.size() == 12u * 5u);
  BOOST_CHECK_THROW(SQ::detect_feature_lines(copy, 200., ecm), SQ::Invalid_input);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(selection)

BOOST_AUTO_TEST_CASE(saddle_counts_follow_the_target)
{
  // λ = 2π²P/A, the band near it, each candidate simplified to P: the chosen field's complex has
  // P saddles within ±15 % on a sphere and a torus, for P = 20, 100, 500
  const Mesh sphere = unit_sphere(5), ring = torus(160, 64, 1., 0.4);
  for(const Mesh* m : {&sphere, &ring})
  {
    const SQ::Discrete_operators ops = SQ::compute_discrete_operators(*m);
    for(double P : {20., 100., 500.})
    {
      const SQ::Eigenfunction_selection S = SQ::select_eigenfunction(*m, ops, P, 8);
      BOOST_TEST_REQUIRE(bool(S.atlas));
      const std::size_t saddles = S.candidates[S.chosen].saddles;
      BOOST_TEST(std::abs(double(saddles) - P) <= 0.15 * P, (m == &sphere ? "sphere" : "torus") << " P " << P << ": " << saddles);
      BOOST_TEST(S.within_tolerance);
      BOOST_TEST(S.atlas->number_of_quads() == saddles);
    }
  }
}

BOOST_AUTO_TEST_CASE(sizing_map_sets_the_density)
{
  // a sizing map of 0.5 on the upper half of the sphere: 4× the metric area there, so about 4×
  // the saddles per unit area (2.5–5.5× asked), in the simplified complex of the selection (the
  // eigenfunctions localize in the upper half: without the amplitude normalisation the lower half
  // keeps ~30 of 500 saddles)
  Mesh m = unit_sphere(5);
  auto size = m.add_property_map<Vertex, double>("v:size", 1.).first;
  for(auto v : m.vertices()) size[v] = m.point(v).z() > 0 ? 0.5 : 1.;
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m, SQP::sizing_map(size));
  const SQ::Eigenfunction_selection S = SQ::select_eigenfunction(m, ops, 500., 8);
  BOOST_TEST_REQUIRE(bool(S.atlas));
  // λ is set from the metric area Σ D_i (2.5 × the area here), so the eigenfunction itself has
  // about P saddles before any simplification (from the plain area: 2.5 P, most cancelled)
  const std::size_t raw = SQ::Morse_smale_complex<Mesh>(m, S.f).saddles().size();
  BOOST_TEST(std::abs(double(raw) - 500.) <= 0.25 * 500., "raw saddles " << raw);
  SQ::Morse_smale_complex<Mesh> msc(m, S.field);
  msc.simplify(1.0, S.candidates[S.chosen].saddles);
  std::size_t upper = 0, lower = 0;
  for(std::size_t e : msc.saddles())
  {
    const auto h = m.halfedge(Mesh::Edge_index(static_cast<Mesh::size_type>(e)));
    const double z = 0.5 * (m.point(m.source(h)).z() + m.point(m.target(h)).z());
    (z > 0 ? upper : lower) += 1;
  }
  BOOST_TEST_REQUIRE(upper + lower >= 400u);
  const double ratio = double(upper) / double(std::max<std::size_t>(lower, 1));
  BOOST_TEST(ratio >= 2.5);
  BOOST_TEST(ratio <= 5.5, "density ratio " << ratio << " (" << upper << " / " << lower << ")");
}

BOOST_AUTO_TEST_CASE(squares_win_over_rectangles)
{
  // flat torus [0,2π)², P = 100, λ ≈ 50: the band of 16 holds the (5,5) space (squares where its
  // basis is a product, E_square 2; mixtures like cos5x cos5y + sin5x sin5y are not), the (4,6)
  // space (rectangles, E_square 4/9 + 9/4 ≈ 2.69) and more, most with about 100 saddles: the
  // squares are chosen
  const int N = 80;
  Mesh m = flat_torus(N, N, 2 * pi / N);
  auto len = flat_torus_lengths(m, N, N, 2 * pi / N);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m, SQP::edge_length_map(len));
  const SQ::Eigenfunction_selection S = SQ::select_eigenfunction(m, ops, 100., 16, 1, SQP::edge_length_map(len));
  BOOST_TEST_REQUIRE(bool(S.atlas));
  BOOST_TEST(std::abs(S.e_square - 2.) < 0.1, "chosen E_square " << S.e_square);
  // a candidate within the size tolerance, not square, and valid (its atlas is built here when
  // the selection, which stops at the first valid one, did not)
  bool rectangles = false;
  for(const auto& a : S.alternatives)
    if(!rectangles && a.e_square > 2.5)
      rectangles = SQ::Quasi_dual_atlas(SQ::internal::simplified_complex(m, a.field, 100, SQP::edge_length_map(len)), 1).is_valid();
  // the chosen one was checked and is valid
  BOOST_TEST(S.candidates[S.chosen].checked);
  BOOST_TEST(S.candidates[S.chosen].valid);
  BOOST_TEST_MESSAGE("candidates:");
  for(const auto& c : S.candidates)
    BOOST_TEST_MESSAGE("  λ " << c.eigenvalue << " saddles " << c.saddles << " valid " << c.valid << " E " << c.e_square);
  BOOST_TEST(rectangles, "the band held no non-square candidate to choose against");
  BOOST_CHECK_THROW(SQ::select_eigenfunction(m, ops, -1., 8), SQ::Invalid_input);
}

BOOST_AUTO_TEST_SUITE_END()
