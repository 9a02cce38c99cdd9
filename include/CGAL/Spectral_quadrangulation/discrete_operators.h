// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 1 of the pipeline (Huang et al. 2008, §3.1, §3.3, §3.6): the cotangent stiffness K,
// the lumped mass D with size control, per-vertex tangent frames from the exponential map of
// the 1-ring, and the Taylor operators Q_* of the weighted quadratic fit (eq. 1).
//
// Normalisation: K is the P1 finite-element stiffness (½ cot weights), so K φ = μ D φ has
// μ ≈ the eigenvalue of −Δ (l(l+1) on the unit sphere). The paper's L is −2K.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_DISCRETE_OPERATORS_H
#define CGAL_SPECTRAL_QUADRANGULATION_DISCRETE_OPERATORS_H

#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/internal/Vertex_umbrellas.h>
#include <CGAL/Spectral_quadrangulation/internal/check_input.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/Named_function_parameters.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// The Taylor operators of the local quadratic fit (paper eq. 1): for a field f over the
/// vertices, row i of `Q_uu * f` is the coefficient c_uu of the quadratic
/// q_i(u,v) = c_0 + c_u u + c_v v + ½(c_uu u² + 2 c_uv uv + c_vv v²) fitted around vertex i,
/// in the tangent frame of vertex i.
struct Taylor_operators
{
  /// Row-major: row i is the stencil of vertex i (built row by row, applied as c = Q f).
  typedef Eigen::SparseMatrix<double, Eigen::RowMajor> Matrix;
  Matrix Q_0, Q_u, Q_v, Q_uu, Q_uv, Q_vv;
};

/// The Hessian rows of the orientation term (H08 eq. 10): those of the Taylor operators, except
/// where the fit took more than the 1-ring of an interior vertex of valence ≥ 5 (too few points
/// for six unknowns): there the quadratic is fitted on the 1-ring with its value pinned (five
/// unknowns, exact on quadratics). The Gram matrix of the orientation rows then couples 2-rings
/// only, as L̂ᵀL̂ does, and the factor of the constrained problem's matrix is a third smaller
/// (pegasus: 30 % of its vertices have two-ring fits).
struct Hessian_operators
{
  Taylor_operators::Matrix Q_uu, Q_uv, Q_vv;
  bool empty() const { return Q_uu.rows() == 0; }
};

namespace internal {
// The Hessian part of a frame rotation by psi[i] (the exact identities, no refit).
template <class Operators>
void rotate_hessian_rows(const Operators& T, const Eigen::VectorXd& psi, Operators& R)
{
  const Eigen::ArrayXd c = psi.array().cos(), s = psi.array().sin();
  const Eigen::VectorXd cc = (c * c).matrix(), ss = (s * s).matrix(), cs = (c * s).matrix(),
                        c2 = (c * c - s * s).matrix();
  R.Q_uu = cc.asDiagonal() * T.Q_uu + (2. * cs).asDiagonal() * T.Q_uv + ss.asDiagonal() * T.Q_vv;
  R.Q_vv = ss.asDiagonal() * T.Q_uu - (2. * cs).asDiagonal() * T.Q_uv + cc.asDiagonal() * T.Q_vv;
  R.Q_uv = cs.asDiagonal() * (T.Q_vv - T.Q_uu) + c2.asDiagonal() * T.Q_uv;
}
} // namespace internal

/// Re-expresses every row in a frame rotated by `psi[i]` (the new u axis makes the angle
/// psi[i] with the old one, counter-clockwise) by the exact rotation identities: no refit.
inline Taylor_operators rotate_frames(const Taylor_operators& T, const Eigen::VectorXd& psi)
{
  const Eigen::ArrayXd c = psi.array().cos(), s = psi.array().sin();
  Taylor_operators R;
  R.Q_0 = T.Q_0;
  R.Q_u = c.matrix().asDiagonal() * T.Q_u + s.matrix().asDiagonal() * T.Q_v;
  R.Q_v = (-s).matrix().asDiagonal() * T.Q_u + c.matrix().asDiagonal() * T.Q_v;
  internal::rotate_hessian_rows(T, psi, R);
  return R;
}

/// The same rotation of the orientation term's Hessian rows.
inline Hessian_operators rotate_frames(const Hessian_operators& H, const Eigen::VectorXd& psi)
{
  if(H.empty()) return H;
  Hessian_operators R;
  internal::rotate_hessian_rows(H, psi, R);
  return R;
}

/// Same rotation at every vertex (e.g. π/4 for the quasi-dual complex).
inline Taylor_operators rotate_frames(const Taylor_operators& T, double psi)
{
  return rotate_frames(T, Eigen::VectorXd::Constant(T.Q_0.rows(), psi));
}

/// Everything stage 1 computes, indexed by the vertex index map (0..n-1).
struct Discrete_operators
{
  Eigen::SparseMatrix<double> K;   ///< cotan stiffness (½ cot, Neumann on the border), SPSD, K·1 = 0
  Eigen::VectorXd D;               ///< lumped mass with size control: D_i = area_i / h_i²
  Eigen::VectorXd area;            ///< geometric lumped area (paper eq. 2); weights of the fit
  double total_area = 0;           ///< sum of `area`
  /// Angle of the frame's u axis in the scaled polar map of vertex i, measured from the first
  /// edge of its CCW ring (`reference_neighbor`): the projected direction, or 0 without one.
  Eigen::VectorXd frame_angle;
  std::vector<std::size_t> reference_neighbor;
  Taylor_operators taylor;         ///< Q_* in the frames given by `frame_angle`
  /// The orientation term's Hessian rows, in the same frames (empty: those of `taylor`).
  Hessian_operators orientation_hessian;
  /// Rings of the fitting stencil per vertex (1 to 3); 0 marks a Tikhonov-regularised fit.
  std::vector<unsigned char> fit_rings;
  std::size_t number_of_widened_fits = 0;       ///< vertices fitted on more than their 1-ring
  std::size_t number_of_regularized_fits = 0;   ///< vertices whose fit needed regularisation
  std::size_t number_of_unprojectable_directions = 0; ///< directions normal to the surface (frame kept on the first edge)

  std::size_t number_of_vertices() const { return static_cast<std::size_t>(D.size()); }
  /// D as a diagonal sparse matrix (the B of the generalized eigenproblem K φ = μ D φ).
  Eigen::SparseMatrix<double> mass_matrix() const
  {
    Eigen::SparseMatrix<double> M(D.size(), D.size());
    M.reserve(Eigen::VectorXi::Constant(D.size(), 1));
    for(Eigen::Index i = 0; i < D.size(); ++i) M.insert(i, i) = D[i];
    M.makeCompressed();
    return M;
  }
};

namespace internal {

/// Reciprocal (1-norm) condition number of the fit's normal equations below which the stencil
/// is widened.
constexpr double fit_rcond_threshold = 1e-8;
constexpr int max_fit_rings = 3;

/// Points of a fitting stencil in the polar map of its centre (the centre first).
struct Stencil
{
  std::vector<std::size_t> vertex;
  std::vector<double> u, v;
  std::vector<double> rho;     // angle, in the centre's map, of each vertex's own reference edge
  std::vector<int> count;      // scratch: placed parents of each vertex of the ring being built
  void clear() { vertex.clear(); u.clear(); v.clear(); rho.clear(); }
  std::size_t size() const { return vertex.size(); }
};

/// Places the `rings`-ring of vertex i: ring 1 by the exponential map of i, further rings by
/// discrete exponential-map propagation (Schmidt et al. 2006): a vertex l reached from a placed
/// vertex j sits at x_j + R(ρ_j)·(polar coordinates of l in the map of j), averaged over its
/// placed neighbours of the previous ring. Exact (isometric) on planar meshes.
inline void place_stencil(const Vertex_umbrellas& U, std::size_t i, int rings, Stencil& S,
                          std::vector<int>& mark)
{
  S.clear();
  S.vertex.push_back(i); S.u.push_back(0.); S.v.push_back(0.); S.rho.push_back(0.);
  mark[i] = 0;
  for(std::size_t s = U.begin(i); s < U.end(i); ++s)
  {
    const std::size_t j = U.neighbor[s];
    const double phi = U.polar_angle[s];
    mark[j] = static_cast<int>(S.size());
    S.vertex.push_back(j);
    S.u.push_back(U.length[s] * std::cos(phi));
    S.v.push_back(U.length[s] * std::sin(phi));
    S.rho.push_back(phi + CGAL_PI - U.polar_angle[U.slot(j, i)]);
  }
  std::size_t prev_begin = 1;
  std::vector<int>& count = S.count;
  for(int r = 2; r <= rings; ++r)
  {
    const std::size_t prev_end = S.size();
    for(std::size_t a = prev_begin; a < prev_end; ++a)
    {
      const std::size_t j = S.vertex[a];
      for(std::size_t t = U.begin(j); t < U.end(j); ++t)
      {
        const std::size_t l = U.neighbor[t];
        const double dir = S.rho[a] + U.polar_angle[t];
        if(mark[l] < 0)
        {
          mark[l] = static_cast<int>(S.size());
          S.vertex.push_back(l); S.u.push_back(0.); S.v.push_back(0.);
          S.rho.push_back(dir + CGAL_PI - U.polar_angle[U.slot(l, j)]);
          count.resize(S.size(), 0);
        }
        const std::size_t b = static_cast<std::size_t>(mark[l]);
        if(b < prev_end) continue;             // already placed in an inner ring
        S.u[b] += S.u[a] + U.length[t] * std::cos(dir);
        S.v[b] += S.v[a] + U.length[t] * std::sin(dir);
        ++count[b];
      }
    }
    for(std::size_t b = prev_end; b < S.size(); ++b)
    {
      S.u[b] /= count[b];
      S.v[b] /= count[b];
      count[b] = 0;
    }
    prev_begin = prev_end;
    if(prev_begin == S.size()) break;         // the whole component is placed
  }
  for(std::size_t a = 0; a < S.size(); ++a) mark[S.vertex[a]] = -1;
}

/// Inverse of a symmetric positive definite S × S matrix (S = 6 or 5) by Cholesky; returns the reciprocal
/// 1-norm condition number (exact, from the explicit inverse), or 0 if N is not positive definite.
template <int S>
inline double invert_spd(const Eigen::Matrix<double, S, S>& N, Eigen::Matrix<double, S, S>& N_inv)
{
  double L[S][S] = {};
  for(int j = 0; j < S; ++j)
  {
    double d = N(j, j);
    for(int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if(!(d > 0)) return 0.;
    L[j][j] = std::sqrt(d);
    for(int i = j + 1; i < S; ++i)
    {
      double x = N(i, j);
      for(int k = 0; k < j; ++k) x -= L[i][k] * L[j][k];
      L[i][j] = x / L[j][j];
    }
  }
  double Li[S][S] = {};                      // L⁻¹, lower triangular
  for(int j = 0; j < S; ++j)
  {
    Li[j][j] = 1. / L[j][j];
    for(int i = j + 1; i < S; ++i)
    {
      double x = 0.;
      for(int k = j; k < i; ++k) x -= L[i][k] * Li[k][j];
      Li[i][j] = x / L[i][i];
    }
  }
  for(int i = 0; i < S; ++i)                 // N⁻¹ = L⁻ᵀ L⁻¹
    for(int j = 0; j <= i; ++j)
    {
      double x = 0.;
      for(int k = i; k < S; ++k) x += Li[k][i] * Li[k][j];
      N_inv(i, j) = N_inv(j, i) = x;
    }
  const double norm = N.cwiseAbs().colwise().sum().maxCoeff();
  const double norm_inv = N_inv.cwiseAbs().colwise().sum().maxCoeff();
  return (norm > 0 && std::isfinite(norm_inv)) ? 1. / (norm * norm_inv) : 0.;
}

/// Rows of the Taylor operators fitted for a block of consecutive vertices.
struct Fit_block
{
  std::vector<std::size_t> row_size;   // stencil size per vertex
  std::vector<int> column;             // stencil vertices, sorted per row
  std::vector<double> value;           // 6 coefficients (Q_0 .. Q_vv) per stencil vertex; 3 (Q_uu, Q_uv, Q_vv) in a pinned fit
  std::vector<unsigned char> rings;    // rings per vertex (the full fit only)
};

/// Per-thread scratch of the fit.
struct Fit_scratch
{
  Stencil S;
  std::vector<int> mark;               // stencil slot of each vertex, -1 outside
  std::vector<double> buffer;          // Bᵀ W, then G = N⁻¹ Bᵀ W
  std::vector<std::size_t> order;
  explicit Fit_scratch(std::size_t n = 0) : mark(n, -1) {}
};

/// Fits the quadratic of vertex i (rings widened until the fit is well posed) and appends its
/// rows to `out`.
inline void fit_vertex(const Vertex_umbrellas& U, const Eigen::VectorXd& area, const Eigen::VectorXd& frame_angle,
                       std::size_t i, Fit_scratch& scratch, Fit_block& out)
{
  typedef Eigen::Matrix<double, 6, 1> Vector6;
  typedef Eigen::Matrix<double, 6, 6> Matrix6;
  typedef Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic>> Map6;
  Stencil& S = scratch.S;
  double h = 0.;
  for(std::size_t s = U.begin(i); s < U.end(i); ++s) h += U.length[s];
  h /= static_cast<double>(U.valence(i));
  const double c = std::cos(frame_angle[i]), sn = std::sin(frame_angle[i]);

  for(int rings = U.is_border(i) ? 2 : 1; rings <= max_fit_rings + 1; ++rings)
  {
    const bool regularize = rings > max_fit_rings;
    if(!regularize) place_stencil(U, i, rings, S, scratch.mark);
    const std::size_t m = S.size();
    if(!regularize && m < 7) continue;     // fewer points than a least-squares fit needs
    if(scratch.buffer.size() < 6 * m) scratch.buffer.resize(6 * m);
    Map6 G(scratch.buffer.data(), 6, static_cast<Eigen::Index>(m));
    // normal equations N = Bᵀ W B in coordinates rotated into the frame and scaled by the
    // local edge length h (conditioning); the fit reproduces quadratics exactly
    Matrix6 N = Matrix6::Zero();
    for(std::size_t a = 0; a < m; ++a)
    {
      const double u = ( c * S.u[a] + sn * S.v[a]) / h;
      const double v = (-sn * S.u[a] + c * S.v[a]) / h;
      const double w = area[S.vertex[a]] / area[i];
      Vector6 b;
      b << 1., u, v, 0.5 * u * u, u * v, 0.5 * v * v;
      N.noalias() += (w * b) * b.transpose();
      G.col(static_cast<Eigen::Index>(a)) = w * b;
    }
    if(regularize)
      N.diagonal().tail<3>().array() += 1e-6 * N.trace();
    Matrix6 N_inv;
    const double rcond = invert_spd<6>(N, N_inv);
    if(!regularize && !(rcond >= fit_rcond_threshold))
      continue;
    const double unscale[6] = {1., 1. / h, 1. / h, 1. / (h * h), 1. / (h * h), 1. / (h * h)};
    std::vector<std::size_t>& order = scratch.order;
    order.resize(m);
    for(std::size_t a = 0; a < m; ++a) order[a] = a;
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return S.vertex[x] < S.vertex[y]; });
    for(std::size_t a : order)
    {
      const Vector6 g = N_inv * G.col(static_cast<Eigen::Index>(a));   // column a of N⁻¹ Bᵀ W
      out.column.push_back(static_cast<int>(S.vertex[a]));
      for(int k = 0; k < 6; ++k) out.value.push_back(g[k] * unscale[k]);
    }
    out.row_size.push_back(m);
    out.rings.push_back(regularize ? 0 : static_cast<unsigned char>(rings));
    return;
  }
}

/// The Hessian rows of the quadratic of the interior vertex i fitted on its 1-ring with the value
/// pinned, f_j − f_i ≈ c_u u + c_v v + ½(c_uu u² + 2 c_uv uv + c_vv v²), appended to `out` (3
/// values per stencil vertex); false, and nothing appended, when the fit is ill-posed.
inline bool fit_vertex_pinned(const Vertex_umbrellas& U, const Eigen::VectorXd& area, const Eigen::VectorXd& frame_angle,
                              std::size_t i, Fit_scratch& scratch, Fit_block& out)
{
  typedef Eigen::Matrix<double, 5, 1> Vector5;
  typedef Eigen::Matrix<double, 5, 5> Matrix5;
  Stencil& S = scratch.S;
  place_stencil(U, i, 1, S, scratch.mark);
  const std::size_t m = S.size();
  if(m < 6) return false;
  double h = 0.;
  for(std::size_t s = U.begin(i); s < U.end(i); ++s) h += U.length[s];
  h /= static_cast<double>(U.valence(i));
  const double c = std::cos(frame_angle[i]), sn = std::sin(frame_angle[i]);
  std::vector<Vector5> B(m);
  Matrix5 N = Matrix5::Zero();
  for(std::size_t a = 1; a < m; ++a)   // the same weights and scaling as fit_vertex()
  {
    const double u = ( c * S.u[a] + sn * S.v[a]) / h;
    const double v = (-sn * S.u[a] + c * S.v[a]) / h;
    const double w = area[S.vertex[a]] / area[i];
    B[a] << u, v, 0.5 * u * u, u * v, 0.5 * v * v;
    N.noalias() += (w * B[a]) * B[a].transpose();
    B[a] *= w;
  }
  Matrix5 N_inv;
  if(!(invert_spd<5>(N, N_inv) >= fit_rcond_threshold)) return false;
  std::vector<std::size_t>& order = scratch.order;
  order.resize(m);
  for(std::size_t a = 0; a < m; ++a) order[a] = a;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return S.vertex[x] < S.vertex[y]; });
  const double unscale = 1. / (h * h);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();   // minus the sum of the others: f_i's part
  for(std::size_t a = 1; a < m; ++a) centre -= (N_inv * B[a]).tail<3>();
  for(std::size_t a : order)
  {
    const Eigen::Vector3d g = a == 0 ? centre : Eigen::Vector3d((N_inv * B[a]).tail<3>());
    out.column.push_back(static_cast<int>(S.vertex[a]));
    for(int k = 0; k < 3; ++k) out.value.push_back(g[k] * unscale);
  }
  out.row_size.push_back(m);
  return true;
}

/// The orientation term's Hessian rows (see `Hessian_operators`) from the Taylor operators T
/// fitted in the same frames; empty when every fit already took the 1-ring only.
inline Hessian_operators fit_orientation_hessian(const Vertex_umbrellas& U, const Eigen::VectorXd& area,
                                                 const Eigen::VectorXd& frame_angle,
                                                 const std::vector<unsigned char>& fit_rings,
                                                 const Taylor_operators& T)
{
  typedef Taylor_operators::Matrix Matrix;
  const std::size_t n = U.size();
  std::vector<std::size_t> refit;
  for(std::size_t i = 0; i < n; ++i)
    if(fit_rings[i] != 1 && !U.is_border(i) && U.valence(i) >= 5) refit.push_back(i);
  Hessian_operators H;
  if(refit.empty()) return H;
  // the pinned fits, in parallel, each into its own slot (the same result for any thread count)
  std::vector<Fit_block> fits(refit.size());
  std::vector<char> fitted(refit.size(), 0);
#ifdef CGAL_LINKED_WITH_TBB
  tbb::enumerable_thread_specific<Fit_scratch> scratch([n] { return Fit_scratch(n); });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, refit.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for(std::size_t k = r.begin(); k != r.end(); ++k)
      fitted[k] = fit_vertex_pinned(U, area, frame_angle, refit[k], scratch.local(), fits[k]);
  });
#else
  Fit_scratch scratch(n);
  for(std::size_t k = 0; k < refit.size(); ++k) fitted[k] = fit_vertex_pinned(U, area, frame_angle, refit[k], scratch, fits[k]);
#endif
  // the compressed rows written directly: the refitted ones, else those of T (same pattern in
  // its three Hessian operators)
  const Matrix* Q[3] = {&T.Q_uu, &T.Q_uv, &T.Q_vv};
  Matrix* R[3] = {&H.Q_uu, &H.Q_uv, &H.Q_vv};
  std::vector<const Fit_block*> row_fit(n, nullptr);
  for(std::size_t k = 0; k < refit.size(); ++k)
    if(fitted[k]) row_fit[refit[k]] = &fits[k];
  std::size_t nnz = 0;
  for(std::size_t i = 0; i < n; ++i)
    nnz += row_fit[i] ? row_fit[i]->column.size()
                      : static_cast<std::size_t>(T.Q_uu.outerIndexPtr()[i + 1] - T.Q_uu.outerIndexPtr()[i]);
  for(Matrix* r : R)
  {
    r->resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    r->resizeNonZeros(static_cast<Eigen::Index>(nnz));
    r->outerIndexPtr()[0] = 0;
  }
  std::size_t entry = 0;
  for(std::size_t i = 0; i < n; ++i)
  {
    if(const Fit_block* f = row_fit[i])
      for(std::size_t e = 0; e < f->column.size(); ++e, ++entry)
        for(int q = 0; q < 3; ++q)
        {
          R[q]->innerIndexPtr()[entry] = f->column[e];
          R[q]->valuePtr()[entry] = f->value[3 * e + q];
        }
    else
      for(int p = T.Q_uu.outerIndexPtr()[i]; p < T.Q_uu.outerIndexPtr()[i + 1]; ++p, ++entry)
        for(int q = 0; q < 3; ++q)
        {
          R[q]->innerIndexPtr()[entry] = Q[q]->innerIndexPtr()[p];
          R[q]->valuePtr()[entry] = Q[q]->valuePtr()[p];
        }
    for(Matrix* r : R) r->outerIndexPtr()[i + 1] = static_cast<int>(entry);
  }
  return H;
}

/// Taylor operators fitted in the frame whose u axis makes the angle `frame_angle[i]` with the
/// first edge of vertex i. Records the rings used per vertex (0 = regularised). Vertices are
/// fitted independently, in parallel when TBB is linked; the rows are assembled in vertex order,
/// so the result does not depend on the number of threads.
inline Taylor_operators fit_taylor_operators(const Vertex_umbrellas& U, const Eigen::VectorXd& area,
                                             const Eigen::VectorXd& frame_angle,
                                             std::vector<unsigned char>& fit_rings)
{
  const std::size_t n = U.size();
  const std::size_t block_size = 2048;
  const std::size_t number_of_blocks = (n + block_size - 1) / block_size;
  std::vector<Fit_block> blocks(number_of_blocks);
  auto fit_block = [&](std::size_t b, Fit_scratch& scratch) {
    for(std::size_t i = b * block_size; i < (std::min)(n, (b + 1) * block_size); ++i)
      fit_vertex(U, area, frame_angle, i, scratch, blocks[b]);
  };
#ifdef CGAL_LINKED_WITH_TBB
  tbb::enumerable_thread_specific<Fit_scratch> scratch([n] { return Fit_scratch(n); });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, number_of_blocks), [&](const tbb::blocked_range<std::size_t>& r) {
    for(std::size_t b = r.begin(); b != r.end(); ++b) fit_block(b, scratch.local());
  });
#else
  Fit_scratch scratch(n);
  for(std::size_t b = 0; b < number_of_blocks; ++b) fit_block(b, scratch);
#endif

  // assemble the compressed row storage of the six operators directly, block after block
  const Eigen::Index ni = static_cast<Eigen::Index>(n);
  std::size_t nnz = 0;
  for(const Fit_block& block : blocks) nnz += block.column.size();
  Taylor_operators T;
  Taylor_operators::Matrix* Q[6] = {&T.Q_0, &T.Q_u, &T.Q_v, &T.Q_uu, &T.Q_uv, &T.Q_vv};
  for(auto* q : Q)
  {
    q->resize(ni, ni);
    q->resizeNonZeros(static_cast<Eigen::Index>(nnz));
    q->outerIndexPtr()[0] = 0;
  }
  fit_rings.clear();
  std::size_t row = 0, entry = 0;
  for(const Fit_block& block : blocks)
  {
    for(std::size_t r = 0; r < block.row_size.size(); ++r, ++row)
    {
      for(auto* q : Q) q->outerIndexPtr()[row + 1] = static_cast<int>(entry + block.row_size[r]);
      entry += block.row_size[r];
      fit_rings.push_back(block.rings[r]);
    }
  }
  entry = 0;
  for(const Fit_block& block : blocks)
  {
    for(std::size_t e = 0; e < block.column.size(); ++e, ++entry)
      for(int k = 0; k < 6; ++k)
      {
        Q[k]->innerIndexPtr()[entry] = block.column[e];
        Q[k]->valuePtr()[entry] = block.value[6 * e + k];
      }
  }
  return T;
}

/// Angle, in the scaled polar map of vertex i, of the tangent direction `d` (projected along
/// the angle-weighted vertex normal). The tangent-plane angle is mapped piecewise linearly
/// from the projected edges to their polar angles. Returns NaN if d is normal to the surface.
inline double direction_polar_angle(const Vertex_umbrellas& U, const std::vector<Eigen::Vector3d>& P,
                                    std::size_t i, const Eigen::Vector3d& d)
{
  const double two_pi = 2. * CGAL_PI;
  const std::size_t b = U.begin(i), m = U.valence(i);
  auto edge = [&](std::size_t k) -> Eigen::Vector3d { return P[U.neighbor[b + k]] - P[i]; };
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for(std::size_t k = 0; k < m; ++k)
  {
    if(U.wedge_angle[b + k] == 0.) continue;
    const Eigen::Vector3d fn = edge(k).cross(edge((k + 1) % m));
    if(fn.norm() > 0) normal += U.wedge_angle[b + k] * fn.normalized();
  }
  if(!(normal.norm() > 0)) return std::numeric_limits<double>::quiet_NaN();
  normal.normalize();
  auto project = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - x.dot(normal) * normal; };
  const Eigen::Vector3d dt = project(d);
  Eigen::Vector3d t0 = project(edge(0));
  if(!(dt.norm() > 1e-12 * d.norm()) || !(t0.norm() > 0)) return std::numeric_limits<double>::quiet_NaN();
  t0.normalize();
  const Eigen::Vector3d t1 = normal.cross(t0);
  auto tangent_angle = [&](const Eigen::Vector3d& x) {
    const double a = std::atan2(x.dot(t1), x.dot(t0));
    return a < 0 ? a + two_pi : a;
  };
  const double alpha_d = tangent_angle(dt);
  // unwrapped tangent-plane angles of the edges, and their polar angles
  double alpha_prev = 0.;
  for(std::size_t k = 0; k < m; ++k)
  {
    const bool closing = (k + 1 == m);
    if(closing && U.is_border(i)) break;
    const double alpha_next = closing ? two_pi : tangent_angle(edge(k + 1));
    const double phi_k = U.polar_angle[b + k];
    const double phi_next = closing ? two_pi : U.polar_angle[b + k + 1];
    if(alpha_d >= alpha_prev && alpha_d < alpha_next)
    {
      const double t = (alpha_d - alpha_prev) / (alpha_next - alpha_prev);
      return phi_k + t * (phi_next - phi_k);
    }
    if(alpha_next > alpha_prev) alpha_prev = alpha_next;
  }
  // in the border gap (or past a non-monotone projection): continue isometrically
  return U.polar_angle[b + m - 1] + (alpha_d - alpha_prev);
}

} // namespace internal

namespace internal {

template <class TriangleMesh, class VertexPointMap, class VertexIndexMap, class FaceIndexMap, class Geometry,
          class NamedParameters>
Discrete_operators compute_discrete_operators(const TriangleMesh& tm, const VertexPointMap& vpm,
                                              const VertexIndexMap& vim, const FaceIndexMap& fim,
                                              const Geometry& geometry, const NamedParameters& np)
{
  using parameters::get_parameter;
  constexpr bool has_direction = !parameters::is_default_parameter<NamedParameters, internal_np::direction_map_t>::value;
  constexpr bool has_sizing = !parameters::is_default_parameter<NamedParameters, internal_np::sizing_map_t>::value;

  check_triangle_mesh(tm, vpm, vim, fim, geometry);
  const std::size_t n = num_vertices(tm);

  Discrete_operators ops;
  ops.area = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));

  // K and the lumped areas from the rings (border edges simply miss the second cot term).
  const Vertex_umbrellas U = make_vertex_umbrellas(tm, vim, geometry);
  const Eigen::Index ni = static_cast<Eigen::Index>(n);
  ops.K.resize(ni, ni);
  ops.K.reserve(static_cast<Eigen::Index>(U.neighbor.size() + n));
  std::vector<std::size_t> order;
  for(std::size_t i = 0; i < n; ++i)
  {
    double diagonal = 0., area = 0.;
    order.clear();
    for(std::size_t s = U.begin(i); s < U.end(i); ++s)
    {
      diagonal += U.cot_weight[s];
      area += U.wedge_area[s] / 3.;
      order.push_back(s);
    }
    ops.area[static_cast<Eigen::Index>(i)] = area;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return U.neighbor[a] < U.neighbor[b]; });
    ops.K.startVec(static_cast<Eigen::Index>(i));   // column i = row i (K is symmetric)
    bool diagonal_done = false;
    for(std::size_t s : order)
    {
      if(!diagonal_done && U.neighbor[s] > i)
      {
        ops.K.insertBack(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) = diagonal;
        diagonal_done = true;
      }
      ops.K.insertBack(static_cast<Eigen::Index>(U.neighbor[s]), static_cast<Eigen::Index>(i)) = -U.cot_weight[s];
    }
    if(!diagonal_done) ops.K.insertBack(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) = diagonal;
  }
  ops.K.finalize();
  ops.total_area = ops.area.sum();

  ops.D = ops.area;
  if constexpr(has_sizing)
  {
    const auto sizing = get_parameter(np, internal_np::sizing_map);
    for(auto v : vertices(tm))
    {
      const double hv = CGAL::to_double(get(sizing, v));
      if(!(std::isfinite(hv) && hv > 0))
        throw_invalid_input("sizing_map gives " + std::to_string(hv) + " at vertex " +
                                      std::to_string(get(vim, v)) + "; sizes must be finite and positive");
      ops.D[get(vim, v)] /= hv * hv;
    }
  }

  // Frames and Taylor operators.
  ops.reference_neighbor.resize(n);
  for(std::size_t i = 0; i < n; ++i) ops.reference_neighbor[i] = U.neighbor[U.begin(i)];
  ops.frame_angle = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if constexpr(has_direction)
  {
    const auto dmap = get_parameter(np, internal_np::direction_map);
    std::vector<Eigen::Vector3d> P(n);
    for(auto v : vertices(tm))
    {
      const auto& p = get(vpm, v);
      P[get(vim, v)] = Eigen::Vector3d(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    }
    for(auto v : vertices(tm))
    {
      const auto& dv = get(dmap, v);
      const Eigen::Vector3d d(CGAL::to_double(dv.x()), CGAL::to_double(dv.y()), CGAL::to_double(dv.z()));
      const std::size_t i = get(vim, v);
      const double phi = std::isfinite(d.squaredNorm()) ? direction_polar_angle(U, P, i, d)
                                                        : std::numeric_limits<double>::quiet_NaN();
      if(std::isfinite(phi)) ops.frame_angle[i] = phi;
      else ++ops.number_of_unprojectable_directions;
    }
  }
  ops.taylor = fit_taylor_operators(U, ops.area, ops.frame_angle, ops.fit_rings);
  if(parameters::choose_parameter(get_parameter(np, internal_np::fit_orientation_hessian), true))
    ops.orientation_hessian = fit_orientation_hessian(U, ops.area, ops.frame_angle, ops.fit_rings, ops.taylor);
  for(unsigned char r : ops.fit_rings)
  {
    if(r != 1) ++ops.number_of_widened_fits;
    if(r == 0) ++ops.number_of_regularized_fits;
  }
  return ops;
}

} // namespace internal

namespace internal {

/// The umbrellas of `tm` from its points (the `vertex_point_map` of `np`) and the points, for
/// the stages that need the embedding rather than a metric (direction fields, feature frames).
template <class TriangleMesh, class NamedParameters>
Vertex_umbrellas point_umbrellas(const TriangleMesh& tm, const NamedParameters& np, std::vector<Eigen::Vector3d>* points = nullptr)
{
  const auto vpm = parameters::choose_parameter(parameters::get_parameter(np, internal_np::vertex_point),
                                                CGAL::get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const Point_geometry<TriangleMesh, std::decay_t<decltype(vpm)>> geometry(tm, vpm);
  if(points)
  {
    points->resize(num_vertices(tm));
    for(auto v : vertices(tm))
    {
      const auto p = geometry.point(v);
      (*points)[get(vim, v)] = Eigen::Vector3d(p[0], p[1], p[2]);
    }
  }
  return make_vertex_umbrellas(tm, vim, geometry);
}

} // namespace internal

/// Computes stage 1 on a triangle mesh.
///
/// \tparam TriangleMesh a model of `FaceListGraph` (pure triangle, manifold, possibly with border)
/// \param tm the triangle mesh
/// \param np optional named parameters:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map} the points; default: the mesh's `vertex_point` map.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
///   \cgalParamNBegin{direction_map} vertex → `Vector_3`: the u axis of each frame is this
///     direction projected into the tangent plane; default: the first edge of each vertex's ring.\cgalParamNEnd
///   \cgalParamNBegin{sizing_map} vertex → FT > 0: relative target edge length h; D is scaled by
///     (1/h)²; default 1.\cgalParamNEnd
///   \cgalParamNBegin{edge_length_map} edge → FT > 0: an intrinsic metric used instead of the
///     point distances (for K, D and the frames; the points still project `direction_map`).\cgalParamNEnd
///   \cgalParamNBegin{fit_orientation_hessian} bool: also fit `Discrete_operators::orientation_hessian`
///     (the constrained eigenproblem's orientation rows; without them it uses the Taylor rows and
///     its matrix fills more); default `true`. `spectral_quadrangulate()` passes `false` when it
///     solves no orientation term (bunny00: 0.03 s and 14 MB).\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_input for an empty, non-triangle or non-manifold mesh, an isolated vertex,
///   a non-finite coordinate, a face of zero area or a non-positive size; the mesh is untouched.
template <class TriangleMesh, class NamedParameters = parameters::Default_named_parameters>
Discrete_operators compute_discrete_operators(const TriangleMesh& tm,
                                              const NamedParameters& np = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;

  const auto vpm = choose_parameter(get_parameter(np, internal_np::vertex_point),
                                    CGAL::get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = CGAL::get_initialized_vertex_index_map(tm, np);
  const auto fim = CGAL::get_initialized_face_index_map(tm, np);

  constexpr bool has_metric = !parameters::is_default_parameter<NamedParameters, internal_np::edge_length_map_t>::value;

  // Corner angles and areas come from the points (accurate on needles), or from the lengths
  // of a user metric.
  if constexpr(has_metric)
  {
    const internal::Metric_geometry<TriangleMesh, std::decay_t<decltype(get_parameter(np, internal_np::edge_length_map))>>
      geometry(tm, get_parameter(np, internal_np::edge_length_map));
    return internal::compute_discrete_operators(tm, vpm, vim, fim, geometry, np);
  }
  else
  {
    const internal::Point_geometry<TriangleMesh, std::decay_t<decltype(vpm)>> geometry(tm, vpm);
    return internal::compute_discrete_operators(tm, vpm, vim, fim, geometry, np);
  }
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif // CGAL_SPECTRAL_QUADRANGULATION_DISCRETE_OPERATORS_H
