// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// The entry point (DESIGN.md §4): a triangle mesh in (closed or with border), a pure-quad mesh out, through the
// stages of the package — operators, a band of eigenfunctions near the eigenvalue of the
// requested size, the Morse–Smale complex of each simplified to that size, the most square of
// them (E_square at the extrema, Huang et al. 2008 §3.2) among those whose quasi-dual atlas is
// valid, the seamless parameterization over it, the d × d grid of every patch, a relaxation.
//
// The selected eigenfunction is then twisted by the constrained eigenproblem (orientation along
// the user's or the automatic cross field, alignment to feature lines, node constraints), and
// the constrained field's layout replaces the selection's when it is valid and of the size asked.
// Several components are quadrangulated one by one. On a mesh with border the complex is the
// Neumann one (the half of the doubled surface's), the border made of quad sides by the atlas,
// and the border vertices slide along them.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_H
#define CGAL_SPECTRAL_QUADRANGULATION_H

#include <CGAL/Spectral_quadrangulation/Default_visitor.h>
#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/constrained_eigenproblem.h>
#include <CGAL/Spectral_quadrangulation/direction_field.h>
#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/eigenfunction_selection.h>
#include <CGAL/Spectral_quadrangulation/exceptions.h>
#include <CGAL/Spectral_quadrangulation/feature_lines.h>
#include <CGAL/Spectral_quadrangulation/parameterization.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/Spectral_quadrangulation/quad_extraction.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/boost/graph/Face_filtered_graph.h>
#include <CGAL/boost/graph/copy_face_graph.h>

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
  std::size_t components = 1;                 ///< quadrangulated one by one
  std::size_t output_vertices = 0, output_faces = 0;
  int subdivision = 0;
  double target_patches = 0;                  ///< from the requested size
  double eigenvalue = 0;                      ///< of the chosen eigenfunction (FEM normalisation)
  double e_square = 0;                        ///< its mean E_square at the extrema
  std::size_t candidates = 0, candidate = 0;  ///< eigenfunctions tried; the one chosen (in its band)
  std::size_t valid_candidates = 0;           ///< with a valid quasi-dual atlas
  std::size_t patches = 0, nodes = 0;         ///< of the layout (quads = saddles; extrema)
  std::size_t irregular_nodes = 0;            ///< nodes not met by 4 quads (2 on the border)
  std::size_t parameterization_folds = 0;     ///< faces left folded after the untangling
  std::size_t unlocated_samples = 0;          ///< grid points no triangle covered
  std::size_t feature_edges = 0, feature_corners = 0; ///< of the feature lines used for alignment
  bool constrained = false;                   ///< the constrained eigenproblem was solved
  bool constrained_layout = false;            ///< and its field's layout was used (else the selection's)
  std::size_t iterations = 0;                 ///< of the constrained eigenproblem
  bool converged = false;
  double orientation_energy = 0, alignment_energy = 0, residual_energy = 0; ///< of the field used
  std::size_t direction_singularities = 0;    ///< of the automatic cross field
  double seconds_operators = 0, seconds_direction_field = 0, seconds_eigenfunctions = 0, seconds_selection = 0,
         seconds_constrained = 0, seconds_parameterization = 0, seconds_extraction = 0, seconds_total = 0;
};

namespace internal {
template <class T, class Tag, class Base>
std::true_type named_parameters_test(const CGAL::Named_function_parameters<T, Tag, Base>*);
std::false_type named_parameters_test(...);
template <class T>
struct is_named_parameters : decltype(named_parameters_test(static_cast<const T*>(nullptr))) {};

// An edge → bool map over the edges' indices (feature edges detected or copied here).
template <class EdgeIndexMap>
struct Edge_flags
{
  typedef typename boost::property_traits<EdgeIndexMap>::key_type key_type;
  typedef bool value_type;
  typedef bool reference;
  typedef boost::read_write_property_map_tag category;
  std::shared_ptr<std::vector<char>> flag;
  EdgeIndexMap index;
  friend bool get(const Edge_flags& m, const key_type& e) { return (*m.flag)[get(m.index, e)] != 0; }
  friend void put(const Edge_flags& m, const key_type& e, bool b) { (*m.flag)[get(m.index, e)] = b ? 1 : 0; }
};

inline double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}
} // namespace internal

namespace internal {

// One connected component; `share` of the requested number of faces or patches goes to it.
template <class TriangleMesh, class QuadMesh, class NPin, class NPout>
Quadrangulation_report quadrangulate_component(const TriangleMesh& tm, QuadMesh& qm, const NPin& np_in,
                                               const NPout& np_out, double share)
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

  // orientation is on by default only with a user direction map: with the automatic field it
  // halves the irregular nodes (knot1 188 → 61, rocker-arm 554 → 513) but the output does not
  // follow the field yet (torus.off: 19° mean deviation of the quad edges, Hausdorff on knot1
  // 2.0 → 6.1 %), so it is asked for explicitly
  constexpr bool user_direction = !is_default_parameter<NPin, internal_np::direction_map_t>::value;
  const double w1 = choose_parameter(get_parameter(np_in, internal_np::orientation_weight), user_direction ? 0.5 : 0.);
  const double w2 = choose_parameter(get_parameter(np_in, internal_np::alignment_weight), 1.0);
  if(!(w1 >= 0) || !(w2 >= 0) || !std::isfinite(w1) || !std::isfinite(w2))
    internal::throw_invalid_input("the orientation and alignment weights must be finite and non-negative");
  if(!choose_parameter(get_parameter(np_in, internal_np::use_quasi_dual_complex), true))
    internal::throw_invalid_input("only the quasi-dual complex is implemented (use_quasi_dual_complex(false) is not)");

  // progress and cancellation: asked before and after every stage (never once qm is written)
  Default_visitor default_visitor;
  auto&& given_visitor = choose_parameter(parameters::get_parameter_reference(np_in, internal_np::visitor), default_visitor);
  typedef std::remove_reference_t<decltype(given_visitor)> Given_visitor;
  // one given by value is stored const in the pack: its copy is used (std::ref keeps the caller's)
  std::conditional_t<std::is_const_v<Given_visitor>, std::remove_cv_t<Given_visitor>, Given_visitor&> visitor = given_visitor;
  auto check_stop = [&](Quadrangulation_stage s, bool after) {
    if(visitor.should_stop())
      throw Quadrangulation_cancelled(std::string("cancelled by the visitor ") + (after ? "after " : "before ") + stage_name(s));
  };
  auto begin_stage = [&](Quadrangulation_stage s) { check_stop(s, false); visitor.stage_started(s); };
  auto end_stage = [&](Quadrangulation_stage s, double seconds) { visitor.stage_finished(s, seconds); check_stop(s, true); };

  // the operators check the mesh (and leave it untouched when they refuse it)
  begin_stage(Quadrangulation_stage::operators);
  auto t = Clock::now();
  Discrete_operators ops = Spectral_quadrangulation::compute_discrete_operators(tm, np_in);
  if(num_vertices(tm) < 2 * candidates + 2)
    internal::throw_invalid_input("the mesh has " + std::to_string(num_vertices(tm)) + " vertices: too few for a band of " +
                                  std::to_string(candidates) + " eigenfunctions (at least " + std::to_string(2 * candidates + 2) +
                                  " are needed)");
  double patches;
  if constexpr(!is_default_parameter<NPin, internal_np::number_of_patches_t>::value)
    patches = share * double(get_parameter(np_in, internal_np::number_of_patches));
  else if constexpr(!is_default_parameter<NPin, internal_np::target_edge_length_t>::value)
    patches = patches_for_edge_length(ops.total_area, double(get_parameter(np_in, internal_np::target_edge_length)), d);
  else
    patches = patches_for_faces(is_default_parameter<NPin, internal_np::number_of_faces_t>::value
                                  ? double(num_vertices(tm))
                                  : share * double(choose_parameter(get_parameter(np_in, internal_np::number_of_faces), 1.)), d);
  if(!(patches > 0) || !std::isfinite(patches)) internal::throw_invalid_input("the requested size must be positive and finite");
  // fewer than a cube's six patches has no quad layout of a closed surface; more than one per
  // eight vertices cannot be resolved by the mesh (a tenth capped the default d = 3 at 0.9 V faces)
  patches = (std::min)((std::max)(patches, 6.), (std::max)(6., 0.125 * double(num_vertices(tm))));
  R.target_patches = patches;

  // feature lines: the user's edge map, else CGAL's detection when `feature_angle` is given
  const auto eim = internal::edge_index_map_of(tm, np_in);
  internal::Edge_flags<std::decay_t<decltype(eim)>> flags{std::make_shared<std::vector<char>>(num_edges(tm), 0), eim};
  Feature_lines lines;
  if constexpr(!is_default_parameter<NPin, internal_np::edge_is_constrained_t>::value)
  {
    const auto user = get_parameter(np_in, internal_np::edge_is_constrained);
    for(auto e : edges(tm)) put(flags, e, bool(get(user, e)));
    lines = chain_feature_lines(tm, flags, np_in);
  }
  else if constexpr(!is_default_parameter<NPin, internal_np::feature_angle_t>::value)
    lines = detect_feature_lines(tm, double(get_parameter(np_in, internal_np::feature_angle)), flags, np_in);
  R.feature_edges = lines.number_of_edges;
  R.feature_corners = lines.corners.size();
  std::vector<std::size_t> nodes;
  if constexpr(!is_default_parameter<NPin, internal_np::node_vertices_t>::value)
  {
    const auto vim = CGAL::get_initialized_vertex_index_map(tm, np_in);
    for(auto v : get_parameter(np_in, internal_np::node_vertices)) nodes.push_back(get(vim, v));
  }
  R.seconds_operators = internal::seconds_between(t, Clock::now());
  end_stage(Quadrangulation_stage::operators, R.seconds_operators);

  // orientation: the user's direction map (already in the frames), else the automatic cross field
  Eigen::VectorXd orientation_weights;
  if(!user_direction && w1 > 0)
  {
    begin_stage(Quadrangulation_stage::direction_field);
    t = Clock::now();
    const Direction_field F = compute_direction_field(tm, parameters::combine(np_in, parameters::edge_is_constrained_map(flags)));
    orient_frames(ops, F.angle);
    orientation_weights = F.anisotropy;
    R.direction_singularities = F.number_of_singularities;
    R.seconds_direction_field = internal::seconds_between(t, Clock::now());
    end_stage(Quadrangulation_stage::direction_field, R.seconds_direction_field);
  }
  if constexpr(!is_default_parameter<NPin, internal_np::direction_weight_map_t>::value)
  {
    const auto wmap = get_parameter(np_in, internal_np::direction_weight_map);
    const auto vim = CGAL::get_initialized_vertex_index_map(tm, np_in);
    orientation_weights.resize(static_cast<Eigen::Index>(num_vertices(tm)));
    for(auto v : vertices(tm))
    {
      const double w = double(get(wmap, v));
      if(!(w >= 0) || !std::isfinite(w))
        internal::throw_invalid_input("direction_weight_map gives " + std::to_string(w) + " at vertex " + std::to_string(get(vim, v)));
      orientation_weights[static_cast<Eigen::Index>(get(vim, v))] = w;
    }
  }

  begin_stage(Quadrangulation_stage::eigenfunction_selection);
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
  end_stage(Quadrangulation_stage::eigenfunction_selection, R.seconds_eigenfunctions + R.seconds_selection);

  // the constrained eigenproblem from the selected eigenfunction; its layout is used when valid
  // and within ±15 % of the size (else the selection's, reported)
  std::optional<Quasi_dual_atlas> constrained_atlas;
  const bool align = w2 > 0 && lines.number_of_edges > 0;
  if(w1 > 0 || align || !nodes.empty())
  {
    begin_stage(Quadrangulation_stage::constrained_eigenproblem);
    t = Clock::now();
    Constrained_eigenproblem_options o;
    o.orientation_weight = w1;
    o.alignment_weight = align ? w2 : 0.;
    o.frame_rotation = 0.25 * CGAL_PI;
    o.orientation_weights = orientation_weights;
    if(align) o.alignment = feature_alignment(tm, lines, np_in);
    o.node_vertices = nodes;
    const Constrained_eigenfunction C = solve_constrained_eigenproblem(ops, selection.eigenvalue, selection.f, o, np_in);
    R.constrained = true;
    R.iterations = C.iterations;
    R.converged = C.converged;
    const Eigen::VectorXd g = internal::amplitude_normalized(ops, Eigen::MatrixXd(C.f), selection.eigenvalue, np_in).col(0);
    const Morse_smale_complex<TriangleMesh> msc =
      internal::simplified_complex(tm, g, static_cast<std::size_t>(std::lround(patches)), np_in);
    Quasi_dual_atlas candidate(msc, d);
    if(candidate.is_valid() && std::abs(double(internal::layout_patches(msc)) - patches) <= 0.15 * patches)
    {
      constrained_atlas = std::move(candidate);
      R.constrained_layout = true;
      R.orientation_energy = C.orientation_energy;
      R.alignment_energy = C.alignment_energy;
      R.residual_energy = C.residual_energy;
    }
    R.seconds_constrained = internal::seconds_between(t, Clock::now());
    end_stage(Quadrangulation_stage::constrained_eigenproblem, R.seconds_constrained);
  }

  t = Clock::now();
  R.candidate = selection.chosen;
  const Quasi_dual_atlas& atlas = constrained_atlas ? *constrained_atlas : *selection.atlas;
  R.patches = atlas.number_of_quads();
  R.nodes = atlas.number_of_nodes();
  for(std::size_t n = 0; n < atlas.number_of_nodes(); ++n)
    R.irregular_nodes += atlas.node_valence(n) != (atlas.node(n).on_border ? 2 : 4);
  R.seconds_selection += internal::seconds_between(t, Clock::now());

  // parameterization, grid, relaxation
  begin_stage(Quadrangulation_stage::parameterization);
  const Layout_geometry G = make_layout_geometry(tm, np_in);
  const Seamless_parameterization S = compute_seamless_parameterization(atlas, G, true, np_in);
  R.parameterization_folds = S.flipped_faces;
  R.seconds_parameterization = S.seconds;
  end_stage(Quadrangulation_stage::parameterization, R.seconds_parameterization);
  begin_stage(Quadrangulation_stage::extraction);
  t = Clock::now();
  Quad_soup soup = extract_quad_soup(atlas, S, G);
  relax_quad_soup(soup, atlas.complex(), G, 3);
  R.unlocated_samples = soup.unlocated_samples;
  quad_soup_to_mesh(soup, qm, np_out);
  R.seconds_extraction = internal::seconds_between(t, Clock::now());
  visitor.stage_finished(Quadrangulation_stage::extraction, R.seconds_extraction);
  R.output_vertices = num_vertices(qm);
  R.output_faces = num_faces(qm);
  R.seconds_total = internal::seconds_between(start, Clock::now());
  return R;
}

} // namespace internal

/// Quadrangulates the triangle mesh `tm` (closed or with border) into `qm` (a model of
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
///   \cgalParamNBegin{direction_map} vertex → `Vector_3`: the quads' edges follow it (projected
///     to the tangent planes, as a cross field); default: the automatic cross field of
///     `compute_direction_field()` (principal curvatures, smoothed, tangent to features).\cgalParamNEnd
///   \cgalParamNBegin{direction_weight_map} vertex → weight ≥ 0 of the orientation there; default:
///     the curvature anisotropy with the automatic field, 1 with a user field.\cgalParamNEnd
///   \cgalParamNBegin{orientation_weight} w1 ≥ 0 (Huang et al. 2008 eq. 13); default 0.5 with a
///     `direction_map`, else 0 (the automatic field is used only when w1 > 0 is asked).\cgalParamNEnd
///   \cgalParamNBegin{alignment_weight} w2 ≥ 0; default 1.0.\cgalParamNEnd
///   \cgalParamNBegin{edge_is_constrained_map} edge → bool: feature edges the layout is aligned
///     to; default: none, or the sharp edges when `feature_angle` is given.\cgalParamNEnd
///   \cgalParamNBegin{feature_angle} dihedral angle (degrees) above which an edge is a feature
///     (CGAL's `detect_sharp_edges`); default: no detection.\cgalParamNEnd
///   \cgalParamNBegin{node_vertices} a range of vertices that must be critical points of the
///     field (eq. 16); default: none.\cgalParamNEnd
///   \cgalParamNBegin{use_quasi_dual_complex} must be true (the default): the primal complex is
///     not implemented.\cgalParamNEnd
///   \cgalParamNBegin{vertex_point_map, index maps} as in CGAL.\cgalParamNEnd
///   \cgalParamNBegin{sparse_linear_solver, eigen_solver_traits} see Solver_traits.h.\cgalParamNEnd
///   \cgalParamNBegin{visitor} told when each stage starts and ends, asked whether to stop
///     (see Default_visitor.h; pass `std::ref(v)` to keep its state). Default: none.\cgalParamNEnd
/// \cgalNamedParamsEnd
/// `np_out` may give the output's `vertex_point_map`.
/// \throws Invalid_input for a mesh the operators refuse (empty, not triangle, non-manifold,
///   degenerate, non-finite), several components together with per-element
///   maps or index maps in `np_in` (each component is otherwise quadrangulated on its own, the
///   requested size shared by area), conflicting or
///   non-positive sizes, a subdivision below 1, fewer than 2 candidates.
/// \throws Quadrangulation_cancelled when the visitor asked to stop; `qm` is then untouched.
/// \throws Quadrangulation_failure when no candidate gives a valid layout, or the quads do not
///   form a polygon mesh. `qm` is then untouched.
template <class TriangleMesh, class QuadMesh, class NPin = parameters::Default_named_parameters,
          class NPout = parameters::Default_named_parameters,
          std::enable_if_t<!internal::is_named_parameters<QuadMesh>::value, int> = 0>
Quadrangulation_report spectral_quadrangulate(const TriangleMesh& tm, QuadMesh& qm,
                                              const NPin& np_in = parameters::default_values(),
                                              const NPout& np_out = parameters::default_values())
{
  using parameters::is_default_parameter;
  const auto fim = CGAL::get_initialized_face_index_map(tm, np_in);
  std::vector<std::size_t> component(num_faces(tm));
  const std::size_t count =
    num_faces(tm) == 0 ? 1
                       : Polygon_mesh_processing::connected_components(
                           tm, boost::make_iterator_property_map(component.begin(), fim), CGAL::parameters::face_index_map(fim));
  if(count == 1) return internal::quadrangulate_component(tm, qm, np_in, np_out, 1.);

  // several components: each copied out and quadrangulated alone (same types: no new
  // instantiation), the quads gathered, `qm` written at the end only
  constexpr bool per_element_maps =
    !is_default_parameter<NPin, internal_np::vertex_point_t>::value || !is_default_parameter<NPin, internal_np::vertex_index_t>::value ||
    !is_default_parameter<NPin, internal_np::face_index_t>::value || !is_default_parameter<NPin, internal_np::sizing_map_t>::value ||
    !is_default_parameter<NPin, internal_np::direction_map_t>::value ||
    !is_default_parameter<NPin, internal_np::direction_weight_map_t>::value ||
    !is_default_parameter<NPin, internal_np::edge_is_constrained_t>::value ||
    !is_default_parameter<NPin, internal_np::node_vertices_t>::value ||
    !is_default_parameter<NPin, internal_np::edge_length_map_t>::value;
  if(per_element_maps)
    internal::throw_invalid_input("the mesh has " + std::to_string(count) +
                                  " components: per-element maps (points, indices, sizes, directions, features, nodes) are "
                                  "only handled on a connected mesh yet");
  // the operators check the whole mesh first, so that a bad element is named in the input's numbering
  compute_discrete_operators(tm, np_in);
  std::vector<std::vector<typename boost::graph_traits<TriangleMesh>::face_descriptor>> faces_of(count);
  std::vector<double> area(count, 0.);
  for(auto f : faces(tm))
  {
    const std::size_t c = component[get(fim, f)];
    faces_of[c].push_back(f);
    area[c] += CGAL::to_double(Polygon_mesh_processing::face_area(f, tm));
  }
  double total = 0;
  for(double a : area) total += a;
  QuadMesh gathered;
  Quadrangulation_report R;
  R.input_vertices = num_vertices(tm);
  R.input_faces = num_faces(tm);
  R.input_euler = static_cast<long>(num_vertices(tm)) - static_cast<long>(num_edges(tm)) + static_cast<long>(num_faces(tm));
  double largest = -1;
  for(std::size_t c = 0; c < count; ++c)
  {
    TriangleMesh part;
    const CGAL::Face_filtered_graph<TriangleMesh> filtered(tm, faces_of[c]);
    CGAL::copy_face_graph(filtered, part);
    QuadMesh quads;
    Quadrangulation_report P;
    try
    {
      P = internal::quadrangulate_component(part, quads, np_in, parameters::default_values(), area[c] / total);
    }
    catch(const Invalid_input& e)
    {
      throw Invalid_input("component " + std::to_string(c) + " (" + std::to_string(faces_of[c].size()) + " faces): " + e.what());
    }
    catch(const Quadrangulation_failure& e)
    {
      throw Quadrangulation_failure("component " + std::to_string(c) + " (" + std::to_string(faces_of[c].size()) +
                                    " faces): " + e.what());
    }
    CGAL::copy_face_graph(quads, gathered);
    if(area[c] > largest)   // the chosen eigenfunction, layout and subdivision of the largest part
    {
      largest = area[c];
      R.subdivision = P.subdivision;
      R.eigenvalue = P.eigenvalue;
      R.e_square = P.e_square;
      R.candidate = P.candidate;
      R.constrained = P.constrained;
      R.constrained_layout = P.constrained_layout;
      R.iterations = P.iterations;
      R.converged = P.converged;
    }
    R.target_patches += P.target_patches;
    R.candidates += P.candidates;
    R.valid_candidates += P.valid_candidates;
    R.patches += P.patches;
    R.nodes += P.nodes;
    R.irregular_nodes += P.irregular_nodes;
    R.parameterization_folds += P.parameterization_folds;
    R.unlocated_samples += P.unlocated_samples;
    R.feature_edges += P.feature_edges;
    R.feature_corners += P.feature_corners;
    R.direction_singularities += P.direction_singularities;
    R.orientation_energy += P.orientation_energy;
    R.alignment_energy += P.alignment_energy;
    R.residual_energy += P.residual_energy;
    R.seconds_operators += P.seconds_operators;
    R.seconds_direction_field += P.seconds_direction_field;
    R.seconds_eigenfunctions += P.seconds_eigenfunctions;
    R.seconds_selection += P.seconds_selection;
    R.seconds_constrained += P.seconds_constrained;
    R.seconds_parameterization += P.seconds_parameterization;
    R.seconds_extraction += P.seconds_extraction;
    R.seconds_total += P.seconds_total;
  }
  R.components = count;
  CGAL::clear(qm);
  CGAL::copy_face_graph(gathered, qm, parameters::default_values(), np_out);
  R.output_vertices = num_vertices(qm);
  R.output_faces = num_faces(qm);
  return R;
}

/// In place: `mesh` (triangles, closed or with border) is replaced by its quadrangulation; on any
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
