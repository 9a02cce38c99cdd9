// Stage 2 (first half): spectra of K φ = μ D φ with exactly known values, bands near interior
// shifts against a dense solve, the interval driver on multiple eigenvalues, and the solver
// traits models (eigen band and SPD solves).
#define BOOST_TEST_MODULE eigen_band
#include <boost/test/unit_test.hpp>


#include <CGAL/Spectral_quadrangulation/Solver_traits.h>
#include <CGAL/Spectral_quadrangulation/Spectra_eigen_solver_traits.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>

#include "test_meshes.h"
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/eigenfunction_selection.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;
using namespace sq_test;

namespace {

// μ(m,n) = (4/h²)[sin²(πm/nx) + sin²(πn/ny)] for the 5-point stencil on the flat torus
std::vector<double> flat_torus_spectrum(int nx, int ny, double h)
{
  std::vector<double> mu;
  for(int m = 0; m < nx; ++m)
    for(int n = 0; n < ny; ++n)
      mu.push_back(4. / (h * h) * (std::pow(std::sin(CGAL_PI * m / nx), 2) + std::pow(std::sin(CGAL_PI * n / ny), 2)));
  std::sort(mu.begin(), mu.end());
  return mu;
}

// first index after `i` whose value is clearly above mu[i] (the end of mu[i]'s cluster)
std::size_t cluster_end(const std::vector<double>& mu, std::size_t i)
{
  std::size_t j = i + 1;
  while(j < mu.size() && mu[j] - mu[i] <= 1e-9 * std::max(1., mu[i])) ++j;
  return j;
}

std::vector<std::size_t> multiplicities(const std::vector<double>& mu, double tol)
{
  std::vector<std::size_t> m;
  for(std::size_t i = 0; i < mu.size();)
  {
    std::size_t j = i + 1;
    while(j < mu.size() && mu[j] - mu[i] <= tol * std::max(1., mu[i])) ++j;
    m.push_back(j - i);
    i = j;
  }
  return m;
}

std::vector<double> to_vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

void check_band_quality(const SQ::Discrete_operators& ops, const SQ::Eigen_band& band)
{
  const Eigen::MatrixXd gram = band.vectors.transpose() * ops.D.asDiagonal() * band.vectors;
  BOOST_TEST((gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff() <= 1e-8);
  for(Eigen::Index c = 0; c < band.values.size(); ++c)
  {
    const Eigen::VectorXd r = ops.K * band.vectors.col(c) - band.values[c] * (ops.D.asDiagonal() * band.vectors.col(c));
    BOOST_TEST(r.norm() <= 1e-7 * (1. + std::abs(band.values[c])) * (ops.D.asDiagonal() * band.vectors.col(c)).norm());
  }
}

// the full spectrum by a dense solve of D^{-1/2} K D^{-1/2}
std::vector<double> dense_spectrum(const SQ::Discrete_operators& ops)
{
  const Eigen::VectorXd s = ops.D.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd C = s.asDiagonal() * Eigen::MatrixXd(ops.K) * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C, Eigen::EigenvaluesOnly);
  return to_vector(es.eigenvalues());
}

// a cut point in a clear gap of `mu` at or after index i
double clear_cut(const std::vector<double>& mu, std::size_t i)
{
  while(i + 1 < mu.size() && mu[i + 1] - mu[i] <= 1e-6 * mu[i]) ++i;
  return 0.5 * (mu[i] + mu[i + 1]);
}

} // namespace

BOOST_AUTO_TEST_SUITE(exact_spectra)

BOOST_AUTO_TEST_CASE(flat_torus_first_30)
{
  const int nx = 20, ny = 15;
  const double h = 0.1;
  const SQ::Discrete_operators ops = flat_torus_operators(nx, ny, h);
  const std::vector<double> exact = flat_torus_spectrum(nx, ny, h);
  const std::size_t count = cluster_end(exact, 29);   // the first 30, completed to a whole cluster
  BOOST_TEST_REQUIRE(count >= 30u);

  SQ::Default_eigen_solver_traits es;
  const SQ::Eigen_band band = SQ::eigenpairs_near(ops.K, ops.mass_matrix(), count, -1., es);
  const std::vector<double> mu = to_vector(band.values);
  BOOST_TEST_REQUIRE(mu.size() == count);
  for(std::size_t i = 0; i < count; ++i)
    BOOST_TEST(std::abs(mu[i] - exact[i]) <= 1e-8 * std::max(exact[i], 1.), "mu_" << i << " = " << mu[i] << " vs " << exact[i]);
  const std::vector<double> first(exact.begin(), exact.begin() + count);
  BOOST_TEST(multiplicities(mu, 1e-7) == multiplicities(first, 1e-7), boost::test_tools::per_element());
  check_band_quality(ops, band);
}

BOOST_AUTO_TEST_CASE(icosphere_spherical_harmonics)
{
  const Mesh m = unit_sphere(5);
  BOOST_TEST_REQUIRE(m.number_of_vertices() >= 10000u);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 25, -0.5);
  const std::vector<double> mu = to_vector(band.values);
  std::size_t i = 0;
  for(int l = 0; l <= 4; ++l)
    for(int k = 0; k < 2 * l + 1; ++k, ++i)
    {
      if(l == 0) BOOST_TEST(std::abs(mu[i]) <= 1e-8);
      else BOOST_TEST(mu[i] == double(l * (l + 1)), boost::test_tools::tolerance(0.01));
    }
  // multiplicities 1, 3, 5, 7, 9: within a level the spread is far below the gap to the next
  BOOST_TEST(multiplicities(mu, 0.02) == std::vector<std::size_t>({1, 3, 5, 7, 9}), boost::test_tools::per_element());
  check_band_quality(ops, band);
}

BOOST_AUTO_TEST_CASE(neumann_unit_square)
{
  const Mesh m = planar_grid(60, 60);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 10, -0.5);
  const double pi2 = CGAL_PI * CGAL_PI;
  const double expected[10] = {0, pi2, pi2, 2 * pi2, 4 * pi2, 4 * pi2, 5 * pi2, 5 * pi2, 8 * pi2, 9 * pi2};
  BOOST_TEST(std::abs(band.values[0]) <= 1e-8);
  for(int i = 1; i < 10; ++i)
    BOOST_TEST(band.values[i] == expected[i], boost::test_tools::tolerance(0.01));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(bands)

BOOST_AUTO_TEST_CASE(interior_shift_matches_dense_spectrum)
{
  const Mesh m = torus(40, 24);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const std::vector<double> all = dense_spectrum(ops);
  const double sigma = all[300] + 0.3 * (all[301] - all[300]);
  const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 16, sigma);
  std::vector<double> nearest = all;
  std::sort(nearest.begin(), nearest.end(), [&](double a, double b) { return std::abs(a - sigma) < std::abs(b - sigma); });
  nearest.resize(16);
  std::sort(nearest.begin(), nearest.end());
  for(std::size_t i = 0; i < 16; ++i)
    BOOST_TEST(std::abs(band.values[i] - nearest[i]) <= 1e-8 * sigma, "mu_" << i << " = " << band.values[i] << " vs " << nearest[i]);
  check_band_quality(ops, band);

  // every pair of an interval around it, by bands of 8: the dense slice, once each
  const double lo = clear_cut(all, 279), hi = clear_cut(all, 339);
  const SQ::Eigen_band slice = SQ::compute_eigenpairs_in_interval(ops, lo, hi, SQP::default_values(), 8);
  std::vector<double> expected;
  for(double x : all) if(x >= lo && x < hi) expected.push_back(x);
  BOOST_TEST_REQUIRE(slice.size() == expected.size());
  for(std::size_t i = 0; i < expected.size(); ++i)
    BOOST_TEST(std::abs(slice.values[i] - expected[i]) <= 1e-8 * hi);
  check_band_quality(ops, slice);
}

BOOST_AUTO_TEST_CASE(interval_driver_keeps_multiplicity)
{
  // square flat torus: eigenvalues of multiplicity 8 (modes (±m,±n) and (±n,±m)), larger than the bands
  const int nx = 16, ny = 16;
  const double h = 0.125;
  const SQ::Discrete_operators ops = flat_torus_operators(nx, ny, h);
  const std::vector<double> exact = flat_torus_spectrum(nx, ny, h);
  const std::vector<std::size_t> mult = multiplicities(exact, 1e-9);
  BOOST_TEST_REQUIRE(*std::max_element(mult.begin(), mult.begin() + 12) == 8u);

  const double lo = 0.5 * (exact[4] + exact[5]), hi = clear_cut(exact, 60);
  std::vector<double> expected;
  for(double x : exact) if(x >= lo && x < hi) expected.push_back(x);
  SQ::Default_eigen_solver_traits es;
  const SQ::Eigen_band band = SQ::eigenpairs_in_interval(ops.K, ops.mass_matrix(), lo, hi, es, 6);
  BOOST_TEST_REQUIRE(band.size() == expected.size());
  for(std::size_t i = 0; i < expected.size(); ++i)
    BOOST_TEST(std::abs(band.values[i] - expected[i]) <= 1e-8 * hi);
  BOOST_TEST(multiplicities(to_vector(band.values), 1e-7) == multiplicities(expected, 1e-7), boost::test_tools::per_element());
  check_band_quality(ops, band);   // D-orthonormal: no pair twice

  // from the bottom of the spectrum (the constant mode included, once)
  const SQ::Eigen_band low = SQ::eigenpairs_in_interval(ops.K, ops.mass_matrix(), 0., lo, es, 4);
  BOOST_TEST(low.size() == 5u);
  BOOST_TEST(std::abs(low.values[0]) <= 1e-8);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(solver_traits)

namespace {
struct Counting_traits : SQ::Default_eigen_solver_traits
{
  int* calls = nullptr;
  bool eigenpairs_near(const Matrix& A, const Matrix& B, std::size_t k, double s, Vector& v, Dense_matrix& V)
  {
    if(calls) ++*calls;
    return SQ::Default_eigen_solver_traits::eigenpairs_near(A, B, k, s, v, V);
  }
};
} // namespace

BOOST_AUTO_TEST_CASE(eigen_models_agree)
{
  const Mesh m = torus(36, 18);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const double sigma = 400.;
  SQ::Spectra_eigen_solver_traits<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>> eigen_ldlt;
  SQ::Spectra_eigen_solver_traits<Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>>> eigen_lu;
  // Cholesky cannot factor the indefinite K − σD: this model must fall back on LU
  SQ::Spectra_eigen_solver_traits<Eigen::SimplicialLLT<Eigen::SparseMatrix<double>>> llt_then_lu;
  const SQ::Eigen_band a = SQ::compute_eigen_band(ops, 12, sigma, SQP::eigen_solver_traits(eigen_ldlt));
  const SQ::Eigen_band b = SQ::compute_eigen_band(ops, 12, sigma, SQP::eigen_solver_traits(eigen_lu));
  const SQ::Eigen_band c = SQ::eigenpairs_near(ops.K, ops.mass_matrix(), 12, sigma, llt_then_lu);
  BOOST_TEST(llt_then_lu.used_lu_fallback());
  for(int i = 0; i < 12; ++i)
  {
    BOOST_TEST(std::abs(a.values[i] - b.values[i]) <= 1e-8 * sigma);
    BOOST_TEST(std::abs(a.values[i] - c.values[i]) <= 1e-8 * sigma);
  }
#ifdef CGAL_SQ_USE_CHOLMOD
  SQ::Spectra_eigen_solver_traits<Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>>> cholmod_ldlt;
  const SQ::Eigen_band d = SQ::compute_eigen_band(ops, 12, sigma, SQP::eigen_solver_traits(cholmod_ldlt));
  for(int i = 0; i < 12; ++i) BOOST_TEST(std::abs(a.values[i] - d.values[i]) <= 1e-8 * sigma);
#endif
  check_band_quality(ops, a);
}

BOOST_AUTO_TEST_CASE(named_parameter_selects_the_model)
{
  const Mesh m = unit_sphere(2);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  int calls = 0;
  Counting_traits counting;
  counting.calls = &calls;
  const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 4, -0.5, SQP::eigen_solver_traits(counting));
  BOOST_TEST(calls >= 1);
  BOOST_TEST(band.size() == 4u);
}

BOOST_AUTO_TEST_CASE(spd_models_agree)
{
  // screened Poisson (K + D) x = D f on a sphere; f = z is an l = 1 harmonic, x ≈ z / 3
  const Mesh m = unit_sphere(4);
  const SQ::Discrete_operators ops = SQ::compute_discrete_operators(m);
  const Eigen::SparseMatrix<double> A = ops.K + ops.mass_matrix();
  Eigen::VectorXd f(m.number_of_vertices());
  for(auto v : m.vertices()) f[v] = m.point(v).z();
  const Eigen::VectorXd rhs = ops.D.asDiagonal() * f;

  SQ::internal::SPD_solver<SQ::Eigen_sparse_linear_solver> eigen_solver;
  eigen_solver.factor(A);
  const Eigen::VectorXd x = eigen_solver.solve(rhs);
  BOOST_TEST((A * x - rhs).norm() <= 1e-12 * rhs.norm());
  BOOST_TEST((x - f / 3.).lpNorm<Eigen::Infinity>() <= 0.01);

  SQ::internal::SPD_solver<SQ::Default_sparse_linear_solver> default_solver;
  default_solver.factor(A);
  const Eigen::VectorXd y = default_solver.solve(rhs);
  BOOST_TEST((x - y).lpNorm<Eigen::Infinity>() <= 1e-10 * x.lpNorm<Eigen::Infinity>());
#ifdef CGAL_SQ_USE_CHOLMOD
  SQ::internal::SPD_solver<SQ::Cholmod_sparse_linear_solver> cholmod_solver;
  cholmod_solver.factor(A);
  const Eigen::VectorXd z = cholmod_solver.solve(rhs);
  BOOST_TEST((x - z).lpNorm<Eigen::Infinity>() <= 1e-10 * x.lpNorm<Eigen::Infinity>());
  SQ::internal::SPD_solver<SQ::Cholmod_simplicial_sparse_linear_solver> simplicial_solver;
  simplicial_solver.factor(A);
  const Eigen::VectorXd w = simplicial_solver.solve(rhs);
  BOOST_TEST((A * w - rhs).norm() <= 1e-12 * rhs.norm());
  BOOST_TEST((x - w).lpNorm<Eigen::Infinity>() <= 1e-10 * x.lpNorm<Eigen::Infinity>());
#endif

  // the named parameter selects the model
  auto chosen = SQ::internal::make_spd_solver(SQP::sparse_linear_solver(SQ::Eigen_sparse_linear_solver()));
  static_assert(std::is_same<decltype(chosen), SQ::internal::SPD_solver<SQ::Eigen_sparse_linear_solver>>::value,
                "sparse_linear_solver selects the SPD model");
  auto defaulted = SQ::internal::make_spd_solver(SQP::default_values());
  static_assert(std::is_same<decltype(defaulted), SQ::internal::SPD_solver<SQ::Default_sparse_linear_solver>>::value,
                "default SPD model");
  chosen.factor(A);
  BOOST_TEST((chosen.solve(rhs) - x).lpNorm<Eigen::Infinity>() <= 1e-12 * x.lpNorm<Eigen::Infinity>());

  // block solves (the constrained iteration's): at once through CGAL's Eigen traits, column by
  // column through any other model; both the solves of the columns
  struct Other_model : SQ::Eigen_sparse_linear_solver {};
  SQ::internal::SPD_solver<Other_model> other;
  other.factor(A);
  Eigen::MatrixXd B(rhs.size(), 3);
  B << rhs, -2. * rhs, ops.D.asDiagonal() * Eigen::VectorXd::Ones(rhs.size());
  const Eigen::MatrixXd X1 = default_solver.solve_block(B), X2 = other.solve_block(B);
  for(Eigen::Index c = 0; c < B.cols(); ++c)
  {
    const Eigen::VectorXd one = default_solver.solve(Eigen::VectorXd(B.col(c)));
    BOOST_TEST((X1.col(c) - one).lpNorm<Eigen::Infinity>() <= 1e-10 * one.lpNorm<Eigen::Infinity>());
    BOOST_TEST((X2.col(c) - one).lpNorm<Eigen::Infinity>() <= 1e-10 * one.lpNorm<Eigen::Infinity>());
  }

#ifdef CGAL_SQ_USE_CHOLMOD
  // a matrix that is not positive definite is reported, not solved silently
  SQ::internal::SPD_solver<SQ::Cholmod_sparse_linear_solver> failing;
  const Eigen::SparseMatrix<double> indefinite = ops.K - 10. * ops.mass_matrix();
  BOOST_CHECK_THROW(failing.factor(indefinite), SQ::Quadrangulation_failure);
#endif
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(selection)

BOOST_AUTO_TEST_CASE(size_to_eigenvalue)
{
  // λ = 2π²P/A (FEM normalisation); a flat torus eigenfunction cos(ax)cos(by) on [0,2π)² has
  // λ = a² + b² and 4ab saddles: λ(P = 4ab) = 2π²·4ab/(4π²) = 2ab, equal to a² + b² when a = b
  const double A = 4 * CGAL_PI * CGAL_PI;
  for(int a : {1, 3, 5}) BOOST_TEST(std::abs(SQ::eigenvalue_for_patches(A, 4. * a * a) - 2. * a * a) < 1e-12);
  BOOST_TEST(SQ::patches_for_faces(900, 3) == 100.);
  BOOST_TEST(std::abs(SQ::patches_for_edge_length(A, 0.1, 2) - A / 0.04) < 1e-9);
  BOOST_CHECK_THROW(SQ::eigenvalue_for_patches(-1., 10.), SQ::Invalid_input);
  BOOST_CHECK_THROW(SQ::eigenvalue_for_patches(A, 0.), SQ::Invalid_input);
  BOOST_CHECK_THROW(SQ::patches_for_faces(100, 0), SQ::Invalid_input);
  BOOST_CHECK_THROW(SQ::patches_for_edge_length(A, std::nan(""), 1), SQ::Invalid_input);
}

BOOST_AUTO_TEST_CASE(e_square_of_analytic_fields)
{
  // H08 eq. 7 on the flat torus [0,2π)²: cos x cos y (squares) → 2, cos 2x cos y → 4 + ¼ = 4.25,
  // at the extrema (vertices: N divisible by 4), from the fitted Hessians
  const int N = 64;
  const double h = 2 * CGAL_PI / N;
  const SQ::Discrete_operators ops = flat_torus_operators(N, N, h);
  for(int a : {1, 2})
  {
    Eigen::VectorXd f(N * N);
    std::vector<std::size_t> extrema;
    for(int v = 0; v < N * N; ++v)
    {
      const int i = v % N, j = v / N;
      f[v] = std::cos(a * i * h) * std::cos(j * h);
      if(i % (N / (2 * a)) == 0 && j % (N / 2) == 0) extrema.push_back(std::size_t(v));
    }
    const SQ::Square_score S = SQ::square_score(ops, f, extrema);
    BOOST_TEST(S.extrema == std::size_t(4 * a));
    BOOST_TEST(S.indefinite == 0u);
    const double expected = a == 1 ? 2. : 4.25;
    BOOST_TEST(std::abs(S.mean - expected) < 0.01 * expected, "a = " << a << ": " << S.mean);
    // a saddle is not an extremum: indefinite Hessian, skipped and counted
    const SQ::Square_score T = SQ::square_score(ops, f, {std::size_t(N / (4 * a) + N * (N / 4))});
    BOOST_TEST(T.indefinite == 1u);
  }
  BOOST_CHECK_THROW(SQ::square_score(ops, Eigen::VectorXd::Zero(3), {}), SQ::Invalid_input);
}

BOOST_AUTO_TEST_SUITE_END()
