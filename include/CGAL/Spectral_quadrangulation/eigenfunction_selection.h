// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Stage 2b, first part: the eigenvalue for a requested size (ALGORITHMS.md §2.1) and the
// squareness of a field's complex (Huang et al. 2008 §3.2, eq. 7). Locally an eigenfunction is
// A cos(αx + φ) cos(βy + ψ) with λ = α² + β²; its Morse–Smale cells are squares iff α = β, and
// E_square = α²/β² + β²/α² ≥ 2 reads that off the Hessian at the extrema:
// E_square = (c_uu + c_vv)² / (c_uu c_vv − c_uv²) − 2.
//
// Size (FEM normalisation, K f = λ D f): a field with P quasi-dual quads has λ ≈ 2π²P/A, where
// A is the area of the metric D (Σ D_i: the sizing-weighted area when a sizing map is given);
// the quasi-dual edge length is then π√2/√λ.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_EIGENFUNCTION_SELECTION_H
#define CGAL_SPECTRAL_QUADRANGULATION_EIGENFUNCTION_SELECTION_H

#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/Solver_traits.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/feature_lines.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>
#include <CGAL/Spectral_quadrangulation/internal/run_all.h>

#include <CGAL/number_type_config.h>

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// The eigenvalue whose eigenfunctions have about `patches` quasi-dual quads on a surface whose
/// metric has area `area` (Σ D_i of Discrete_operators).
/// \throws Invalid_input unless both are positive and finite.
inline double eigenvalue_for_patches(double area, double patches)
{
  if(!(area > 0) || !std::isfinite(area) || !(patches > 0) || !std::isfinite(patches))
    throw Invalid_input("eigenvalue_for_patches: the area and the number of patches must be positive");
  return 2. * CGAL_PI * CGAL_PI * patches / area;
}

/// The number of patches for `faces` output quads with a d × d grid per patch.
inline double patches_for_faces(double faces, int subdivision)
{
  if(!(faces > 0) || !std::isfinite(faces) || subdivision < 1)
    throw Invalid_input("patches_for_faces: the number of faces must be positive and the subdivision at least 1");
  return faces / (double(subdivision) * subdivision);
}

/// The number of patches for output quads of edge length `h` with a d × d grid per patch (the
/// quasi-dual edge is d·h, a patch covers (d·h)²).
inline double patches_for_edge_length(double area, double h, int subdivision)
{
  if(!(area > 0) || !(h > 0) || !std::isfinite(h) || subdivision < 1)
    throw Invalid_input("patches_for_edge_length: the area and the edge length must be positive and the subdivision at least 1");
  const double edge = h * subdivision;
  return area / (edge * edge);
}

/// E_square over a set of extrema.
struct Square_score
{
  double mean = 0, p90 = 0;          ///< over the extrema with a definite Hessian
  std::size_t extrema = 0;           ///< where it was evaluated
  std::size_t indefinite = 0;        ///< "extrema" with c_uu c_vv − c_uv² ≤ 0, skipped
};

/// E_square of `f` at `vertices` (extrema of f), from the fitted Hessians of `ops`.
/// \throws Invalid_input if `f` does not have one value per vertex.
inline Square_score square_score(const Discrete_operators& ops, const Eigen::VectorXd& f,
                                 const std::vector<std::size_t>& vertices)
{
  if(static_cast<std::size_t>(f.size()) != ops.number_of_vertices())
    throw Invalid_input("square_score: the field has " + std::to_string(f.size()) + " values for " +
                        std::to_string(ops.number_of_vertices()) + " vertices");
  Square_score S;
  std::vector<double> E;
  const Eigen::VectorXd c_uu = ops.taylor.Q_uu * f, c_uv = ops.taylor.Q_uv * f, c_vv = ops.taylor.Q_vv * f;
  for(std::size_t v : vertices)
  {
    if(v >= ops.number_of_vertices()) throw Invalid_input("square_score: vertex " + std::to_string(v) + " does not exist");
    const Eigen::Index i = static_cast<Eigen::Index>(v);
    const double uu = c_uu[i], uv = c_uv[i], vv = c_vv[i];
    const double det = uu * vv - uv * uv;
    if(!(det > 0)) { ++S.indefinite; continue; }
    E.push_back((uu + vv) * (uu + vv) / det - 2.);
  }
  S.extrema = E.size();
  if(E.empty()) return S;
  for(double e : E) S.mean += e / static_cast<double>(E.size());
  std::sort(E.begin(), E.end());
  S.p90 = E[static_cast<std::size_t>(std::floor(0.9 * static_cast<double>(E.size() - 1)))];
  return S;
}


/// One candidate of the selection and its scores.
struct Candidate_score
{
  double eigenvalue = 0;
  std::size_t saddles = 0;        ///< of its simplified complex (= quasi-dual patches)
  /// Its quasi-dual atlas was built. Atlases are built in the order of the candidates' values
  /// until one is valid (only validity needs the atlas; the scores need its nodes only).
  bool checked = false;
  bool valid = false;             ///< it was checked and its quasi-dual atlas is valid
  double e_square = 0;            ///< mean E_square at its extrema (when its nodes could be placed)
  std::size_t border_nodes = 0;   ///< of its layout (idem)
  std::size_t excess_valence = 0; ///< sum over its interior nodes of (valence − 6) where positive
};

/// The selected eigenfunction (Huang et al. 2008 §3.2) and the scores of every candidate.
struct Eigenfunction_selection
{
  std::vector<Candidate_score> candidates;
  std::size_t chosen = 0;                  ///< index in `candidates`
  Eigen::VectorXd f;                       ///< the chosen eigenfunction (D-normalised)
  Eigen::VectorXd field;                   ///< the field its complex was built on (f, amplitude-normalised)
  double eigenvalue = 0, e_square = 0;
  bool within_tolerance = false;           ///< its saddle count is within ±15 % of the target
  std::optional<Quasi_dual_atlas> atlas;   ///< its atlas, with the subdivision asked for
  /// The next best candidates within the size tolerance (best first) but those found not valid:
  /// a caller whose quads miss part of the surface may try them (checking the validity of the
  /// atlas of those not `checked`).
  struct Alternative
  {
    std::size_t chosen = 0;                ///< index in `candidates`
    double eigenvalue = 0, e_square = 0;
    Eigen::VectorXd field;                 ///< amplitude-normalised, as `field`
  };
  std::vector<Alternative> alternatives;
  double seconds_eigenfunctions = 0, seconds_scoring = 0;
};

namespace internal {

// The patches of the quasi-dual atlas of msc: its saddles but those on the border (which the
// atlas collapses).
template <class TriangleMesh>
std::size_t layout_patches(const Morse_smale_complex<TriangleMesh>& msc)
{
  std::size_t n = 0;
  for(std::size_t e : msc.saddles()) n += msc.triangle_complex().edge_faces[e][1] != no_cell;
  return n;
}

// On a mesh with border, the border nodes of one quad away from the border's corners removed
// (Morse_smale_complex::remove_flat_border_nodes; corners: border_corners at 45°; no border side
// left bent by more than a tenth of its chord), then the
// extrema this leaves with fewer than three arcs, and the maxima of two border saddles (three
// passes at most). Such a node is a 180° quad corner no relaxation opens: on the ten random fields
// of atlas/fine_random_fields_with_border (800–2000 quads each) 188 inverted quads were left
// after the collapses, 17 with this.
template <class TriangleMesh, class NamedParameters>
std::size_t remove_flat_border_nodes(Morse_smale_complex<TriangleMesh>& msc, const TriangleMesh& tm,
                                     const NamedParameters& np, const std::vector<char>& keep = {})
{
  bool border_saddle = false;
  for(std::size_t e : msc.saddles()) border_saddle = border_saddle || msc.triangle_complex().edge_faces[e][1] == no_cell;
  if(!border_saddle) return 0;   // no border, or no node on it
  const std::vector<char> corner = border_corners(tm, 45., 2, np);
  const std::vector<std::array<double, 3>> points = vertex_points(tm, np);
  std::size_t removed = 0;
  for(int pass = 0; pass < 3; ++pass)
  {
    const std::size_t r = msc.remove_flat_border_nodes(corner, points);
    if(r == 0) break;
    removed += r;
    msc.remove_low_valence_extrema(3, keep);
    msc.separate_border_saddles();
  }
  return removed;
}

// The complex of f cancelled down to about `target` patches, without extrema of valence < 3, nor
// maxima reached by two border saddles, nor border nodes of one quad away from the border's
// corners (Morse_smale_complex::remove_flat_border_nodes); as the removal takes saddles too (and border saddles
// make no patch), a complex left more than 10 % short is built again with the shortfall added
// to the target (twice at most; on `mesh` when given, else the mesh's connectivity). Extrema of valence two on vertices marked in `keep` stay (see
// Morse_smale_complex::remove_low_valence_extrema), and with `keep_pairs` the persistence order
// cancels no marked extremum either.
template <class TriangleMesh, class NamedParameters>
Morse_smale_complex<TriangleMesh> simplified_complex(const TriangleMesh& tm, const Eigen::VectorXd& f, std::size_t target,
                                                     const NamedParameters& np, const std::vector<char>& keep = {},
                                                     bool keep_pairs = false,
                                                     std::shared_ptr<const Mesh_connectivity> mesh = nullptr)
{
  if(!mesh) mesh = Morse_smale_complex<TriangleMesh>::make_connectivity(tm, np);
  std::size_t aim = target;
  for(int round = 0;; ++round)
  {
    Morse_smale_complex<TriangleMesh> msc(mesh, tm, f, np);
    msc.simplify(1.0, aim, keep_pairs ? keep : std::vector<char>());
    msc.remove_low_valence_extrema(3, keep);
    msc.separate_border_saddles();
    remove_flat_border_nodes(msc, tm, np, keep);
    const std::size_t patches = layout_patches(msc);
    if(10 * patches >= 9 * target || round == 2) return msc;
    aim += target - patches;
  }
}

/// The columns of F divided by their local amplitude √(S f²), S the heat smoothing (D + tK)⁻¹D
/// with t = 1.5 (2π/√λ)² (one factorization for the band). Less smoothing follows the field's
/// own nodal pattern (t = ¼ (2π/√λ)²: sphere Hausdorff 1.4 → 2.8 %), more lets the localization
/// back (t = 4 (2π/√λ)²: the sizing test's density ratio 6–7 instead of 4). Eigenfunctions
/// localize (with a sizing map of ½ on half a sphere 97 % of their energy sits in that half), and
/// a persistence order then cancels every critical pair where the amplitude is low: on the
/// normalised field the count follows the metric.
template <class NamedParameters>
Eigen::MatrixXd amplitude_normalized(const Discrete_operators& ops, const Eigen::MatrixXd& F, double lambda,
                                     const NamedParameters& np)
{
  const double t = 1.5 * 4. * CGAL_PI * CGAL_PI / (std::max)(lambda, 1e-300);
  Eigen::SparseMatrix<double> A = ops.mass_matrix() + t * ops.K;
  auto solver = make_smoothing_solver(np);
  solver.factor(A, "amplitude smoothing");
  Eigen::MatrixXd B(F.rows(), F.cols());
  for(Eigen::Index c = 0; c < F.cols(); ++c) B.col(c) = ops.D.cwiseProduct(F.col(c).cwiseProduct(F.col(c)));
  const Eigen::MatrixXd energy = solver.solve_block(B);   // all columns in one solve
  Eigen::MatrixXd G(F.rows(), F.cols());
  for(Eigen::Index c = 0; c < F.cols(); ++c)
  {
    const double floor = 1e-12 * energy.col(c).cwiseAbs().maxCoeff() + 1e-300;
    G.col(c) = F.col(c).cwiseQuotient(energy.col(c).cwiseMax(floor).cwiseSqrt());
  }
  return G;
}

} // namespace internal

/// Chooses the eigenfunction of (K, D) for a layout of about `patches` quads: a band of
/// `candidates` eigenpairs near λ = 2π²P/A (A = Σ D_i: the sizing map counts); each simplified
/// to P saddles (on the field divided by its local amplitude, so that the count follows the
/// metric where eigenfunctions localize); among those with a valid quasi-dual atlas whose count is within ±15 % of P, the
/// lowest mean E_square + 4 × (relative miss in count), else the nearest in count. The saddle count grows like λ, so a band
/// whose counts all miss is re-centred at λ·P/count, and one without any valid atlas at 2λ (twice at most).
/// \param tm the triangle mesh of `ops`
/// \param ops its discrete operators
/// \param patches the layout size wanted (quads of the quasi-dual complex)
/// \param candidates the band's size
/// \param subdivision d, for the atlases of the candidates
/// \param normalize_amplitude build the complexes on f over its local amplitude (default true)
/// \param np optional named parameters:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{eigen_solver_traits} a model of `SpectralEigenSolverTraits`; default
///     `Default_eigen_solver_traits`.\cgalParamNEnd
///   \cgalParamNBegin{sparse_linear_solver} a model of `SparseLinearAlgebraWithFactorTraits_d`
///     (the amplitude normalisation; CHOLMOD's supernodal one is replaced by its simplicial one,
///     see make_smoothing_solver()); default `Default_sparse_linear_solver`.\cgalParamNEnd
///   \cgalParamNBegin{vertex_index_map, face_index_map} as in CGAL; default: the mesh's own.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_input for a non-positive size, fewer than 2 candidates or a subdivision < 1.
template <class TriangleMesh, class NamedParameters = parameters::Default_named_parameters>
Eigenfunction_selection select_eigenfunction(const TriangleMesh& tm, const Discrete_operators& ops, double patches,
                                             std::size_t candidates, int subdivision = 1,
                                             const NamedParameters& np = parameters::default_values(),
                                             bool normalize_amplitude = true)
{
  typedef std::chrono::steady_clock Clock;
  if(!(patches > 0) || !std::isfinite(patches)) throw Invalid_input("select_eigenfunction: the number of patches must be positive");
  if(candidates < 2) throw Invalid_input("select_eigenfunction: at least 2 candidate eigenfunctions are needed");
  if(subdivision < 1) throw Invalid_input("select_eigenfunction: the subdivision must be at least 1");
  // a layout must cut the border into sides of about a patch's size: border nodes ≈ its length
  // over a patch side (face.off: one candidate of three had 2 border nodes for 46–60 expected, and
  // its quads along the border were 15 times too long)
  double border_length = 0;
  {
    const auto vpm = parameters::choose_parameter(parameters::get_parameter(np, internal_np::vertex_point),
                                                  CGAL::get_const_property_map(CGAL::vertex_point, tm));
    for(auto h : halfedges(tm))
      if(is_border(h, tm))
      {
        const auto& p = get(vpm, source(h, tm));
        const auto& q = get(vpm, target(h, tm));
        const double dx = CGAL::to_double(q.x()) - CGAL::to_double(p.x()), dy = CGAL::to_double(q.y()) - CGAL::to_double(p.y()),
                     dz = CGAL::to_double(q.z()) - CGAL::to_double(p.z());
        border_length += std::sqrt(dx * dx + dy * dy + dz * dz);
      }
  }
  Eigenfunction_selection S;
  // one connectivity for the complexes of all candidates (and all rounds), timed with the scoring
  const auto t_connectivity = Clock::now();
  const std::shared_ptr<const internal::Mesh_connectivity> mesh = Morse_smale_complex<TriangleMesh>::make_connectivity(tm, np);
  S.seconds_scoring = std::chrono::duration<double>(Clock::now() - t_connectivity).count();
  const std::size_t target = static_cast<std::size_t>(std::lround(patches));
  double sigma = eigenvalue_for_patches(ops.D.sum(), patches);
  double best_score = std::numeric_limits<double>::infinity();
  const double expected_border_nodes = border_length / std::sqrt(ops.total_area / patches);
  // a node met by more than 6 quads leaves long spiky quads around it (the map near it is like
  // z^(valence/4)); each quad over 6 costs 0.1 of E_square (knot1: two nodes of valence 9,
  // Hausdorff 5.0 % → 2.9 %; fandisk 2.4 % → 1.7 %; a weight of 0.2 moved torus.off to a worse layout)
  const double excess_weight = 0.1;
  struct Ranked { double value; std::size_t chosen; double eigenvalue, e_square; Eigen::VectorXd field; };
  std::vector<Ranked> ranked;
  for(int attempt = 0; attempt < 3; ++attempt)
  {
    auto t = Clock::now();
    const Eigen_band band = compute_eigen_band(ops, candidates, sigma, np);
    S.seconds_eigenfunctions += std::chrono::duration<double>(Clock::now() - t).count();
    t = Clock::now();
    double nearest_count = 0, nearest_off = std::numeric_limits<double>::infinity();
    const Eigen::MatrixXd fields = normalize_amplitude ? internal::amplitude_normalized(ops, band.vectors, sigma, np) : band.vectors;
    // the value a valid candidate is ranked by: the squarest within the tolerance, a miss in size
    // costing like a little squareness
    auto value_of = [&](const Candidate_score& C) {
      const double off = std::abs(double(C.saddles) - patches) / patches;
      double value = off <= 0.15 ? C.e_square + 4. * off : 1e6 * (1. + off);
      if(double(C.border_nodes) < 0.25 * expected_border_nodes) value += 1e3;   // still better than a size miss
      return value + excess_weight * double(C.excess_valence);
    };
    // candidates are scored independently (in parallel with TBB) on their complexes and the
    // nodes of their layouts; then their atlases are built in the order of their values (the
    // lowest first, band order among equals) until one is valid: the candidate the choice among
    // all valid ones would take, for one atlas instead of one per candidate (they were 60 % of
    // the scoring). Of the complexes only the best so far is kept, for that first atlas.
    std::vector<Candidate_score> scores(band.size());
    std::vector<double> values(band.size(), std::numeric_limits<double>::infinity());
    std::vector<char> placed(band.size(), 0);
    std::optional<Morse_smale_complex<TriangleMesh>> kept;
    std::size_t kept_candidate = band.size();
    std::mutex keeping;
    auto complex_of = [&](std::size_t c) {
      return internal::simplified_complex(tm, Eigen::VectorXd(fields.col(static_cast<Eigen::Index>(c))), target, np, {},
                                          false, mesh);
    };
    auto score = [&](std::size_t c) {
      Candidate_score& C = scores[c];
      C.eigenvalue = band.values[static_cast<Eigen::Index>(c)];
      Morse_smale_complex<TriangleMesh> msc = complex_of(c);
      C.saddles = internal::layout_patches(msc);
      const Quasi_dual_atlas::Node_placement N = Quasi_dual_atlas::place_nodes(msc);
      if(!N.error.empty()) { C.checked = true; return; }   // no valid atlas either
      placed[c] = 1;
      std::vector<std::size_t> extrema(msc.minima());
      for(const auto& node : N.nodes)
        if(node.maximum) extrema.push_back(node.vertex);
      C.e_square = square_score(ops, band.vectors.col(static_cast<Eigen::Index>(c)), extrema).mean;
      for(std::size_t m = 0; m < N.nodes.size(); ++m)
      {
        C.border_nodes += N.nodes[m].on_border;
        if(!N.nodes[m].on_border && N.valence[m] > 6) C.excess_valence += static_cast<std::size_t>(N.valence[m] - 6);
      }
      values[c] = value_of(C);
      const std::lock_guard<std::mutex> lock(keeping);
      if(kept_candidate == band.size() || values[c] < values[kept_candidate] ||
         (values[c] == values[kept_candidate] && c < kept_candidate))
      {
        kept.emplace(std::move(msc));
        kept_candidate = c;
      }
    };
    internal::run_all(band.size(), score);
    std::vector<std::size_t> order;
    for(std::size_t c = 0; c < band.size(); ++c)
      if(placed[c]) order.push_back(c);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
    std::size_t chosen_here = band.size();
    std::optional<Quasi_dual_atlas> chosen_atlas;
    for(std::size_t c : order)
    {
      // past the first valid one only when it misses the size (the band is then re-centred on
      // the valid count nearest to the target)
      if(chosen_here < band.size() && values[chosen_here] < 1e6) break;
      Quasi_dual_atlas atlas = c == kept_candidate ? Quasi_dual_atlas(*kept, subdivision) : Quasi_dual_atlas(complex_of(c), subdivision);
      scores[c].checked = true;
      scores[c].valid = atlas.is_valid();
      if(scores[c].valid && chosen_here == band.size())
      {
        chosen_here = c;
        chosen_atlas.emplace(std::move(atlas));
      }
    }
    kept.reset();
    for(std::size_t c = 0; c < band.size(); ++c)
    {
      const Candidate_score& C = scores[c];
      const double off = std::abs(double(C.saddles) - patches) / patches;
      if(C.valid && off < nearest_off) { nearest_off = off; nearest_count = double(C.saddles); }
      if(placed[c] && !(C.checked && !C.valid) && off <= 0.15)
        ranked.push_back({values[c], S.candidates.size(), C.eigenvalue, C.e_square, fields.col(static_cast<Eigen::Index>(c))});
      if(c == chosen_here && values[c] < best_score)
      {
        best_score = values[c];
        S.chosen = S.candidates.size();
        S.f = band.vectors.col(static_cast<Eigen::Index>(c));
        S.field = fields.col(static_cast<Eigen::Index>(c));
        S.eigenvalue = C.eigenvalue;
        S.e_square = C.e_square;
        S.within_tolerance = off <= 0.15;
        S.atlas = std::move(chosen_atlas);
      }
      S.candidates.push_back(C);
    }
    S.seconds_scoring += std::chrono::duration<double>(Clock::now() - t).count();
    if(best_score < 1e6) break;
    if(nearest_count > 0) sigma *= patches / nearest_count;
    // no valid layout in the band at all (the lowest modes of a small component leave no saddle
    // once extrema of valence < 3 are gone: CGAL's bones): twice the value, more saddles
    else if(!S.atlas) sigma *= 2;
    else break;
  }
  // the runners-up, by score and then band order (stable: deterministic)
  std::stable_sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) { return a.value < b.value; });
  for(const Ranked& r : ranked)
    if(r.chosen != S.chosen)
      S.alternatives.push_back({r.chosen, r.eigenvalue, r.e_square, r.field});
  return S;
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
