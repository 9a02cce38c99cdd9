// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The entry point (DESIGN.md §4): a closed triangle mesh in, a pure-quad mesh out, through the
// stages of the package — operators, a band of eigenfunctions near the eigenvalue of the
// requested size, the Morse–Smale complex of each simplified to that size, the most square of
// them (E_square at the extrema, Huang et al. 2008 §3.2) among those whose quasi-dual atlas is
// valid, the seamless parameterization over it, the d × d grid of every patch, a relaxation.
//
// First version: orientation, alignment, feature lines and node constraints (the constrained
// eigenproblem of issue 4) are not in it yet, nor meshes with a border or several components;
// those are refused with Invalid_input, never half done.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_H
#define CGAL_SPECTRAL_QUADRANGULATION_H

#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/eigenfunction_selection.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/parameterization.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/quad_extraction.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>

#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>

namespace CGAL {
namespace Spectral_quadrangulation {

/// What a call did: sizes, the chosen eigenfunction, the layout, and seconds per stage.
struct Quadrangulation_report
{
  std::size_t input_vertices = 0, input_faces = 0;
  long input_euler = 0;
  std::size_t output_vertices = 0, output_faces = 0;
  int subdivision = 0;
  double target_patches = 0;                  ///< from the requested size
  double eigenvalue = 0;                      ///< of the chosen eigenfunction (FEM normalisation)
  double e_square = 0;                        ///< its mean E_square at the extrema
  std::size_t candidates = 0, candidate = 0;  ///< eigenfunctions tried; the one chosen (in its band)
  std::size_t valid_candidates = 0;           ///< with a valid quasi-dual atlas
  std::size_t patches = 0, nodes = 0;         ///< of the layout (quads = saddles; extrema)
  std::size_t irregular_nodes = 0;            ///< nodes not met by 4 quads
  std::size_t parameterization_folds = 0;     ///< faces left folded after the untangling
  std::size_t unlocated_samples = 0;          ///< grid points no triangle covered
  double seconds_operators = 0, seconds_eigenfunctions = 0, seconds_selection = 0, seconds_parameterization = 0,
         seconds_extraction = 0, seconds_total = 0;
};

namespace internal {
template <class T, class Tag, class Base>
std::true_type named_parameters_test(const CGAL::Named_function_parameters<T, Tag, Base>*);
std::false_type named_parameters_test(...);
template <class T>
struct is_named_parameters : decltype(named_parameters_test(static_cast<const T*>(nullptr))) {};

inline double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}
} // namespace internal

/// Quadrangulates the closed, connected triangle mesh `tm` into `qm` (a model of
/// `MutableFaceGraph`, cleared first; written only when the whole result is valid).
///
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{number_of_faces} output quads wanted; default: the number of input
///     vertices (as in Huang et al. 2008, Table 1). At most one of `number_of_faces`,
///     `number_of_patches`, `target_edge_length` may be given.\cgalParamNEnd
///   \cgalParamNBegin{number_of_patches} layout patches wanted (output quads / d²).\cgalParamNEnd
///   \cgalParamNBegin{target_edge_length} output edge length wanted.\cgalParamNEnd
///   \cgalParamNBegin{subdivision} d, quads per patch side; default 3.\cgalParamNEnd
///   \cgalParamNBegin{number_of_candidate_eigenfunctions} eigenfunctions compared; default 8.\cgalParamNEnd
///   \cgalParamNBegin{sizing_map} vertex → relative edge length (> 0); default 1.\cgalParamNEnd
///   \cgalParamNBegin{vertex_point_map, index maps} as in CGAL.\cgalParamNEnd
///   \cgalParamNBegin{sparse_linear_solver, eigen_solver_traits} see Solver_traits.h.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// `np_out` may give the output's `vertex_point_map`.
/// \throws Invalid_input for a mesh the operators refuse (empty, not triangle, non-manifold,
///   degenerate, non-finite), a mesh with a border or several components, conflicting or
///   non-positive sizes, a subdivision below 1, fewer than 2 candidates.
/// \throws Quadrangulation_failure when no candidate gives a valid layout, or the quads do not
///   form a polygon mesh. `qm` is then untouched.
template <class TriangleMesh, class QuadMesh, class NPin = parameters::Default_named_parameters,
          class NPout = parameters::Default_named_parameters,
          std::enable_if_t<!internal::is_named_parameters<QuadMesh>::value, int> = 0>
Quadrangulation_report spectral_quadrangulate(const TriangleMesh& tm, QuadMesh& qm,
                                              const NPin& np_in = parameters::default_values(),
                                              const NPout& np_out = parameters::default_values())
{
  using parameters::choose_parameter;
  using parameters::get_parameter;
  using parameters::is_default_parameter;
  typedef std::chrono::steady_clock Clock;
  const auto start = Clock::now();
  Quadrangulation_report R;
  R.input_vertices = num_vertices(tm);
  R.input_faces = num_faces(tm);
  R.input_euler = static_cast<long>(num_vertices(tm)) - static_cast<long>(num_edges(tm)) + static_cast<long>(num_faces(tm));

  // size parameters
  constexpr int given = int(!is_default_parameter<NPin, internal_np::number_of_faces_t>::value) +
                        int(!is_default_parameter<NPin, internal_np::number_of_patches_t>::value) +
                        int(!is_default_parameter<NPin, internal_np::target_edge_length_t>::value);
  if(given > 1)
    internal::throw_invalid_input("give at most one of number_of_faces, number_of_patches and target_edge_length");
  const int d = choose_parameter(get_parameter(np_in, internal_np::subdivision), 3);
  if(d < 1) internal::throw_invalid_input("the subdivision must be at least 1, not " + std::to_string(d));
  const std::size_t candidates = choose_parameter(get_parameter(np_in, internal_np::number_of_candidate_eigenfunctions), std::size_t(8));
  if(candidates < 2) internal::throw_invalid_input("at least 2 candidate eigenfunctions are needed");
  R.subdivision = d;

  // the operators check the mesh (and leave it untouched when they refuse it)
  auto t = Clock::now();
  const Discrete_operators ops = compute_discrete_operators(tm, np_in);
  for(auto h : halfedges(tm))
    if(is_border(h, tm)) internal::throw_invalid_input("the mesh has a border: only closed meshes are handled yet");
  {
    const auto fim = CGAL::get_initialized_face_index_map(tm, np_in);
    std::vector<std::size_t> component(num_faces(tm));
    const std::size_t count = Polygon_mesh_processing::connected_components(
      tm, boost::make_iterator_property_map(component.begin(), fim), CGAL::parameters::face_index_map(fim));
    if(count != 1)
      internal::throw_invalid_input("the mesh has " + std::to_string(count) + " components: only one is handled yet");
  }
  double patches;
  if constexpr(!is_default_parameter<NPin, internal_np::number_of_patches_t>::value)
    patches = double(get_parameter(np_in, internal_np::number_of_patches));
  else if constexpr(!is_default_parameter<NPin, internal_np::target_edge_length_t>::value)
    patches = patches_for_edge_length(ops.total_area, double(get_parameter(np_in, internal_np::target_edge_length)), d);
  else
    patches = patches_for_faces(double(choose_parameter(get_parameter(np_in, internal_np::number_of_faces), double(num_vertices(tm)))), d);
  if(!(patches > 0) || !std::isfinite(patches)) internal::throw_invalid_input("the requested size must be positive and finite");
  // fewer than a cube's six patches has no quad layout of a closed surface; more than a tenth of
  // the vertices cannot be resolved by the mesh
  patches = (std::min)((std::max)(patches, 6.), (std::max)(6., 0.1 * double(num_vertices(tm))));
  R.target_patches = patches;
  R.seconds_operators = internal::seconds_between(t, Clock::now());

  Eigenfunction_selection selection = select_eigenfunction(tm, ops, patches, candidates, d, np_in);
  R.candidates = selection.candidates.size();
  for(const Candidate_score& c : selection.candidates) R.valid_candidates += c.valid;
  R.seconds_eigenfunctions = selection.seconds_eigenfunctions;
  R.seconds_selection = selection.seconds_scoring;
  if(!selection.atlas)
    throw Quadrangulation_failure("no candidate eigenfunction gives a valid quasi-dual layout (" + std::to_string(R.candidates) +
                                  " tried)");
  R.e_square = selection.e_square;
  R.eigenvalue = selection.eigenvalue;
  t = Clock::now();
  R.candidate = selection.chosen;
  const Quasi_dual_atlas& atlas = *selection.atlas;
  R.patches = atlas.number_of_quads();
  R.nodes = atlas.number_of_nodes();
  for(std::size_t n = 0; n < atlas.number_of_nodes(); ++n) R.irregular_nodes += atlas.node_valence(n) != 4;
  R.seconds_selection += internal::seconds_between(t, Clock::now());

  // parameterization, grid, relaxation
  const Layout_geometry G = make_layout_geometry(tm, np_in);
  const Seamless_parameterization S = compute_seamless_parameterization(atlas, G, true, np_in);
  R.parameterization_folds = S.flipped_faces;
  R.seconds_parameterization = S.seconds;
  t = Clock::now();
  Quad_soup soup = extract_quad_soup(atlas, S, G);
  relax_quad_soup(soup, atlas.complex(), G, 3);
  R.unlocated_samples = soup.unlocated_samples;
  quad_soup_to_mesh(soup, qm, np_out);
  R.seconds_extraction = internal::seconds_between(t, Clock::now());
  R.output_vertices = num_vertices(qm);
  R.output_faces = num_faces(qm);
  R.seconds_total = internal::seconds_between(start, Clock::now());
  return R;
}

/// In place: `mesh` (closed, connected, triangles) is replaced by its quadrangulation; on any
/// exception it is left unchanged. Named parameters as for the two-mesh overload.
template <class PolygonMesh, class NP = parameters::Default_named_parameters,
          std::enable_if_t<internal::is_named_parameters<NP>::value, int> = 0>
Quadrangulation_report spectral_quadrangulate(PolygonMesh& mesh, const NP& np = parameters::default_values())
{
  PolygonMesh quads;
  const Quadrangulation_report R = spectral_quadrangulate(mesh, quads, np);
  mesh = std::move(quads);
  return R;
}

} // namespace Spectral_quadrangulation

using Spectral_quadrangulation::spectral_quadrangulate;

} // namespace CGAL

#endif
