// Stages 5–6: quad layout, seamless parameterization and pure-quad extraction, on hand-made
// layouts (planar squares with jagged patch borders), on the complexes of analytic fields
// (flat torus Figure 2, sphere xyz) and on the complexes of random smooth fields.
#define BOOST_TEST_MODULE quadrangulation
#include <boost/test/unit_test.hpp>
#include <functional>
#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/global_control.h>
#endif

#include "test_fields.h"

#include <CGAL/spectral_quadrangulation.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Polyhedron_items_with_id_3.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <boost/property_map/function_property_map.hpp>
#ifdef SQ_TEST_HAVE_OPENMESH
#include <CGAL/boost/graph/graph_traits_PolyMesh_ArrayKernelT.h>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#endif
#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/Quad_layout.h>
#include <CGAL/Spectral_quadrangulation/parameterization.h>
#include <CGAL/Spectral_quadrangulation/quad_extraction.h>
#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_layout.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/Spectral_quadrangulation/parameters.h>
#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdlib>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <set>
#include <vector>

namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;
using namespace sq_test;
typedef SQ::Morse_smale_complex<Mesh> MSC;

namespace {

#ifdef SQ_TEST_HAVE_OPENMESH
struct Open_mesh_traits : OpenMesh::DefaultTraits
{
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
typedef OpenMesh::PolyMesh_ArrayKernelT<Open_mesh_traits> Open_mesh;
#endif

SQ::internal::Triangle_complex complex_of(const Mesh& m)
{
  return SQ::internal::make_triangle_complex(m, get(CGAL::vertex_index, m), get(CGAL::edge_index, m),
                                             get(CGAL::face_index, m));
}

std::array<double, 2> centroid_xy(const Mesh& m, const SQ::internal::Triangle_complex& C, std::size_t t)
{
  double x = 0, y = 0;
  for(std::size_t v : C.face_vertices[t])
  {
    const Point& p = m.point(Vertex(static_cast<Mesh::size_type>(v)));
    x += p.x() / 3;
    y += p.y() / 3;
  }
  return {x, y};
}

std::size_t vertex_at(const Mesh& m, double x, double y)
{
  for(auto v : m.vertices())
    if(std::abs(m.point(v).x() - x) < 1e-12 && std::abs(m.point(v).y() - y) < 1e-12) return std::size_t(v);
  return SQ::Quad_layout::none;
}

// Moves random faces across patch borders while the labelling stays a quad layout on the same
// nodes: the sides become jagged mesh paths.
void jag(const SQ::internal::Triangle_complex& C, std::vector<std::size_t>& label, const std::vector<std::size_t>& hints,
         int flips, unsigned seed)
{
  std::mt19937 rng(seed);
  const SQ::Quad_layout reference(C, label, hints);
  BOOST_TEST_REQUIRE(reference.is_valid(), reference.error());
  const std::vector<std::size_t> nodes = reference.nodes();
  int done = 0;
  for(int attempt = 0; attempt < 50 * flips && done < flips; ++attempt)
  {
    const std::size_t t = rng() % C.number_of_faces();
    const std::size_t e = C.face_edges[t][rng() % 3], u = C.other_face(e, t);
    if(u == SQ::internal::no_cell || label[u] == label[t]) continue;
    const std::size_t old = label[t];
    label[t] = label[u];
    const SQ::Quad_layout L(C, label, hints);
    if(L.is_valid() && L.nodes() == nodes) ++done;
    else label[t] = old;
  }
  BOOST_TEST(done == flips);
}

// Largest deviation of the charts of each patch from one affine map of (x, y) (3D points).
double affine_residual(const Mesh& m, const SQ::Quad_layout& L, const SQ::Seamless_parameterization& S)
{
  const auto& C = L.complex();
  double worst = 0;
  for(std::size_t p = 0; p < L.number_of_patches(); ++p)
  {
    std::vector<std::array<double, 4>> rows;   // x, y, u, v
    for(std::size_t t : L.patch(p).faces)
      for(std::size_t k = 0; k < 3; ++k)
      {
        const Point& q = m.point(Vertex(static_cast<Mesh::size_type>(C.face_vertices[t][k])));
        rows.push_back({q.x(), q.y(), S.corner_uv[3 * t + k][0], S.corner_uv[3 * t + k][1]});
      }
    Eigen::MatrixXd A(rows.size(), 3);
    Eigen::MatrixXd b(rows.size(), 2);
    for(std::size_t i = 0; i < rows.size(); ++i)
    {
      A.row(static_cast<Eigen::Index>(i)) << rows[i][0], rows[i][1], 1.;
      b.row(static_cast<Eigen::Index>(i)) << rows[i][2], rows[i][3];
    }
    const Eigen::MatrixXd X = A.colPivHouseholderQr().solve(b);
    worst = std::max(worst, (A * X - b).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Across every glued side, both faces see both end points at the same place through the transition.
double seam_gap(const SQ::Quad_layout& L, const SQ::Seamless_parameterization& S)
{
  const auto& HE = L.halfedges();
  double worst = 0;
  for(std::size_t s = 0; s < L.number_of_sides(); ++s)
  {
    const auto& side = L.side(s);
    if(side.twin == SQ::Quad_layout::none) continue;
    for(std::size_t h : side.halfedges)
    {
      const std::size_t g = HE.opposite[h];
      // h = (a → b) in t, g = (b → a) in u: b is h's target and prev(g)'s; a is prev(h)'s and g's
      for(const auto& pair : {std::array<std::size_t, 2>{h, SQ::Triangle_halfedges::prev(g)},
                              std::array<std::size_t, 2>{SQ::Triangle_halfedges::prev(h), g}})
      {
        const auto x = S.corner_uv[pair[0]], y = side.from_twin(S.corner_uv[pair[1]]);
        worst = std::max({worst, std::abs(x[0] - y[0]), std::abs(x[1] - y[1])});
      }
    }
  }
  return worst;
}

// Square [0,1]² split into n × n patches by the face centroids, then jagged.
std::vector<std::size_t> square_layout_labels(const Mesh& m, const SQ::internal::Triangle_complex& C, int n)
{
  std::vector<std::size_t> label(C.number_of_faces());
  for(std::size_t t = 0; t < label.size(); ++t)
  {
    const auto c = centroid_xy(m, C, t);
    label[t] = static_cast<std::size_t>(std::min(n - 1, int(c[1] * n)) * n + std::min(n - 1, int(c[0] * n)));
  }
  return label;
}

std::vector<std::size_t> square_corners(const Mesh& m)
{
  return {vertex_at(m, 0, 0), vertex_at(m, 1, 0), vertex_at(m, 1, 1), vertex_at(m, 0, 1)};
}

Mesh quads_of(const SQ::Quad_soup& soup)
{
  Mesh out;
  SQ::quad_soup_to_mesh(soup, out);
  return out;
}

// The xyz sphere's output: a cube of 6·d² quads, 8 valence-3 vertices, χ 2, closed, no fold.
void check_cube(const SQ::Quad_soup& soup, const Mesh& m, int d)
{
  BOOST_TEST(soup.unlocated_samples == 0u);
  const Mesh q = quads_of(soup);
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
  BOOST_TEST(Qm.quads == std::size_t(6 * d * d));
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.irregular_interior == 8u);
  BOOST_TEST(Qm.euler_characteristic == 2);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.scaled_jacobian_min > 0);
  std::size_t valence_3 = 0;
  for(auto v : q.vertices()) valence_3 += q.degree(v) == 3;
  BOOST_TEST(valence_3 == 8u);
  if(d >= 3) BOOST_TEST(Qm.hausdorff_relative < 0.05);
}


// Figure 2's cos πx cos πy sampled on the vertices of flat_torus(N, N, 2/N)
Eigen::VectorXd figure_2_on_vertices(int N)
{
  Eigen::VectorXd f(N * N);
  for(int v = 0; v < N * N; ++v) f[v] = std::cos(CGAL_PI * (v % N) * 2. / N) * std::cos(CGAL_PI * (v / N) * 2. / N);
  return f;
}

// The flat torus's geometry: its metric, and its unwrapped points (for connectivity only)
SQ::Layout_geometry flat_torus_geometry(Mesh& m, int N)
{
  auto len = flat_torus_lengths(m, N, N, 2. / N);
  SQ::Layout_geometry G = SQ::make_layout_geometry(m, SQP::edge_length_map(len));
  for(auto v : m.vertices()) G.point.push_back({m.point(v).x(), m.point(v).y(), 0.});
  return G;
}

} // namespace

BOOST_AUTO_TEST_SUITE(layout)

BOOST_AUTO_TEST_CASE(transitions_algebra)
{
  SQ::Chart_transition a, b;
  a.r = 1; a.t = {2., -1.};
  b.r = 3; b.t = {0.5, 4.};
  const std::array<double, 2> x{0.3, -0.7};
  const auto ab = (a * b)(x), a_b = a(b(x));
  BOOST_TEST(std::abs(ab[0] - a_b[0]) < 1e-15);
  BOOST_TEST(std::abs(ab[1] - a_b[1]) < 1e-15);
  BOOST_TEST((a * a.inverse()).is_identity());
  BOOST_TEST((b.inverse() * b).is_identity());
}

BOOST_AUTO_TEST_CASE(square_layouts)
{
  const Mesh m = planar_grid(12, 12);
  const auto C = complex_of(m);
  for(int n : {2, 3})
  {
    const SQ::Quad_layout L(C, square_layout_labels(m, C, n), square_corners(m));
    BOOST_TEST_REQUIRE(L.is_valid(), L.error());
    BOOST_TEST(L.number_of_patches() == std::size_t(n * n));
    BOOST_TEST(L.nodes().size() == std::size_t((n + 1) * (n + 1)));
    std::size_t glued = 0;
    for(std::size_t s = 0; s < L.number_of_sides(); ++s) glued += L.side(s).twin != SQ::Quad_layout::none;
    BOOST_TEST(glued == std::size_t(4 * n * (n - 1)));    // 2n(n−1) interior sides, seen from both patches
    // chains: n columns + n rows of sides
    BOOST_TEST(L.number_of_chains() == std::size_t(2 * n));
    for(std::size_t v : L.nodes())
    {
      const Point& p = m.point(Vertex(static_cast<Mesh::size_type>(v)));
      const bool corner = (p.x() == 0 || p.x() == 1) && (p.y() == 0 || p.y() == 1);
      const bool border = p.x() == 0 || p.x() == 1 || p.y() == 0 || p.y() == 1;
      BOOST_TEST(L.node_valence(v) == std::size_t(corner ? 1 : border ? 2 : 4));
    }
  }
}

BOOST_AUTO_TEST_CASE(invalid_labellings_are_named)
{
  const Mesh m = planar_grid(8, 8);
  const auto C = complex_of(m);
  // one patch on a square: 4 corners only with the corner hints
  std::vector<std::size_t> one(C.number_of_faces(), 0);
  BOOST_TEST(SQ::Quad_layout(C, one, square_corners(m)).is_valid());
  BOOST_TEST(!SQ::Quad_layout(C, one).is_valid());
  BOOST_TEST(SQ::Quad_layout(C, one).error().find("corners") != std::string::npos);
  // three patches in a row meeting a fourth: T-junctions give 5 corners
  auto labels = square_layout_labels(m, C, 2);
  for(std::size_t t = 0; t < labels.size(); ++t)
    if(centroid_xy(m, C, t)[1] > 0.5) labels[t] = 2;   // the top two patches merged
  BOOST_TEST(!SQ::Quad_layout(C, labels, square_corners(m)).is_valid());
  // an annulus patch
  std::vector<std::size_t> ring(C.number_of_faces(), 0);
  for(std::size_t t = 0; t < ring.size(); ++t)
  {
    const auto c = centroid_xy(m, C, t);
    if(std::abs(c[0] - 0.5) < 0.25 && std::abs(c[1] - 0.5) < 0.25) ring[t] = 1;
  }
  const SQ::Quad_layout annulus(C, ring, square_corners(m));
  BOOST_TEST(!annulus.is_valid());
  // a closed surface as one patch
  const Mesh s = unit_sphere(1);
  const auto Cs = complex_of(s);
  BOOST_TEST(SQ::Quad_layout(Cs, std::vector<std::size_t>(Cs.number_of_faces(), 0)).error().find("closed") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(per_chain_counts)
{
  // a 4 × 1 strip in 2 × 1 patches: with h = 0.25 the long sides get 8, the short ones 4
  const Mesh m = planar_grid(16, 4, 4., 1.);
  const auto C = complex_of(m);
  std::vector<std::size_t> label(C.number_of_faces());
  for(std::size_t t = 0; t < label.size(); ++t) label[t] = centroid_xy(m, C, t)[0] < 2 ? 0 : 1;
  SQ::Quad_layout L(C, label, {vertex_at(m, 0, 0), vertex_at(m, 4, 0), vertex_at(m, 4, 1), vertex_at(m, 0, 1)});
  BOOST_TEST_REQUIRE(L.is_valid(), L.error());
  L.set_edge_lengths(SQ::make_layout_geometry(m).edge_length);
  L.set_subdivision_by_length(0.25);
  for(std::size_t p = 0; p < 2; ++p)
  {
    const auto& P = L.patch(p);
    BOOST_TEST(std::max(P.width, P.height) == 8);
    BOOST_TEST(std::min(P.width, P.height) == 4);
  }
  L.set_uniform_subdivision(3);
  BOOST_TEST(L.patch(0).width == 3);
  BOOST_TEST(L.patch(1).height == 3);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(parameterization)

BOOST_AUTO_TEST_CASE(linear_precision_on_jagged_layouts)
{
  // ALGORITHMS.md T5.1: the interior is perturbed (cotangent weights of all signs), the patch
  // borders are jagged, the border is fixed by arc length → the affine map, exactly
  Mesh m = planar_grid(12, 12);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3 / 12, 0.3 / 12);
  for(auto v : m.vertices())
  {
    const Point p = m.point(v);
    auto on_line = [](double x) { return std::abs(x) < 1e-12 || std::abs(x - 1) < 1e-12; };
    if(on_line(p.x()) || on_line(p.y())) continue;
    const double gx = p.x() * 6, gy = p.y() * 6;   // keep the vertices at multiples of 1/6 (nodes)
    if(std::abs(gx - std::round(gx)) < 1e-9 && std::abs(gy - std::round(gy)) < 1e-9) continue;
    m.point(v) = Point(p.x() + jitter(rng), p.y() + jitter(rng), 0.);
  }
  const auto C = complex_of(m);
  const auto G = SQ::make_layout_geometry(m);
  for(int n : {2, 3})
  {
    auto label = square_layout_labels(m, C, n);
    jag(C, label, square_corners(m), 25, 11 + n);
    for(int d : {1, 3})
    {
      SQ::Quad_layout L(C, label, square_corners(m));
      BOOST_TEST_REQUIRE(L.is_valid(), L.error());
      L.set_uniform_subdivision(d);
      const auto S = SQ::compute_seamless_parameterization(L, G, {}, true);
      BOOST_TEST(S.flipped_faces == 0u);
      BOOST_TEST((S.weights == SQ::Parameterization_weights::cotangent));
      BOOST_TEST(affine_residual(m, L, S) < 1e-10, "n = " << n << " d = " << d);
      BOOST_TEST(seam_gap(L, S) < 1e-10);
      // with sliding border vertices the affine map is still the minimiser (straight sides)
      const auto sliding = SQ::compute_seamless_parameterization(L, G, {}, false);
      BOOST_TEST(affine_residual(m, L, sliding) < 1e-10);
    }
  }
}

BOOST_AUTO_TEST_CASE(home_charts_do_not_matter)
{
  // the energy of the minimiser and the corner charts do not depend on which face's chart a
  // vertex lives in: relabelling faces (moving the sides) leaves the affine solution unchanged
  const Mesh m = planar_grid(12, 12);
  const auto C = complex_of(m);
  const auto G = SQ::make_layout_geometry(m);
  auto label = square_layout_labels(m, C, 2);
  SQ::Quad_layout straight(C, label, square_corners(m));
  jag(C, label, square_corners(m), 20, 3);
  SQ::Quad_layout jagged(C, label, square_corners(m));
  const auto A = SQ::compute_seamless_parameterization(straight, G, {}, true);
  const auto B = SQ::compute_seamless_parameterization(jagged, G, {}, true);
  BOOST_TEST(std::abs(A.energy - B.energy) < 1e-9 * A.energy);
}

BOOST_AUTO_TEST_CASE(feature_line_is_followed)
{
  // ALGORITHMS.md T5.6: a bumpy height field over [0,1]², two patches split by the straight
  // feature x = ½ but traced by a jagged side: only the constraint keeps the grid line on it
  Mesh m = planar_grid(16, 16);
  for(auto v : m.vertices())
  {
    const Point p = m.point(v);
    m.point(v) = Point(p.x(), p.y(), 0.4 * std::exp(-((p.x() - 0.3) * (p.x() - 0.3) + (p.y() - 0.65) * (p.y() - 0.65)) / 0.03));
  }
  const auto C = complex_of(m);
  const auto G = SQ::make_layout_geometry(m);
  std::vector<std::size_t> label(C.number_of_faces());
  for(std::size_t t = 0; t < label.size(); ++t) label[t] = centroid_xy(m, C, t)[0] < 0.5 ? 0 : 1;
  jag(C, label, square_corners(m), 20, 9);
  SQ::Quad_layout L(C, label, square_corners(m));
  BOOST_TEST_REQUIRE(L.is_valid(), L.error());
  L.set_uniform_subdivision(6);
  // the feature: the column x = ½, oriented as patch 0's side between the two middle nodes
  const std::size_t bottom = vertex_at(m, 0.5, 0), top = vertex_at(m, 0.5, 1);
  SQ::Feature_constraint fc;
  for(std::size_t s = 0; s < L.number_of_sides(); ++s)
  {
    const auto& side = L.side(s);
    const auto& P = L.patch(side.patch);
    const std::size_t a = P.corners[side.index], b = P.corners[(side.index + 1) % 4];
    if(side.patch == 0 && ((a == bottom && b == top) || (a == top && b == bottom)))
    {
      fc.side = s;
      for(int j = 0; j <= 16; ++j) fc.vertices.push_back(vertex_at(m, 0.5, a == bottom ? j / 16. : 1 - j / 16.));
    }
  }
  BOOST_TEST_REQUIRE(fc.side != SQ::Quad_layout::none);
  auto deviation = [&](const SQ::Seamless_parameterization& S) {
    const SQ::Quad_soup soup = SQ::extract_quad_soup(L, S, G);
    BOOST_TEST(soup.unlocated_samples == 0u);
    // the grid points of the feature side: its corners and its d − 1 samples
    BOOST_TEST(soup.side_points[fc.side].size() == 7u);
    double worst = 0;
    for(std::size_t id : soup.side_points[fc.side]) worst = std::max(worst, std::abs(soup.points[id][0] - 0.5));
    return worst;
  };
  const auto constrained = SQ::compute_seamless_parameterization(L, G, {fc});
  BOOST_TEST(constrained.flipped_faces == 0u);
  BOOST_TEST(constrained.unconstrained_feature_vertices == 0u);
  BOOST_TEST(deviation(constrained) < 1e-10);
  const auto free = SQ::compute_seamless_parameterization(L, G);
  BOOST_TEST(deviation(free) > 1e-4);   // the control: without the constraint the line wanders
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(extraction)

BOOST_AUTO_TEST_CASE(flat_torus_figure_2)
{
  // ALGORITHMS.md T5.2 / T6.3: the quasi-dual complex of cos πx cos πy is four unit squares;
  // the parameterization is affine (edge vectors of every face map by one linear map per
  // patch) and the output a perfect (2d) × (2d) periodic grid
  // sampled on the vertices with N ≡ 2 mod 4: the extrema are vertices (so the nodes sit on
  // the lattice of the analytic complex), the saddles fall between vertices
  for(int N : {22, 30})
  {
    Mesh m = flat_torus(N, N, 2. / N);
    const MSC msc(m, figure_2_on_vertices(N));
    const SQ::Layout_geometry G = flat_torus_geometry(m, N);
    const SQ::Layout_labels labels = SQ::quasi_dual_labels_by_paths(msc, G.edge_length);
    SQ::Quad_layout L(msc.triangle_complex(), labels.face_patch, labels.nodes);
    BOOST_TEST_REQUIRE(L.is_valid(), L.error());
    BOOST_TEST(labels.missing_diagonals == 0u);
    BOOST_TEST(labels.regions == 4u);
    BOOST_TEST(L.number_of_patches() == 4u);
    BOOST_TEST(L.nodes().size() == 4u);
    for(std::size_t v : L.nodes()) BOOST_TEST(L.node_valence(v) == 4u);
    // d = 1 would glue the four quads along double edges (each pair of nodes is joined twice):
    // a quad complex but not a polygon mesh; the extraction refuses it
    for(int d = 1; d <= 6; ++d)
    {
      L.set_uniform_subdivision(d);
      const auto S = SQ::compute_seamless_parameterization(L, G);
      BOOST_TEST(S.flipped_faces == 0u);
      BOOST_TEST(seam_gap(L, S) < 1e-10);
      // affine: per patch, chart edge vector = A · (periodic) mesh edge vector
      const auto& C = L.complex();
      const double a = 2.;
      double worst = 0;
      for(std::size_t p = 0; p < 4; ++p)
      {
        std::vector<std::array<double, 4>> rows;
        for(std::size_t t : L.patch(p).faces)
          for(std::size_t k = 1; k < 3; ++k)
          {
            const Point& p0 = m.point(Vertex(static_cast<Mesh::size_type>(C.face_vertices[t][0])));
            const Point& pk = m.point(Vertex(static_cast<Mesh::size_type>(C.face_vertices[t][k])));
            double dx = pk.x() - p0.x(), dy = pk.y() - p0.y();
            dx -= a * std::round(dx / a);
            dy -= a * std::round(dy / a);
            rows.push_back(std::array<double, 4>{dx, dy, S.corner_uv[3 * t + k][0] - S.corner_uv[3 * t][0], S.corner_uv[3 * t + k][1] - S.corner_uv[3 * t][1]});
          }
        Eigen::MatrixXd A(rows.size(), 2), b(rows.size(), 2);
        for(std::size_t i = 0; i < rows.size(); ++i)
        {
          A.row(Eigen::Index(i)) << rows[i][0], rows[i][1];
          b.row(Eigen::Index(i)) << rows[i][2], rows[i][3];
        }
        const Eigen::MatrixXd X = A.colPivHouseholderQr().solve(b);
        worst = std::max(worst, (A * X - b).cwiseAbs().maxCoeff());
        // the map scales by d (unit squares onto d × d charts)
        BOOST_TEST(std::abs(std::abs(X.determinant()) - d * d) < 1e-8 * d * d);
      }
      BOOST_TEST(worst < 1e-10, "N = " << N << " d = " << d);
      if(d == 1)
      {
        Mesh q;
        BOOST_CHECK_THROW(SQ::quad_soup_to_mesh(SQ::extract_quad_soup(L, S, G), q), SQ::Quadrangulation_failure);
        continue;
      }
      const Mesh q = quads_of(SQ::extract_quad_soup(L, S, G));
      const auto Qm = SQ::compute_quad_mesh_quality(q);
      BOOST_TEST(Qm.quads == std::size_t(4 * d * d));
      BOOST_TEST(Qm.faces == Qm.quads);
      BOOST_TEST(Qm.irregular_interior == 0u);
      BOOST_TEST(Qm.euler_characteristic == 0);
      BOOST_TEST(Qm.closed);
      BOOST_TEST(Qm.manifold);
    }
  }
}

BOOST_AUTO_TEST_CASE(sphere_xyz_is_a_cube)
{
  // ALGORITHMS.md T4.2 → T6.2: 6 patches, 8 nodes of valence 3; 6·d² quads, χ = 2
  const Mesh m = unit_sphere(4);
  const MSC msc(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); }));
  const auto G = SQ::make_layout_geometry(m);
  SQ::Quad_layout L;
  BOOST_TEST_REQUIRE(SQ::make_quasi_dual_layout(msc, G.edge_length, L), L.error());
  BOOST_TEST(L.number_of_patches() == 6u);
  BOOST_TEST(L.nodes().size() == 8u);
  for(int d = 1; d <= 5; ++d)
  {
    L.set_uniform_subdivision(d);
    const auto S = SQ::compute_seamless_parameterization(L, G);
    BOOST_TEST(S.flipped_faces == 0u);
    BOOST_TEST(seam_gap(L, S) < 1e-10);
    const auto soup = SQ::extract_quad_soup(L, S, G);
    check_cube(soup, m, d);
  }
}

BOOST_AUTO_TEST_CASE(barycentric_subdivision_and_harmonic_split)
{
  // the subdivision: V + E + F vertices, 6F faces, the same Euler characteristic and area;
  // the harmonic split of the cells of xyz on it gives the cube layout again
  const Mesh m = unit_sphere(3);
  const MSC msc(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); }));
  const auto G = SQ::make_layout_geometry(m);
  const auto B = SQ::make_barycentric_subdivision(msc.triangle_complex(), G);
  const auto& R = B->complex;
  BOOST_TEST(R.number_of_vertices() == m.number_of_vertices() + m.number_of_edges() + m.number_of_faces());
  BOOST_TEST(R.number_of_faces() == 6 * m.number_of_faces());
  BOOST_TEST(long(R.number_of_vertices()) - long(R.number_of_edges()) + long(R.number_of_faces()) == 2);
  auto area = [](const SQ::internal::Triangle_complex& C, const std::vector<double>& len) {
    double a = 0;
    for(std::size_t t = 0; t < C.number_of_faces(); ++t)
      a += SQ::internal::triangle_area_from_lengths(len[C.face_edges[t][0]], len[C.face_edges[t][1]], len[C.face_edges[t][2]]);
    return a;
  };
  const double A = area(msc.triangle_complex(), G.edge_length);
  BOOST_TEST(std::abs(area(R, B->geometry.edge_length) - A) < 1e-12 * A);
  const SQ::Layout_labels labels = SQ::quasi_dual_labels_by_harmonic_split(msc, *B);
  SQ::Quad_layout L(R, labels.face_patch, labels.nodes);
  BOOST_TEST_REQUIRE(L.is_valid(), L.error());
  BOOST_TEST(L.number_of_patches() == 6u);
  BOOST_TEST(L.nodes().size() == 8u);
  L.set_uniform_subdivision(3);
  const auto S = SQ::compute_seamless_parameterization(L, B->geometry);
  BOOST_TEST(S.flipped_faces == 0u);
  const Mesh q = quads_of(SQ::extract_quad_soup(L, S, B->geometry));
  const auto Qm = SQ::compute_quad_mesh_quality(q);
  BOOST_TEST(Qm.quads == 54u);
  BOOST_TEST(Qm.irregular_interior == 8u);
  BOOST_TEST(Qm.scaled_jacobian_min > 0);
}

BOOST_AUTO_TEST_CASE(merged_node_clusters)
{
  // Figure 2 sampled on the vertices: one maximum's cells are pinched, so the harmonic split
  // leaves a junction on the merged separatrix next to the node (5 corners); merging it into
  // the node (zero-length side) gives the four unit squares and a perfect periodic grid
  const int N = 22;
  Mesh m = flat_torus(N, N, 2. / N);
  const MSC msc(m, figure_2_on_vertices(N));
  const SQ::Layout_geometry G = flat_torus_geometry(m, N);
  const auto B = SQ::make_barycentric_subdivision(msc.triangle_complex(), G);
  const SQ::Layout_labels labels = SQ::quasi_dual_labels_by_harmonic_split(msc, *B);
  BOOST_TEST(!SQ::Quad_layout(B->complex, labels.face_patch, labels.nodes).is_valid());
  SQ::Quad_layout L(B->complex, labels.face_patch, labels.nodes, 4);
  BOOST_TEST_REQUIRE(L.is_valid(), L.error());
  // the junction lies on the merged separatrix: the same merge when paths must follow them
  const std::vector<unsigned char> arcs = SQ::separatrix_vertices_on_subdivision(msc);
  const SQ::Quad_layout along_arcs(B->complex, labels.face_patch, labels.nodes, 4, &arcs);
  BOOST_TEST(along_arcs.is_valid(), along_arcs.error());
  BOOST_TEST(along_arcs.nodes() == L.nodes());
  // and none when no path may be taken
  const std::vector<unsigned char> nowhere(arcs.size(), 0);
  BOOST_TEST(!SQ::Quad_layout(B->complex, labels.face_patch, labels.nodes, 4, &nowhere).is_valid());
  BOOST_TEST(L.number_of_patches() == 4u);
  BOOST_TEST(L.nodes().size() == 4u);
  for(std::size_t v : L.nodes()) BOOST_TEST(L.node_valence(v) == 4u);
  for(int d = 2; d <= 4; ++d)
  {
    L.set_uniform_subdivision(d);
    const auto S = SQ::compute_seamless_parameterization(L, B->geometry);
    BOOST_TEST(S.flipped_faces == 0u);
    BOOST_TEST(S.degenerate_faces > 0u);   // the faces along the merged side
    BOOST_TEST(seam_gap(L, S) < 1e-10);
    const Mesh q = quads_of(SQ::extract_quad_soup(L, S, B->geometry));
    const auto Qm = SQ::compute_quad_mesh_quality(q);
    BOOST_TEST(Qm.quads == std::size_t(4 * d * d));
    BOOST_TEST(Qm.irregular_interior == 0u);
    BOOST_TEST(Qm.euler_characteristic == 0);
  }
}

// The smallest distance between consecutive points of the soup's border loops.
double shortest_border_edge(const SQ::Quad_soup& soup)
{
  std::map<std::pair<std::size_t, std::size_t>, int> uses;
  for(const auto& q : soup.quads)
    for(int a = 0; a < 4; ++a) ++uses[std::minmax(q[a], q[(a + 1) % 4])];
  double shortest = std::numeric_limits<double>::infinity();
  for(const auto& [e, n] : uses)
    if(n == 1)
    {
      const auto &x = soup.points[e.first], &y = soup.points[e.second];
      shortest = (std::min)(shortest, std::hypot(x[0] - y[0], x[1] - y[1], x[2] - y[2]));
    }
  return shortest;
}

BOOST_AUTO_TEST_CASE(border_nodes_beyond_a_convex_corner_keep_their_points_apart)
{
  // two layout nodes of a 2 × 2 grid lie beyond the unit square's corner (1, 1), where the
  // closest point of the border is the corner itself for both; the grid point between them went
  // there too (beetle: two nodes and two points at one corner of a hole, three border edges of
  // length 0). The nodes keep their order along the border, no two points meet.
  const Mesh square = planar_grid(8, 8);
  const auto C = complex_of(square);
  const SQ::Layout_geometry G = SQ::make_layout_geometry(square);
  SQ::Quad_soup soup;
  for(int j = 0; j < 3; ++j)
    for(int i = 0; i < 3; ++i) soup.points.push_back({0.5 * i, 0.5 * j, 0.});
  soup.points[5] = {1.1, 1.03, 0.};   // the right side's middle point, a node
  soup.points[8] = {1.08, 1.08, 0.};  // the corner point
  soup.points[7] = {1.03, 1.1, 0.};   // the top side's middle point, a node
  auto id = [](int i, int j) { return std::size_t(3 * j + i); };
  for(int j = 0; j < 2; ++j)
    for(int i = 0; i < 2; ++i) soup.quads.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  soup.node_point = {id(0, 0), id(2, 0), id(2, 1), id(1, 2), id(0, 2)};
  SQ::internal::place_border_points(soup, C, G);
  for(const auto& x : soup.points) BOOST_TEST(std::max({x[0], x[1]}) <= 1. + 1e-12);   // on the square
  BOOST_TEST(shortest_border_edge(soup) > 0.1, shortest_border_edge(soup));
  // and the relaxation's slides along the border keep them apart too
  SQ::relax_quad_soup(soup, C, G, 3);
  BOOST_TEST(shortest_border_edge(soup) > 0.05, shortest_border_edge(soup));
}

// The unit square as an n × n planar grid without the triangles whose centroid is in a hole.
template <class InHole>
Mesh square_with_holes(int n, const InHole& in_hole)
{
  const Mesh grid = planar_grid(n, n);
  std::vector<Point> points(grid.points().begin(), grid.points().end());
  std::vector<std::array<std::size_t, 3>> triangles;
  for(auto f : grid.faces())
  {
    std::array<std::size_t, 3> t;
    int k = 0;
    double cx = 0, cy = 0;
    for(auto v : CGAL::vertices_around_face(grid.halfedge(f), grid))
    {
      t[k++] = std::size_t(v);
      cx += grid.point(v).x() / 3;
      cy += grid.point(v).y() / 3;
    }
    if(!in_hole(cx, cy)) triangles.push_back(t);
  }
  return from_soup(points, triangles);
}

// 3 × 3 quads on the 4 × 4 points (0, 0.25, 0.75, 1)², the middle one left out: a ring of 8
// quads round the hole [0.25, 0.75]²; nodes at the square's corners and at the hole's corners
// (0.25, 0.25) and (0.75, 0.25). Point (i, j) is number 4 j + i.
SQ::Quad_soup ring_of_quads()
{
  SQ::Quad_soup soup;
  const double at[4] = {0., 0.25, 0.75, 1.};
  for(int j = 0; j < 4; ++j)
    for(int i = 0; i < 4; ++i) soup.points.push_back({at[i], at[j], 0.});
  auto id = [](int i, int j) { return std::size_t(4 * j + i); };
  for(int j = 0; j < 3; ++j)
    for(int i = 0; i < 3; ++i)
      if(i != 1 || j != 1) soup.quads.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  soup.node_point = {id(0, 0), id(3, 0), id(3, 3), id(0, 3), id(1, 1), id(2, 1)};
  return soup;
}

BOOST_AUTO_TEST_CASE(a_hole_with_two_nodes_keeps_its_shape)
{
  // a hole [0.25, 0.75]² in the unit square, ringed by 8 quads whose ring round it has two nodes
  // side by side: the gap of two points between them is three quarters of the hole's border,
  // which "the shorter way" between the nodes sent back along the quarter of the other gap (the
  // hole's ring then had no area; elephant-with-holes: border edges of length 0). The ring and
  // the border run the same way, so the points go forward, one to each of the hole's corners.
  const Mesh holed = square_with_holes(8, [](double x, double y) { return x > 0.25 && x < 0.75 && y > 0.25 && y < 0.75; });
  BOOST_TEST(holed.number_of_faces() == 96u);
  const auto C = complex_of(holed);
  const SQ::Layout_geometry G = SQ::make_layout_geometry(holed);
  SQ::Quad_soup soup = ring_of_quads();
  auto id = [](int i, int j) { return std::size_t(4 * j + i); };
  SQ::internal::place_border_points(soup, C, G);
  const std::size_t ring[4] = {id(1, 1), id(2, 1), id(2, 2), id(1, 2)};
  double area = 0;
  for(int k = 0; k < 4; ++k)
  {
    const auto &p = soup.points[ring[k]], &q = soup.points[ring[(k + 1) % 4]];
    area += 0.5 * (p[0] * q[1] - q[0] * p[1]);
  }
  BOOST_TEST(std::abs(area - 0.25) < 1e-12, area);
  BOOST_TEST(shortest_border_edge(soup) > 0.3);   // the outer border: thirds of a side
}

BOOST_AUTO_TEST_CASE(a_ring_round_two_holes_keeps_its_points_apart)
{
  // one ring of the soup round two holes of the input ([0.25, 0.45] × [0.25, 0.75] and
  // [0.55, 0.75] × [0.25, 0.75]), its two nodes on different holes and the two points between
  // them beyond the second hole's corner (0.75, 0.75), the closest place of both: no spread
  // between nodes on two loops, so both went to the corner (elephant-with-holes). One of them
  // now keeps its place on the surface.
  const Mesh holed = square_with_holes(20, [](double x, double y) {
    return y > 0.25 && y < 0.75 && ((x > 0.25 && x < 0.45) || (x > 0.55 && x < 0.75));
  });
  const auto C = complex_of(holed);
  const SQ::Layout_geometry G = SQ::make_layout_geometry(holed);
  SQ::Quad_soup soup = ring_of_quads();
  auto id = [](int i, int j) { return std::size_t(4 * j + i); };
  soup.points[id(1, 2)] = {0.78, 0.8, 0.};
  soup.points[id(2, 2)] = {0.8, 0.78, 0.};
  SQ::internal::place_border_points(soup, C, G);
  BOOST_TEST(shortest_border_edge(soup) > 0.05, shortest_border_edge(soup));
  for(std::size_t v : {id(1, 1), id(2, 1)})   // the nodes on their holes' corners
    BOOST_TEST(std::hypot(soup.points[v][0] - (v == id(1, 1) ? 0.25 : 0.75), soup.points[v][1] - 0.25) < 1e-12);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(atlas)

// Largest disagreement, over every interior half-edge, between the uvs of an edge's endpoints
// in the two faces' charts once brought together by the atlas's transition.
double atlas_seam_gap(const SQ::Quasi_dual_atlas& A, const SQ::Seamless_parameterization& S)
{
  double gap = 0;
  const auto& HE = A.halfedges();
  for(std::size_t h = 0; h < HE.opposite.size(); ++h)
  {
    const std::size_t o = HE.opposite[h];
    if(o == SQ::Triangle_halfedges::none) continue;   // the border
    // h runs v_{k-1} → v_k in its face; o runs v_k → v_{k-1} in the other
    const std::array<std::size_t, 2> here{SQ::Triangle_halfedges::prev(h), h}, there{o, SQ::Triangle_halfedges::prev(o)};
    for(int i = 0; i < 2; ++i)
    {
      const auto p = A.transition_into(h)(S.corner_uv[there[i]]);
      gap = (std::max)(gap, std::abs(p[0] - S.corner_uv[here[i]][0]) + std::abs(p[1] - S.corner_uv[here[i]][1]));
    }
  }
  return gap;
}

BOOST_AUTO_TEST_CASE(sphere_xyz_is_a_cube)
{
  // the same cube as through Quad_layout, from the complex's combinatorics alone
  const Mesh m = unit_sphere(4);
  const MSC msc(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); }));
  const auto G = SQ::make_layout_geometry(m);
  for(int d = 1; d <= 4; ++d)
  {
    const SQ::Quasi_dual_atlas A(msc, d);
    BOOST_TEST_REQUIRE(A.is_valid(), A.error());
    BOOST_TEST(A.number_of_quads() == 6u);
    BOOST_TEST(A.number_of_nodes() == 8u);
    for(std::size_t n = 0; n < A.number_of_nodes(); ++n) BOOST_TEST(A.node_valence(n) == 3);
    const auto S = SQ::compute_seamless_parameterization(A, G);
    BOOST_TEST(S.flipped_faces == 0u);
    BOOST_TEST(atlas_seam_gap(A, S) < 1e-10);
    const auto soup = SQ::extract_quad_soup(A, S, G);
    check_cube(soup, m, d);
  }
}

BOOST_AUTO_TEST_CASE(per_chain_counts_on_long_quads)
{
  // cos φ cos θ on a thin torus (radii 1 and 1/4): four layout quads spanning half a parallel
  // (π on average) by half a meridian (π/4), 4 : 1. The d × d grid (d = 4) makes quads four times
  // longer than wide; the per-chain counts give 8 × 2 (h = √(π · π/4 / 16) = 0.39), the same
  // number of quads, about square. And with every count d the counted extraction is the d × d one.
  const Mesh m = torus(128, 32, 1., 0.25);
  const MSC msc(m, sample(m, [](const Point& p) {
    return std::cos(std::atan2(p.y(), p.x())) * std::cos(std::atan2(p.z(), std::hypot(p.x(), p.y()) - 1.)); }));
  const auto G = SQ::make_layout_geometry(m);
  const SQ::Quasi_dual_atlas A(msc, 4);
  BOOST_TEST_REQUIRE(A.is_valid(), A.error());
  BOOST_TEST_REQUIRE(A.number_of_quads() == 4u);
  const auto S = SQ::compute_seamless_parameterization(A, G);
  BOOST_TEST(S.flipped_faces == 0u);
  const SQ::Quad_soup uniform = SQ::extract_quad_soup(A, S, G);
  const std::vector<std::array<int, 2>> counts = SQ::chain_counts(A, uniform);
  for(const auto& c : counts) BOOST_TEST((std::min(c[0], c[1]) == 2 && std::max(c[0], c[1]) == 8), c[0] << " × " << c[1]);
  const SQ::Quad_soup counted = SQ::extract_quad_soup(A, S, G, &counts);
  // the mean, over quads, of the ratio of the longer to the shorter pair of opposite sides
  auto aspect = [](const SQ::Quad_soup& soup) {
    auto length = [&](std::size_t a, std::size_t b) {
      const auto& p = soup.points[a];
      const auto& q = soup.points[b];
      return std::sqrt(CGAL::square(p[0] - q[0]) + CGAL::square(p[1] - q[1]) + CGAL::square(p[2] - q[2]));
    };
    double sum = 0;
    for(const auto& q : soup.quads)
    {
      const double u = length(q[0], q[1]) + length(q[2], q[3]), v = length(q[1], q[2]) + length(q[3], q[0]);
      sum += (std::max)(u, v) / (std::min)(u, v);
    }
    return sum / double(soup.quads.size());
  };
  BOOST_TEST(aspect(uniform) > 3.);
  BOOST_TEST(aspect(counted) < 1.5, "aspect " << aspect(counted));
  BOOST_TEST(counted.unlocated_samples == 0u);
  BOOST_TEST(counted.diagonal_points.empty());
  const Mesh q = quads_of(counted);
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
  BOOST_TEST(Qm.quads == 64u);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.euler_characteristic == 0);
  BOOST_TEST(Qm.scaled_jacobian_min > 0);
  BOOST_TEST(counted.side_points.size() == 8u);   // every layout side once, 8 or 2 steps long
  for(const auto& line : counted.side_points) BOOST_TEST((line.size() == 9u || line.size() == 3u));
  // counts of d everywhere: the d × d grid, through the counted path
  const std::vector<std::array<int, 2>> all_d(A.number_of_quads(), {4, 4});
  const SQ::Quad_soup same = SQ::extract_quad_soup(A, S, G, &all_d);
  BOOST_TEST_REQUIRE(same.points.size() == uniform.points.size());
  BOOST_TEST((same.quads == uniform.quads));
  double worst = 0;
  for(std::size_t i = 0; i < same.points.size(); ++i)
    for(int c = 0; c < 3; ++c) worst = (std::max)(worst, std::abs(same.points[i][c] - uniform.points[i][c]));
  BOOST_TEST(worst < 1e-9);
}

BOOST_AUTO_TEST_CASE(low_valence_extrema_are_removed)
{
  // every extremum left with fewer than 3 separatrices could not be cancelled legally: both
  // arcs of its only saddle reach it
  std::mt19937 rng(11);
  for(int trial = 0; trial < 6; ++trial)
  {
    const Mesh m = trial % 2 ? torus(60, 30) : unit_sphere(3);
    MSC msc(m, random_field(m, rng));
    msc.simplify(0.01);
    msc.remove_low_valence_extrema(3);
    BOOST_TEST(msc.check_invariants().empty(), msc.check_invariants());
    std::map<std::pair<bool, std::size_t>, std::set<std::size_t>> saddles_at;
    std::map<std::pair<bool, std::size_t>, std::size_t> arcs_at;
    for(const auto& sp : msc.separatrices())
    {
      ++arcs_at[{sp.ascending, sp.extremum}];
      saddles_at[{sp.ascending, sp.extremum}].insert(sp.saddle);
    }
    for(const auto& [key, arcs] : arcs_at)
      if(arcs < 3) BOOST_TEST(saddles_at[key].size() == 1u);
  }
}

BOOST_AUTO_TEST_CASE(marked_extrema_survive_the_persistence_order)
{
  // simplify(…, keep) cancels no extremum on a marked vertex (a maximum: any vertex of its face),
  // whatever its persistence, and still reaches the saddle count asked by cancelling elsewhere
  std::mt19937 rng(17);
  for(int trial = 0; trial < 4; ++trial)
  {
    const Mesh m = trial % 2 ? torus(80, 40) : unit_sphere(4);
    // a random smooth field and a finer wave, for enough critical points in the marked part
    const Eigen::VectorXd f = random_field(m, rng, 8) + sample(m, [](const Point& p) {
                                return 0.5 * std::cos(9 * p.x()) * std::cos(8 * p.y()) * std::cos(7 * p.z());
                              });
    MSC raw(m, f);
    std::vector<char> keep(m.number_of_vertices(), 0);
    for(auto v : m.vertices()) keep[v] = m.point(v).z() > 0;   // the upper half
    auto marked_extrema = [&](const MSC& c) {
      std::set<std::pair<bool, std::size_t>> x;
      for(std::size_t v : c.minima())
        if(keep[v]) x.insert({false, v});
      for(std::size_t t : c.maxima())
        for(std::size_t v : c.triangle_complex().face_vertices[t])
          if(keep[v]) x.insert({true, t});
      return x;
    };
    const auto before = marked_extrema(raw);
    BOOST_TEST_MESSAGE("trial " << trial << ": " << before.size() << " marked extrema of " << raw.minima().size() + raw.maxima().size());
    BOOST_TEST_REQUIRE(before.size() > 4u);
    const std::size_t target = raw.saddles().size() / 4;
    MSC kept(m, f), plain(m, f);
    kept.simplify(1.0, target, keep);
    plain.simplify(1.0, target);
    BOOST_TEST(kept.check_invariants().empty(), kept.check_invariants());
    BOOST_TEST(kept.saddles().size() < raw.saddles().size());
    BOOST_TEST(kept.saddles().size() <= target + before.size());   // a marked extremum holds one saddle at most
    const auto after = marked_extrema(kept);
    BOOST_TEST(after.size() == before.size());
    for(const auto& x : before) BOOST_TEST(after.count(x) == 1u);
    BOOST_TEST(marked_extrema(plain).size() < before.size());   // without the marks they go
  }
}

// The selection scores candidates by Quasi_dual_atlas::place_nodes() and builds atlases only
// for validity: on a valid atlas its nodes must be those, in that order, with those valences.
std::size_t nodes_unlike_placement(const MSC& msc, const SQ::Quasi_dual_atlas& A)
{
  const SQ::Quasi_dual_atlas::Node_placement N = SQ::Quasi_dual_atlas::place_nodes(msc);
  if(!N.error.empty() || N.nodes.size() != A.number_of_nodes()) return A.number_of_nodes() + 1;
  std::size_t unlike = 0;
  for(std::size_t n = 0; n < N.nodes.size(); ++n)
  {
    const auto &x = N.nodes[n], &y = A.node(n);
    unlike += x.vertex != y.vertex || x.maximum != y.maximum || x.extremum != y.extremum || x.on_border != y.on_border ||
              N.valence[n] != A.node_valence(n);
  }
  return unlike;
}

BOOST_AUTO_TEST_CASE(random_fields_give_closed_quad_meshes)
{
  // Whatever the separatrices do (merge, pinch cells to nothing), the atlas is a closed quad
  // layout and the output its d × d subdivision: every face a quad, a manifold closed mesh, the
  // input's Euler characteristic, d² quads per saddle; the charts agree across every edge.
  std::mt19937 rng(5);
  std::size_t merged = 0, atlases = 0, inverted = 0, quads = 0;
  for(int trial = 0; trial < 10; ++trial)
  {
    const Mesh m = trial % 2 ? torus(80, 40) : unit_sphere(4);
    const long chi = long(m.number_of_vertices()) - long(m.number_of_edges()) + long(m.number_of_faces());
    MSC msc(m, random_field(m, rng, 6));
    msc.simplify(0.01);
    msc.remove_low_valence_extrema(3);
    if(msc.saddles().empty()) continue;
    const int d = 2 + trial % 3;
    const SQ::Quasi_dual_atlas A(msc, d);
    BOOST_TEST_REQUIRE(A.is_valid(), A.error());
    BOOST_TEST(nodes_unlike_placement(msc, A) == 0u);
    ++atlases;
    for(std::size_t e = 0; e < A.complex().number_of_edges(); ++e)
      merged += A.separatrices_along(e)[0] > 1 || A.separatrices_along(e)[1] > 1;
    const auto G = SQ::make_layout_geometry(m);
    const auto S = SQ::compute_seamless_parameterization(A, G);   // throws if a transition loop fails
    BOOST_TEST(atlas_seam_gap(A, S) < 1e-9);
    SQ::Quad_soup soup = SQ::extract_quad_soup(A, S, G);
    SQ::relax_quad_soup(soup, A.complex(), G, 3);
    const Mesh q = quads_of(soup);
    const auto Qm = SQ::compute_quad_mesh_quality(q);
    inverted += Qm.inverted_quads;
    quads += Qm.quads;
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.quads == A.number_of_quads() * std::size_t(d * d));
    BOOST_TEST(Qm.quads == msc.saddles().size() * std::size_t(d * d));
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.manifold);
    BOOST_TEST(Qm.euler_characteristic == chi);
  }
  BOOST_TEST(atlases >= 6u);
  BOOST_TEST(merged > 0u);   // stacks of merged separatrices were met and composed through
  // Once the folds are untangled and the soup relaxed, few quads are inverted: at most one in
  // twenty over the set (issue 5 asks for none: measured 14 of 887, on the coarsest layouts)
  BOOST_TEST(20 * inverted <= quads, inverted << " of " << quads << " quads inverted");
}

const double pi = CGAL_PI;

// The largest distance from a border point of q to the border edges of m.
double border_gap(const Mesh& q, const Mesh& m)
{
  double gap = 0;
  for(auto v : q.vertices())
  {
    if(!q.is_border(v)) continue;
    double best = std::numeric_limits<double>::infinity();
    for(auto h : m.halfedges())
      if(m.is_border(h))
        best = (std::min)(best, std::sqrt(CGAL::squared_distance(q.point(v), K::Segment_3(m.point(m.source(h)), m.point(m.target(h))))));
    gap = (std::max)(gap, best);
  }
  return gap;
}

// The upper half (z > 0) of the unit sphere: a disk with a circle as its border.
Mesh upper_hemisphere(int levels)
{
  const Mesh ball = unit_sphere(levels);
  std::vector<Point> P;
  std::vector<std::array<std::size_t, 3>> T;
  std::map<Vertex, std::size_t> index;
  for(auto f : ball.faces())
  {
    std::array<Vertex, 3> v;
    int i = 0;
    double z = 0;
    for(auto x : CGAL::vertices_around_face(ball.halfedge(f), ball)) { v[i++] = x; z += ball.point(x).z(); }
    if(z <= 0) continue;
    std::array<std::size_t, 3> t;
    for(int k = 0; k < 3; ++k)
    {
      auto it = index.find(v[k]);
      if(it == index.end()) { it = index.emplace(v[k], P.size()).first; P.push_back(ball.point(v[k])); }
      t[k] = it->second;
    }
    T.push_back(t);
  }
  return from_soup(P, T);
}

// The quasi-dual atlas of cos 2x cos 2y (slightly tilted, so that no two values tie) on a grid
// of the square [0, π]²: the 2 × 2 layout of its quarters (see square_with_border_is_a_grid).
SQ::Quasi_dual_atlas square_atlas(const Mesh& m, int d)
{
  MSC msc(m, sample(m, [](const Point& p) { return std::cos(2 * p.x()) * std::cos(2 * p.y()) + 1e-3 * p.x() + 1.3e-3 * p.y(); }));
  msc.remove_low_valence_extrema(3);
  msc.separate_border_saddles();
  return SQ::Quasi_dual_atlas(msc, d);
}

BOOST_AUTO_TEST_CASE(fine_random_fields_have_no_inverted_quad)
{
  // the stress set at the sizes the pipeline asks for (a few hundred saddles, d = 3) instead of
  // the coarse layouts above, through the pipeline's last steps (collapse_and_relax,
  // fit_quad_soup_to_input, rotate_and_relax past 0.8 %): no quad inverted, every corner's scaled
  // Jacobian positive, every layout within issue 5's 1 % of the diagonal (0.44–2.02 % before the
  // fit; 1.00–1.03 % on two before the rotations: on the spheres of trials 0 and 8 the far place is
  // a needle, two quads 6–8 edges long from a node of valence 7 between grids of regular quads,
  // whose rotations start inverted in trial 0 and are opened by the relaxation)
  std::mt19937 rng(5);
  std::vector<double> distances;
  for(int trial = 0; trial < 10; ++trial)
  {
    const Mesh m = trial % 2 ? torus(160, 80) : unit_sphere(4);
    const long chi = long(m.number_of_vertices()) - long(m.number_of_edges()) + long(m.number_of_faces());
    MSC msc(m, random_field(m, rng, 16, 30.));
    msc.simplify(0.01);
    msc.remove_low_valence_extrema(3);
    BOOST_TEST_REQUIRE(msc.saddles().size() > 100u);
    const SQ::Quasi_dual_atlas A(msc, 3);
    BOOST_TEST_REQUIRE(A.is_valid(), A.error());
    const auto G = SQ::make_layout_geometry(m);
    const auto S = SQ::compute_seamless_parameterization(A, G);
    SQ::Quad_soup soup = SQ::extract_quad_soup(A, S, G);
    SQ::relax_quad_soup(soup, A.complex(), G, 3);
    auto distance_of = [&](const SQ::Quad_soup& s) { return SQ::compute_quad_mesh_quality_with_reference(quads_of(s), m).hausdorff_relative; };
    double distance = distance_of(soup);
    SQ::collapse_and_relax(soup, A.complex(), G, {}, distance, distance_of);
    SQ::Quad_soup fitted = soup;
    if(SQ::fit_quad_soup_to_input(fitted, A.complex(), G) > 0 && distance_of(fitted) < distance &&
       SQ::internal::inverted_quads(fitted) <= SQ::internal::inverted_quads(soup))
    {
      soup = std::move(fitted);   // (kept as the pipeline keeps it)
      distance = distance_of(soup);
    }
    std::size_t rotations = 0;
    if(distance > 0.008) rotations = SQ::rotate_and_relax(soup, A.complex(), G, {}, distance, distance_of);   // as the pipeline does
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(quads_of(soup), m);
    BOOST_TEST_MESSAGE("trial " << trial << ": " << Qm.hausdorff_relative << ", " << rotations << " rotations");
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == chi);
    BOOST_TEST(Qm.inverted_quads == 0u, "trial " << trial);
    BOOST_TEST(Qm.scaled_jacobian_min > 0, "trial " << trial);
    distances.push_back(Qm.hausdorff_relative);
  }
  std::sort(distances.begin(), distances.end());
  BOOST_TEST_MESSAGE("fine random fields: Hausdorff from " << distances.front() << " to " << distances.back());
  BOOST_TEST_REQUIRE(distances.size() == 10u);
  BOOST_TEST(distances.back() < 0.01, "the farthest at " << distances.back());
}

BOOST_AUTO_TEST_CASE(square_with_border_is_a_grid)
{
  // The Neumann product cos 2x cos 2y on [0,π]²: extrema at the 3 × 3 points (iπ/2, jπ/2),
  // saddles at the centres of the four quarters. The border saddles next to the corner and
  // mid-side maxima collapse onto them, so the layout is the 2 × 2 grid of quarters (corner
  // nodes of valence 1, mid-side nodes 2, the centre 4), and, every node on a grid vertex, the
  // parameterization is affine: the output is the (2d)² grid of the square, exactly.
  for(int d = 1; d <= 3; ++d)
  {
    const int N = 40;
    const Mesh m = planar_grid(N, N, pi, pi);
    const SQ::Quasi_dual_atlas A = square_atlas(m, d);
    BOOST_TEST_REQUIRE(A.is_valid(), A.error());
    BOOST_TEST(A.number_of_quads() == 4u);
    BOOST_TEST(A.number_of_nodes() == 9u);
    for(std::size_t n = 0; n < A.number_of_nodes(); ++n)
    {
      const Point& p = m.point(Vertex(static_cast<Mesh::size_type>(A.node(n).vertex)));
      const int on_sides = (std::abs(p.x()) < 1e-12 || std::abs(p.x() - pi) < 1e-12) + (std::abs(p.y()) < 1e-12 || std::abs(p.y() - pi) < 1e-12);
      BOOST_TEST(A.node_valence(n) == (on_sides == 2 ? 1 : on_sides == 1 ? 2 : 4), "node at " << p);
      BOOST_TEST(A.node(n).on_border == (on_sides > 0));
      BOOST_TEST(std::abs(p.x() * 2 / pi - std::round(p.x() * 2 / pi)) < 1e-12);
      BOOST_TEST(std::abs(p.y() * 2 / pi - std::round(p.y() * 2 / pi)) < 1e-12);
    }
    const auto G = SQ::make_layout_geometry(m);
    const auto S = SQ::compute_seamless_parameterization(A, G);
    BOOST_TEST(S.flipped_faces == 0u);
    BOOST_TEST(atlas_seam_gap(A, S) < 1e-9);
    SQ::Quad_soup soup = SQ::extract_quad_soup(A, S, G);
    BOOST_TEST(soup.unlocated_samples == 0u);
    SQ::relax_quad_soup(soup, A.complex(), G, 3);
    const Mesh q = quads_of(soup);
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST(Qm.quads == std::size_t(4 * d * d));
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(!Qm.closed);
    BOOST_TEST(Qm.manifold);
    BOOST_TEST(Qm.euler_characteristic == 1);
    BOOST_TEST(Qm.inverted_quads == 0u);
    BOOST_TEST(Qm.hausdorff_relative < 1e-9);
    const double step = pi / (2 * d);
    for(auto v : q.vertices())
    {
      const Point& p = q.point(v);
      BOOST_TEST(std::abs(p.x() / step - std::round(p.x() / step)) < 1e-8, "output point " << p);
      BOOST_TEST(std::abs(p.y() / step - std::round(p.y() / step)) < 1e-8, "output point " << p);
    }
  }
}

BOOST_AUTO_TEST_CASE(feature_line_becomes_a_grid_line)
{
  // The 6 × 6 grid of the square (as above, d = 3) has grid lines at y = kπ/6. A feature along
  // the mesh row y = π/5, a fifth of a grid step off the line y = π/6: the parameterization puts
  // that grid line on it, so output points lie on the feature exactly (and stay there through
  // the relaxation); without the feature none does.
  const int N = 40;
  const Mesh m = planar_grid(N, N, pi, pi);
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  BOOST_TEST_REQUIRE(A.is_valid(), A.error());
  const auto G = SQ::make_layout_geometry(m);
  std::vector<std::pair<double, std::size_t>> row;
  for(auto v : m.vertices())
    if(std::abs(m.point(v).y() - pi / 5) < 1e-12) row.emplace_back(m.point(v).x(), std::size_t(v));
  std::sort(row.begin(), row.end());
  BOOST_TEST_REQUIRE(row.size() == std::size_t(N + 1));
  std::vector<std::size_t> line;
  for(const auto& [x, v] : row) line.push_back(v);
  auto on_feature = [&](const SQ::Quad_soup& soup) {
    std::size_t n = 0;
    for(const auto& p : soup.points) n += std::abs(p[1] - pi / 5) < 1e-10 && p[0] > 1e-9 && p[0] < pi - 1e-9;
    return n;
  };
  const auto free = SQ::compute_seamless_parameterization(A, G);
  BOOST_TEST(on_feature(SQ::extract_quad_soup(A, free, G)) == 0u);
  const auto S = SQ::compute_seamless_parameterization(A, G, {line});
  BOOST_TEST(S.flipped_faces == 0u);
  BOOST_TEST(S.feature_runs == 1u);
  BOOST_TEST(S.feature_runs_dropped == 0u);
  BOOST_TEST(S.feature_vertices_on_grid_lines == std::size_t(N - 1));   // the border ends slide on the border
  BOOST_TEST(atlas_seam_gap(A, S) < 1e-9);
  SQ::Quad_soup soup = SQ::extract_quad_soup(A, S, G);
  BOOST_TEST(on_feature(soup) == 5u);   // x = kπ/6, k = 1..5
  SQ::relax_quad_soup(soup, A.complex(), G, 3, 17, {line});
  BOOST_TEST(on_feature(soup) == 5u);
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(quads_of(soup), m);
  BOOST_TEST(Qm.quads == 36u);
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(Qm.hausdorff_relative < 1e-9);
}

BOOST_AUTO_TEST_CASE(closest_points_in_double_arithmetic_match_epick)
{
  // the distances between layouts and input are searched in plain double arithmetic: the same
  // closest points as Epick's tree (to rounding), the object returned holding the point
  const Mesh m = torus(60, 24, 2., 0.7);
  std::vector<K::Triangle_3> triangles;
  for(auto f : m.faces())
  {
    const auto h = m.halfedge(f);
    triangles.emplace_back(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h))));
  }
  std::vector<K::Segment_3> segments;
  for(std::size_t t = 0; t < triangles.size(); t += 7) segments.emplace_back(triangles[t].vertex(0), triangles[t].vertex(1));
  typedef CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, std::vector<K::Triangle_3>::const_iterator>>> Tree;
  Tree epick(triangles.begin(), triangles.end());
  epick.accelerate_distance_queries();
  const SQ::internal::Closest_points<K::Triangle_3> on_triangles(triangles);
  const SQ::internal::Closest_points<K::Segment_3> on_segments(segments);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-3.5, 3.5);
  std::size_t far_off = 0, off_object = 0;
  for(int i = 0; i < 2000; ++i)
  {
    const K::Point_3 p(uniform(random), uniform(random), 0.4 * uniform(random));
    const double expected = CGAL::to_double(epick.squared_distance(p));
    far_off += !(std::abs(on_triangles.squared_distance(p) - expected) <= 1e-12 * (1 + expected));
    const auto hit = on_triangles.closest_point_and_index(p);
    off_object += !(hit.second < triangles.size() && CGAL::squared_distance(hit.first, triangles[hit.second]) < 1e-20);
    far_off += !(std::abs(CGAL::squared_distance(p, hit.first) - expected) <= 1e-12 * (1 + expected));
    // segments: against a linear scan
    double nearest = std::numeric_limits<double>::infinity();
    for(const auto& s : segments) nearest = (std::min)(nearest, CGAL::to_double(CGAL::squared_distance(p, s)));
    far_off += !(std::abs(on_segments.squared_distance(p) - nearest) <= 1e-12 * (1 + nearest));
  }
  BOOST_TEST(far_off == 0u);
  BOOST_TEST(off_object == 0u);
  BOOST_TEST(SQ::internal::Closest_points<K::Segment_3>(std::vector<K::Segment_3>()).empty());
}

BOOST_AUTO_TEST_CASE(relaxation_untangles_a_fold)
{
  // the 6 × 6 grid of the square (as above, d = 3) with an interior point pushed past its
  // neighbour: its quads are inverted; the repair rounds alone (no full round) untangle them
  const int N = 40;
  const Mesh m = planar_grid(N, N, pi, pi);
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  BOOST_TEST_REQUIRE(A.is_valid(), A.error());
  const auto G = SQ::make_layout_geometry(m);
  const SQ::Quad_soup grid = SQ::extract_quad_soup(A, SQ::compute_seamless_parameterization(A, G), G);
  // the point nearest (π/3, π/3) moved by 1.6 grid steps in x: past the next point
  std::size_t i = 0;
  for(std::size_t k = 0; k < grid.points.size(); ++k)
    if(std::hypot(grid.points[k][0] - pi / 3, grid.points[k][1] - pi / 3) < std::hypot(grid.points[i][0] - pi / 3, grid.points[i][1] - pi / 3)) i = k;
  SQ::Quad_soup folded = grid;
  folded.points[i][0] += 1.6 * pi / 6;
  BOOST_TEST_REQUIRE(SQ::compute_quad_mesh_quality(quads_of(folded)).inverted_quads > 0u);
  SQ::Quad_soup kept = folded;
  SQ::relax_quad_soup(kept, A.complex(), G, 0, 0);
  BOOST_TEST(SQ::compute_quad_mesh_quality(quads_of(kept)).inverted_quads > 0u);
  SQ::relax_quad_soup(folded, A.complex(), G, 0, 17);
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(quads_of(folded), m);
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(Qm.scaled_jacobian_min > 0);
  BOOST_TEST(Qm.hausdorff_relative < 1e-9);   // still on the square
}

BOOST_AUTO_TEST_CASE(untangling_opens_folds_and_evens_the_quads)
{
  // the 6 × 6 grid of the square (d = 3) with folds made by moving interior points round their
  // neighbours: two neighbours swapped, two points pushed past their neighbours together, and four
  // points of a quad turned round it. untangle_quad_soup() alone opens every fold (the smoothing
  // energy brings the grid back to squares), the points stay on the square, the quads are the same
  const Mesh m = planar_grid(40, 40, pi, pi);
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  BOOST_TEST_REQUIRE(A.is_valid(), A.error());
  const auto G = SQ::make_layout_geometry(m);
  const SQ::Quad_soup grid = SQ::extract_quad_soup(A, SQ::compute_seamless_parameterization(A, G), G);
  const double h = pi / 6;   // the grid step
  auto nearest = [&](double x, double y) {
    std::size_t i = 0;
    for(std::size_t k = 0; k < grid.points.size(); ++k)
      if(std::hypot(grid.points[k][0] - x, grid.points[k][1] - y) < std::hypot(grid.points[i][0] - x, grid.points[i][1] - y)) i = k;
    return i;
  };
  const std::size_t i = nearest(2 * h, 2 * h), j = nearest(3 * h, 2 * h), k = nearest(2 * h, 3 * h), l = nearest(3 * h, 3 * h);
  for(int fold = 0; fold < 3; ++fold)
  {
    SQ::Quad_soup soup = grid;
    auto& p = soup.points;
    if(fold == 0) std::swap(p[i], p[j]);
    if(fold == 1) p[i][0] += 1.6 * h, p[j][0] += 1.6 * h;
    if(fold == 2)
    {
      const auto first = p[i];
      p[i] = p[j], p[j] = p[l], p[l] = p[k], p[k] = first;
    }
    BOOST_TEST_REQUIRE(SQ::compute_quad_mesh_quality(quads_of(soup)).inverted_quads > 0u, "fold " << fold);
    BOOST_TEST(SQ::untangle_quad_soup(soup, A.complex(), G) > 0u);
    BOOST_TEST((soup.quads == grid.quads));
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(quads_of(soup), m);
    BOOST_TEST(Qm.inverted_quads == 0u, "fold " << fold);
    BOOST_TEST(Qm.scaled_jacobian_min > 0.9, "fold " << fold << ": " << Qm.scaled_jacobian_min);
    BOOST_TEST(Qm.hausdorff_relative < 1e-9);
  }
  // nothing inverted: nothing moves
  SQ::Quad_soup fine = grid;
  BOOST_TEST(SQ::untangle_quad_soup(fine, A.complex(), G) == 0u);
  BOOST_TEST((fine.points == grid.points));
}

BOOST_AUTO_TEST_CASE(relaxation_searches_where_smoothing_cannot)
{
  // Four quads round a point i (scaled by 0.4 about the square's centre, on the plane); its left
  // neighbour e2 = (0.1, 0) lies right of it, so the quads are valid only for i on (0.1, 1) × {0},
  // while the neighbours' mean (−0.225, 0) and the quads' centres' mean lie left of it: no
  // smoothing step untangles i. The last rounds' search does, and the points stay on the plane.
  const Mesh m = planar_grid(40, 40, pi, pi);
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  BOOST_TEST_REQUIRE(A.is_valid(), A.error());
  const auto G = SQ::make_layout_geometry(m);
  SQ::Quad_soup soup;
  const double s = 0.4;
  auto at = [&](double x, double y) {
    soup.points.push_back({pi / 2 + s * x, pi / 2 + s * y, 0.});
    return soup.points.size() - 1;
  };
  const std::size_t i = at(0, 0), e0 = at(1, 0), c01 = at(1, 1), e1 = at(-1, 1), c12 = at(-1.5, 0.5), e2 = at(0.1, 0),
                    c23 = at(-1.5, -0.5), e3 = at(-1, -1), c30 = at(1, -1);
  soup.quads = {{i, e0, c01, e1}, {i, e1, c12, e2}, {i, e2, c23, e3}, {i, e3, c30, e0}};
  BOOST_TEST_REQUIRE(SQ::compute_quad_mesh_quality(quads_of(soup)).inverted_quads == 2u);
  SQ::Quad_soup at_mean = soup;
  for(int k = 0; k < 2; ++k)
    at_mean.points[i][k] = 0.25 * (soup.points[e0][k] + soup.points[e1][k] + soup.points[e2][k] + soup.points[e3][k]);
  BOOST_TEST(SQ::compute_quad_mesh_quality(quads_of(at_mean)).inverted_quads > 0u);   // smoothing cannot
  SQ::relax_quad_soup(soup, A.complex(), G, 3, 17);
  const auto Qm = SQ::compute_quad_mesh_quality(quads_of(soup));
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(Qm.scaled_jacobian_min > 0);
  BOOST_TEST(soup.points[i][0] > soup.points[e2][0]);   // i went right of e2
  for(const auto& p : soup.points) BOOST_TEST(std::abs(p[2]) < 1e-12);
}

BOOST_AUTO_TEST_CASE(rotation_turns_an_edge_off_a_valley)
{
  // A valley z = −k (v − u/2)² (u, v: coordinates about the square's centre, over s) and two quads
  // of a regular hexagon a, c2, d2, b, c1, d1 (its corners on the input) sharing the edge a–b,
  // which crosses the valley k below its bottom; of the hexagon's other diagonals, d2–d1 runs along
  // the bottom and c2–c1 crosses it. rotate_far_edges() turns a–b into d2–d1: two quads with the same
  // points and χ, none inverted, the new edge on the input, the hexagon's corners flagged; a nearer
  // threshold than the edge's distance leaves the quads be
  const int N = 60;
  const double s = 0.8, k = 0.3 * s, cx = pi / 2, cy = pi / 2;
  Mesh m = planar_grid(N, N, pi, pi);
  auto valley = [&](double x, double y) { const double u = (x - cx) / s, v = (y - cy) / s; return -k * CGAL::square(v - u / 2); };
  for(auto v : m.vertices()) m.point(v) = Point(m.point(v).x(), m.point(v).y(), valley(m.point(v).x(), m.point(v).y()));
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  const auto G = SQ::make_layout_geometry(m);
  SQ::Quad_soup soup;
  auto at = [&](double u, double v) {
    soup.points.push_back({cx + s * u, cy + s * v, valley(cx + s * u, cy + s * v)});
    return soup.points.size() - 1;
  };
  const std::size_t a = at(0, -1), c2 = at(1, -0.5), d2 = at(1, 0.5), b = at(0, 1), c1 = at(-1, 0.5), d1 = at(-1, -0.5);
  soup.quads = {{a, b, c1, d1}, {b, a, c2, d2}};
  const Mesh before = quads_of(soup);
  auto edge_distance = [&](std::size_t i, std::size_t j) {
    const auto& p = soup.points[i];
    const auto& q = soup.points[j];
    const double x = 0.5 * (p[0] + q[0]), y = 0.5 * (p[1] + q[1]), z = 0.5 * (p[2] + q[2]);
    return std::abs(z - valley(x, y));   // vertically: an upper bound of the distance
  };
  BOOST_TEST_REQUIRE(edge_distance(a, b) > 0.9 * k);
  BOOST_TEST_REQUIRE(SQ::compute_quad_mesh_quality(before).inverted_quads == 0u);
  SQ::Quad_soup kept = soup;
  BOOST_TEST(SQ::rotate_far_edges(kept, A.complex(), G, {}, 2 * k) == 0u);   // nothing that far
  BOOST_TEST((kept.quads == soup.quads));
  std::vector<char> changed;
  BOOST_TEST(SQ::rotate_far_edges(soup, A.complex(), G, {}, 0.1 * k, &changed) == 2u);
  auto has_edge = [&](std::size_t i, std::size_t j) {
    for(const auto& q : soup.quads)
      for(int c = 0; c < 4; ++c)
        if(std::minmax(q[c], q[(c + 1) % 4]) == std::minmax(i, j)) return true;
    return false;
  };
  BOOST_TEST(!has_edge(a, b));
  BOOST_TEST(has_edge(d1, d2));
  BOOST_TEST(edge_distance(d1, d2) < 1e-3 * k);
  const Mesh after = quads_of(soup);
  const auto Qm = SQ::compute_quad_mesh_quality(after);
  BOOST_TEST(Qm.quads == 2u);
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(Qm.euler_characteristic == SQ::compute_quad_mesh_quality(before).euler_characteristic);
  BOOST_TEST(Qm.manifold);
  BOOST_TEST_REQUIRE(changed.size() == soup.points.size());
  for(std::size_t v : {a, b, c1, c2, d1, d2}) BOOST_TEST(changed[v] == 1);
}

BOOST_AUTO_TEST_CASE(split_halves_an_edge_over_a_dome)
{
  // A dome z = k (1 − r²/s²) over the square's centre and two quads of a regular hexagon of radius
  // s (its corners on the rim, z = 0) sharing the edge a–b through the top, k below it; the
  // hexagon's other diagonals also pass under the top, so no rotation is nearer. split_far_edges()
  // puts a point p on the top joined to every other corner: three quads, V + 1, E + 2, F + 1 (χ
  // kept), none inverted, manifold, p's edges about k/4 below the dome (a quarter of the sagitta),
  // the hexagon's corners and p flagged; a threshold beyond the edge's distance leaves the quads be
  const int N = 60;
  const double s = 0.8, k = 0.25 * s, cx = pi / 2, cy = pi / 2;
  Mesh m = planar_grid(N, N, pi, pi);
  auto dome = [&](double x, double y) { return k * (std::max)(0., 1. - (CGAL::square(x - cx) + CGAL::square(y - cy)) / (s * s)); };
  for(auto v : m.vertices()) m.point(v) = Point(m.point(v).x(), m.point(v).y(), dome(m.point(v).x(), m.point(v).y()));
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  const auto G = SQ::make_layout_geometry(m);
  SQ::Quad_soup soup;
  auto at = [&](double angle) {
    const double x = cx + s * std::cos(angle), y = cy + s * std::sin(angle);
    soup.points.push_back({x, y, dome(x, y)});
    return soup.points.size() - 1;
  };
  // counter-clockwise a, c2, d2, b, c1, d1
  const std::size_t a = at(-pi / 2), c2 = at(-pi / 6), d2 = at(pi / 6), b = at(pi / 2), c1 = at(5 * pi / 6), d1 = at(7 * pi / 6);
  soup.quads = {{a, b, c1, d1}, {b, a, c2, d2}};
  const Mesh before = quads_of(soup);
  auto farthest_on = [&](const SQ::Quad_soup& S, std::size_t i, std::size_t j) {
    double far = 0;   // vertically, at the quarter points: an upper bound of the distance there
    for(double t : {0.25, 0.5, 0.75})
    {
      std::array<double, 3> x;
      for(int c = 0; c < 3; ++c) x[c] = (1 - t) * S.points[i][c] + t * S.points[j][c];
      far = (std::max)(far, std::abs(x[2] - dome(x[0], x[1])));
    }
    return far;
  };
  BOOST_TEST_REQUIRE(farthest_on(soup, a, b) > 0.95 * k);
  SQ::Quad_soup rotated = soup;
  BOOST_TEST(SQ::rotate_far_edges(rotated, A.complex(), G, {}, 0.1 * k) == 0u);   // every diagonal under the top
  SQ::Quad_soup kept = soup;
  BOOST_TEST(SQ::split_far_edges(kept, A.complex(), G, {}, 2 * k) == 0u);   // nothing that far
  BOOST_TEST((kept.quads == soup.quads));
  BOOST_TEST(kept.points.size() == soup.points.size());
  std::vector<char> changed;
  BOOST_TEST_REQUIRE(SQ::split_far_edges(soup, A.complex(), G, {}, 0.1 * k, &changed, -0.5) == 1u);
  BOOST_TEST_REQUIRE(soup.points.size() == 7u);
  const std::size_t p = 6;
  BOOST_TEST(std::abs(soup.points[p][2] - k) < 0.02 * k);   // on the top
  BOOST_TEST(std::hypot(soup.points[p][0] - cx, soup.points[p][1] - cy) < 0.05 * s);
  std::size_t edges_of_p = 0;
  for(const auto& q : soup.quads)
    for(int c = 0; c < 4; ++c)
    {
      BOOST_TEST((std::minmax(q[c], q[(c + 1) % 4]) != std::minmax(a, b)));   // the edge is gone
      if(q[c] == p)
      {
        ++edges_of_p;
        BOOST_TEST(farthest_on(soup, p, q[(c + 1) % 4]) < 0.3 * k);
      }
    }
  BOOST_TEST(edges_of_p == 3u);
  const auto Qb = SQ::compute_quad_mesh_quality(before);
  const auto Qa = SQ::compute_quad_mesh_quality(quads_of(soup));
  BOOST_TEST(Qa.quads == 3u);
  BOOST_TEST(Qa.faces == 3u);
  BOOST_TEST(Qa.inverted_quads == 0u);
  BOOST_TEST(Qa.scaled_jacobian_min > 0.3);
  BOOST_TEST(Qa.manifold);
  BOOST_TEST(Qa.euler_characteristic == Qb.euler_characteristic);
  BOOST_TEST(Qa.edges == Qb.edges + 2);
  BOOST_TEST_REQUIRE(changed.size() == soup.points.size());
  for(std::size_t v : {a, b, c1, c2, d1, d2, p}) BOOST_TEST(changed[v] == 1);
}

BOOST_AUTO_TEST_CASE(quads_read_along_the_nearer_diagonal)
{
  // A roof folded along the diagonal from (1, 0) to (0, 1) (two triangles, the corners (1, 0) and
  // (0, 1) raised by h) and the quad of its four corners written from (0, 0): read along 0–2 it
  // leaves the roof by about h/2 at its centre; choose_quad_diagonals() starts it from (1, 0), so
  // that 0–2 is the fold, the same corners in the same cyclic order; a flat quad is left as it is
  const double h = 0.4;
  const std::vector<SQ::internal::Canonical_kernel::Triangle_3> roof{
    {{0, 0, 0}, {1, 0, h}, {0, 1, h}}, {{1, 0, h}, {1, 1, 0}, {0, 1, h}}, {{2, 0, 0}, {3, 0, 0}, {3, 1, 0}}, {{2, 0, 0}, {3, 1, 0}, {2, 1, 0}}};
  const SQ::internal::Input_triangles tree(roof);
  SQ::Quad_soup soup;
  soup.points = {{0, 0, 0}, {1, 0, h}, {1, 1, 0}, {0, 1, h}, {2, 0, 0}, {3, 0, 0}, {3, 1, 0}, {2, 1, 0}};
  soup.quads = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  auto distance_of_halves = [&](const SQ::Quad_soup& S) {
    const auto& q = S.quads[0];
    double far = 0;
    for(const auto& t : {std::array<std::size_t, 3>{q[0], q[1], q[2]}, std::array<std::size_t, 3>{q[0], q[2], q[3]}})
    {
      const auto& x = S.points[t[0]];
      const auto& y = S.points[t[1]];
      const auto& z = S.points[t[2]];
      const SQ::internal::Canonical_kernel::Point_3 c((x[0] + y[0] + z[0]) / 3, (x[1] + y[1] + z[1]) / 3, (x[2] + y[2] + z[2]) / 3);
      far = (std::max)(far, std::sqrt(tree.squared_distance(c)));
    }
    return far;
  };
  BOOST_TEST_REQUIRE(distance_of_halves(soup) > 0.1 * h);
  BOOST_TEST(SQ::internal::choose_quad_diagonals(tree, soup) == 1u);
  BOOST_TEST((soup.quads[0] == std::array<std::size_t, 4>{1, 2, 3, 0}));
  BOOST_TEST((soup.quads[1] == std::array<std::size_t, 4>{4, 5, 6, 7}));
  BOOST_TEST(distance_of_halves(soup) < 1e-12);
  BOOST_TEST(SQ::internal::choose_quad_diagonals(tree, soup) == 0u);   // already along the fold
}

BOOST_AUTO_TEST_CASE(fit_draws_the_quads_onto_a_peak)
{
  // A cone z = 1 − r / (π/4) (0 beyond) round the centre of the square's fine grid, and a 7 × 7
  // quad grid with its points on the grid's vertices: the peak is at the centre of a quad, whose
  // corners (0.32 from it, z = 0.6) cut it off by 0.4. The fit moves corners towards the peak (half
  // an edge at most a move) until the input lies within a third of the mean quad edge (0.5) from
  // the quads; every point is
  // still on the input, the border points stay, no quad is inverted; where the quads lie on the
  // input (the flat square) nothing moves
  const int N = 42, n = 7;
  Mesh m = planar_grid(N, N, pi, pi);
  auto cone = [](double x, double y) { return (std::max)(0., 1. - std::hypot(x - pi / 2, y - pi / 2) / (pi / 4)); };
  for(auto v : m.vertices()) m.point(v) = Point(m.point(v).x(), m.point(v).y(), cone(m.point(v).x(), m.point(v).y()));
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  const auto G = SQ::make_layout_geometry(m);
  SQ::Quad_soup soup;
  for(int j = 0; j <= n; ++j)
    for(int i = 0; i <= n; ++i)
    {
      const Point& p = m.point(Vertex(std::size_t(j * (N / n) * (N + 1) + i * (N / n))));   // the grid vertex there
      soup.points.push_back({p.x(), p.y(), p.z()});
    }
  for(int j = 0; j < n; ++j)
    for(int i = 0; i < n; ++i)
    {
      const std::size_t a = std::size_t(j * (n + 1) + i);
      soup.quads.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  std::vector<K::Triangle_3> input;
  for(auto f : m.faces())
  {
    const auto h = m.halfedge(f);
    input.emplace_back(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h))));
  }
  // the largest distance from the input's vertices to the quads
  auto gap = [&](const SQ::Quad_soup& s) {
    double far = 0;
    auto at = [&](std::size_t i) { return Point(s.points[i][0], s.points[i][1], s.points[i][2]); };
    for(auto v : m.vertices())
    {
      double d = std::numeric_limits<double>::infinity();
      for(const auto& q : s.quads)
        d = (std::min)({d, CGAL::squared_distance(m.point(v), K::Triangle_3(at(q[0]), at(q[1]), at(q[2]))),
                        CGAL::squared_distance(m.point(v), K::Triangle_3(at(q[0]), at(q[2]), at(q[3])))});
      far = (std::max)(far, std::sqrt(d));
    }
    return far;
  };
  const double before = gap(soup);
  BOOST_TEST_REQUIRE(before > 0.35);
  SQ::Quad_soup fitted = soup;
  const std::size_t moves = SQ::fit_quad_soup_to_input(fitted, A.complex(), G);
  const double after = gap(fitted);
  BOOST_TEST_MESSAGE("peak: " << moves << " moves, input to quads " << before << " → " << after);
  BOOST_TEST(moves > 0u);
  BOOST_TEST(after < 0.3 * before);
  for(std::size_t i = 0; i < fitted.points.size(); ++i)
  {
    const Point p(fitted.points[i][0], fitted.points[i][1], fitted.points[i][2]);
    double d = std::numeric_limits<double>::infinity();
    for(const auto& t : input) d = (std::min)(d, CGAL::squared_distance(p, t));
    BOOST_TEST(d < 1e-20);
    const int r = int(i) / (n + 1), c = int(i) % (n + 1);
    if(r == 0 || r == n || c == 0 || c == n) BOOST_TEST((fitted.points[i] == soup.points[i]));
  }
  BOOST_TEST(fitted.quads == soup.quads);
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(quads_of(fitted), m);
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(Qm.scaled_jacobian_min > 0);
  BOOST_TEST(Qm.hausdorff_relative < SQ::compute_quad_mesh_quality_with_reference(quads_of(soup), m).hausdorff_relative);
  SQ::Quad_soup flat = soup;
  for(auto& p : flat.points) p[2] = 0;
  const Mesh plane = planar_grid(N, N, pi, pi);
  const SQ::Quasi_dual_atlas B = square_atlas(plane, 3);
  BOOST_TEST(SQ::fit_quad_soup_to_input(flat, B.complex(), SQ::make_layout_geometry(plane)) == 0u);
}

// The collapse tests' setting: the square [0, π]² (a grid of 40 × 40 vertices) with its 2 × 2
// atlas and geometry, and an n × n grid of quads over [0, π] × [y0, π] on it, leaving out the
// quads (x, y) that `skip` names.
struct Collapse_case
{
  static constexpr int n = 6;
  const double step = pi / n;
  const Mesh m = planar_grid(40, 40, pi, pi);
  const SQ::Quasi_dual_atlas A = square_atlas(m, 3);
  const SQ::Layout_geometry G = SQ::make_layout_geometry(m);
  SQ::Quad_soup soup;
  static std::size_t id(int x, int y) { return std::size_t(y * (n + 1) + x); }
  explicit Collapse_case(double y0 = 0, const std::function<bool(int, int)>& skip = {})
  {
    for(int y = 0; y <= n; ++y)
      for(int x = 0; x <= n; ++x) soup.points.push_back({x * step, y0 + y * (pi - y0) / n, 0.});
    for(int y = 0; y < n; ++y)
      for(int x = 0; x < n; ++x)
        if(!skip || !skip(x, y)) soup.quads.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1), id(x, y + 1)});
  }
};

BOOST_AUTO_TEST_CASE(collapse_removes_an_inverted_ear)
{
  // A 6 × 6 grid of quads on [0, π] × [π/6, π] with an ear below its lower border: a quad on the
  // side between its points 2 and 3, its two other corners swapped (a bow tie, inverted), so that
  // three of its sides are border. Neither of its diagonals can be collapsed (each joins two
  // border points); the ear goes with its two corners of one quad: the grid again, its 36 quads
  // and 49 points, a manifold disk (χ = 1), none inverted, the node points of the ear's corners
  // moved to the side's ends.
  Collapse_case C(pi / 6);
  BOOST_TEST_REQUIRE(C.A.is_valid(), C.A.error());
  SQ::Quad_soup& soup = C.soup;
  auto id = &Collapse_case::id;
  const std::vector<std::array<std::size_t, 4>> grid = soup.quads;
  const std::vector<std::array<double, 3>> grid_points = soup.points;
  const std::size_t e1 = soup.points.size(), e2 = e1 + 1;
  soup.points.push_back({2.7 * C.step, 0.5 * C.step, 0.});
  soup.points.push_back({2.3 * C.step, 0.5 * C.step, 0.});
  soup.quads.push_back({id(3, 0), id(2, 0), e1, e2});
  soup.node_point = {id(0, 0), id(C.n, 0), id(C.n, C.n), id(0, C.n), e1, e2};
  BOOST_TEST_REQUIRE(SQ::internal::inverted_quads(soup) == 1u);
  const std::size_t removed = SQ::collapse_inverted_quads(soup, C.A.complex(), C.G);
  BOOST_TEST(removed == 1u);
  BOOST_TEST((soup.quads == grid));
  BOOST_TEST((soup.points == grid_points));
  const auto Qm = SQ::compute_quad_mesh_quality(quads_of(soup));
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.manifold);
  BOOST_TEST(Qm.euler_characteristic == 1);
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(soup.node_point.size() == 6u);
  BOOST_TEST(soup.node_point[4] == id(2, 0));   // each to the end next to it in the ear
  BOOST_TEST(soup.node_point[5] == id(3, 0));
}

BOOST_AUTO_TEST_CASE(collapse_of_any_kind_takes_what_improving_refuses)
{
  // A 6 × 6 grid of quads on [0, π]² whose two lower quads between points 2 and 4 are three: a
  // quad (2, 3, 4, c) flat at the border point 3 (a corner of 180°: inverted), c inside, and two
  // quads from c up to the row above, whose middle point is drawn down next to c. Collapsing c
  // onto 3 (the only diagonal with a point inside) leaves a quad folded, so the default
  // collapses refuse it; Collapses::any takes it (for a relaxation after), ears are not there to
  // take, and the soup stays pure quads, a manifold disk (χ = 1).
  Collapse_case C(0, [](int x, int y) { return y == 0 && (x == 2 || x == 3); });
  BOOST_TEST_REQUIRE(C.A.is_valid(), C.A.error());
  SQ::Quad_soup& soup = C.soup;
  auto id = &Collapse_case::id;
  const std::size_t c = soup.points.size();
  soup.points.push_back({3.5 * C.step, 0.3 * C.step, 0.});
  soup.points[id(3, 1)] = {3.5 * C.step, 0.4 * C.step, 0.};
  soup.quads.push_back({id(2, 0), id(3, 0), id(4, 0), c});
  soup.quads.push_back({id(2, 0), c, id(3, 1), id(2, 1)});
  soup.quads.push_back({c, id(4, 0), id(4, 1), id(3, 1)});
  BOOST_TEST_REQUIRE(SQ::internal::inverted_quads(soup) == 1u);
  BOOST_TEST_REQUIRE(!(SQ::internal::quad_scaled_jacobian(soup, soup.quads.size() - 3) > 0));
  SQ::Quad_soup improving = soup, ears = soup, any = soup;
  BOOST_TEST(SQ::collapse_inverted_quads(improving, C.A.complex(), C.G) == 0u);
  BOOST_TEST((improving.quads == soup.quads));
  BOOST_TEST(SQ::collapse_inverted_quads(ears, C.A.complex(), C.G, SQ::Collapses::ears) == 0u);
  BOOST_TEST(SQ::collapse_inverted_quads(any, C.A.complex(), C.G, SQ::Collapses::any) >= 1u);
  BOOST_TEST(any.quads.size() < soup.quads.size());
  const auto Qm = SQ::compute_quad_mesh_quality(quads_of(any));
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.manifold);
  BOOST_TEST(Qm.euler_characteristic == 1);
}

BOOST_AUTO_TEST_CASE(collapse_removes_an_inverted_quad)
{
  // A 6 × 6 grid of quads on the square [0, π]² with the interior point i pushed 0.9 steps towards
  // its diagonal neighbour: exactly one quad is inverted. The collapse merges the two and removes
  // it: 35 quads, none inverted, a manifold disk (χ = 1) on the plane; the node points and the
  // line of side points through i follow the merged point, each step of the line an output edge.
  Collapse_case C;
  BOOST_TEST_REQUIRE(C.A.is_valid(), C.A.error());
  SQ::Quad_soup& soup = C.soup;
  auto id = &Collapse_case::id;
  const std::size_t i = id(2, 3);
  soup.points[i][0] += 0.9 * C.step;
  soup.points[i][1] += 0.9 * C.step;
  soup.node_point = {id(0, 0), id(C.n, 0), id(C.n, C.n), id(0, C.n), i, id(3, 4)};
  soup.side_points.push_back({});
  for(int x = 0; x <= C.n; ++x) soup.side_points[0].push_back(id(x, 3));
  BOOST_TEST_REQUIRE(SQ::internal::inverted_quads(soup) == 1u);
  const std::size_t removed = SQ::collapse_inverted_quads(soup, C.A.complex(), C.G);
  BOOST_TEST(removed == 1u);
  BOOST_TEST(soup.quads.size() == std::size_t(C.n * C.n - 1));
  BOOST_TEST(SQ::internal::inverted_quads(soup) == 0u);
  const Mesh q = quads_of(soup);
  const auto Qm = SQ::compute_quad_mesh_quality(q);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.manifold);
  BOOST_TEST(Qm.euler_characteristic == 1);
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(Qm.scaled_jacobian_min > 0);
  BOOST_TEST(soup.points.size() == std::size_t((C.n + 1) * (C.n + 1) - 1));
  for(const auto& p : soup.points) BOOST_TEST(std::abs(p[2]) < 1e-12);
  BOOST_TEST(soup.node_point.size() == 6u);
  for(std::size_t v : soup.node_point) BOOST_TEST(v < soup.points.size());
  BOOST_TEST(soup.node_point[4] == soup.node_point[5]);   // i and its diagonal neighbour are one point
  std::set<std::pair<std::size_t, std::size_t>> edges;
  for(const auto& f : soup.quads)
    for(int k = 0; k < 4; ++k) edges.insert(std::minmax(f[k], f[(k + 1) % 4]));
  const auto& line = soup.side_points[0];
  BOOST_TEST(line.size() == std::size_t(C.n + 1));
  for(std::size_t k = 0; k + 1 < line.size(); ++k) BOOST_TEST(edges.count(std::minmax(line[k], line[k + 1])) == 1u);
}

BOOST_AUTO_TEST_CASE(random_fields_with_border_give_open_quad_meshes)
{
  // On a square and a hemisphere: wherever the atlas is valid the output is its d × d
  // subdivision, every face a quad, a manifold with border and the input's Euler characteristic,
  // its border points on the input's border; the charts agree across every interior edge and
  // every border vertex lies on its border side.
  std::mt19937 rng(5);
  std::size_t valid = 0, trials = 0;
  for(int trial = 0; trial < 10; ++trial)
  {
    const Mesh m = trial % 2 ? upper_hemisphere(4) : planar_grid(50, 50);
    const long chi = long(m.number_of_vertices()) - long(m.number_of_edges()) + long(m.number_of_faces());
    MSC msc(m, random_field(m, rng, 6));
    msc.simplify(0.01);
    msc.remove_low_valence_extrema(3);
    msc.separate_border_saddles();
    BOOST_TEST(msc.check_invariants().empty(), msc.check_invariants());
    const int d = 2 + trial % 3;
    const SQ::Quasi_dual_atlas A(msc, d);
    ++trials;
    if(!A.is_valid()) { BOOST_TEST_MESSAGE("trial " << trial << ": " << A.error()); continue; }
    BOOST_TEST(nodes_unlike_placement(msc, A) == 0u);
    ++valid;
    const auto G = SQ::make_layout_geometry(m);
    const auto S = SQ::compute_seamless_parameterization(A, G);
    BOOST_TEST(atlas_seam_gap(A, S) < 1e-9);
    const auto& C = A.complex();
    for(std::size_t t = 0; t < C.number_of_faces(); ++t)
      for(std::size_t k = 0; k < 3; ++k)
      {
        if(A.halfedges().opposite[3 * t + k] != SQ::Triangle_halfedges::none) continue;
        for(std::size_t j = 0; j < 2; ++j)
        {
          const auto& line = A.border_line(6 * t + 2 * k + j);
          BOOST_TEST_REQUIRE(line[2] == 1.);
          const std::size_t h = j == 0 ? 3 * t + k : 3 * t + (k + 2) % 3;   // the corner at v_k or v_{k-1}
          BOOST_TEST(std::abs(S.corner_uv[h][static_cast<int>(line[0])] - line[1]) < 1e-9);
        }
      }
    SQ::Quad_soup soup = SQ::extract_quad_soup(A, S, G);
    SQ::relax_quad_soup(soup, A.complex(), G, 3);
    const Mesh q = quads_of(soup);
    const auto Qm = SQ::compute_quad_mesh_quality(q);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.quads == A.number_of_quads() * std::size_t(d * d));
    BOOST_TEST(!Qm.closed);
    BOOST_TEST(Qm.manifold);
    BOOST_TEST(Qm.euler_characteristic == chi);
    BOOST_TEST(border_gap(q, m) < 1e-9);
  }
  BOOST_TEST(2 * valid >= trials, valid << " valid atlases of " << trials);
}

// A level-4 sphere with the stars of `holes` vertices far apart removed: holes of five or six edges.
inline Mesh sphere_with_small_holes(int holes)
{
  const Mesh s = unit_sphere(4);
  std::vector<char> removed(s.number_of_vertices(), 0), near(s.number_of_vertices(), 0);
  int made = 0;
  for(std::size_t i = 0; i < s.number_of_vertices() && made < holes; i += 37)
  {
    const Vertex v(static_cast<Mesh::size_type>(i));
    if(near[i]) continue;
    removed[i] = 1;
    ++made;
    for(auto u : s.vertices_around_target(s.halfedge(v)))   // two rings kept apart
      for(auto w : s.vertices_around_target(s.halfedge(u))) near[std::size_t(w)] = 1;
  }
  std::vector<Point> points;
  std::vector<std::size_t> index(s.number_of_vertices());
  for(auto v : s.vertices())
    if(!removed[std::size_t(v)]) { index[std::size_t(v)] = points.size(); points.push_back(s.point(v)); }
  std::vector<std::array<std::size_t, 3>> triangles;
  for(auto f : s.faces())
  {
    std::array<std::size_t, 3> t{};
    int k = 0;
    bool keep = true;
    for(auto v : s.vertices_around_face(s.halfedge(f))) { keep = keep && !removed[std::size_t(v)]; t[k++] = index[std::size_t(v)]; }
    if(keep) triangles.push_back(t);
  }
  return from_soup(points, triangles);
}

BOOST_AUTO_TEST_CASE(small_holes_leave_one_border_saddle_a_maximum)
{
  // a small hole has one border minimum and one border saddle, whose two descending paths end at
  // that minimum: a maximum reached by the saddles of two such holes cannot be freed by cancelling
  // one with its minimum, and the atlas refused every layout of CGAL's elephant-with-holes; the
  // separation now splits a maximum off instead. On 40 holes and four random fields: every
  // maximum reached by one border saddle at most (up to 7 before), the invariants kept. (The
  // atlases of these fields are still refused, for want of a free endpoint of a border saddle:
  // other saddles' descending paths to the hole's minimum cross its rim. The pipeline then
  // doubles the eigenvalue or refines the mesh: api/components_without_a_layout_at_first.)
  const Mesh m = sphere_with_small_holes(40);
  std::size_t holes = 0;
  for(auto h : m.halfedges()) holes += m.is_border(h);
  BOOST_TEST_REQUIRE(holes >= 150u);   // border edges: 40 holes of 5 or 6
  std::mt19937 rng(3);
  for(int trial = 0; trial < 4; ++trial)
  {
    const Eigen::VectorXd f = random_field(m, rng, 8, 12.);
    MSC msc = SQ::internal::simplified_complex(m, f, 150, CGAL::parameters::default_values());
    BOOST_TEST(msc.check_invariants().empty(), msc.check_invariants());
    std::map<std::size_t, int> border_saddles_at;
    for(const auto& sp : msc.separatrices())
      if(sp.ascending && sp.extremum != SQ::internal::no_cell && msc.triangle_complex().edge_faces[sp.saddle][1] == SQ::internal::no_cell)
        ++border_saddles_at[sp.extremum];
    int most = 0;
    for(const auto& [x, n] : border_saddles_at) most = (std::max)(most, n);
    BOOST_TEST(most <= 1, "trial " << trial << ": a maximum reached by " << most << " border saddles");
    const SQ::Quasi_dual_atlas A(msc, 2);
    if(!A.is_valid()) BOOST_TEST_MESSAGE("trial " << trial << ": " << A.error());
  }
}

BOOST_AUTO_TEST_CASE(border_corners_are_found_where_the_border_turns)
{
  // a square: its four corners and the vertices next to them along the border, nothing else;
  // a hemisphere cut along its mesh edges (a jagged border, vertex turns of ±60°): none
  const Mesh square = planar_grid(40, 40);
  const std::vector<char> c = SQ::border_corners(square);
  std::size_t flagged = 0;
  for(auto v : square.vertices())
  {
    if(!c[std::size_t(v)]) continue;
    ++flagged;
    const Point& p = square.point(v);
    const double to_corner = (std::min)(p.x(), 1. - p.x()) + (std::min)(p.y(), 1. - p.y());
    BOOST_TEST(to_corner <= 2. / 40 + 1e-12, "flagged at " << p);
  }
  for(std::size_t v : {std::size_t(0), std::size_t(40), std::size_t(41 * 40), std::size_t(41 * 41 - 1)}) BOOST_TEST(c[v] == 1);
  BOOST_TEST(flagged >= 4u);
  BOOST_TEST(flagged <= 4u * 5u);
  const Mesh dome = upper_hemisphere(4);
  std::size_t jagged = 0;
  for(auto v : dome.vertices()) jagged += dome.is_border(v) && dome.point(v).z() < 0.2;
  BOOST_TEST(jagged > 50u);
  const std::vector<char> d = SQ::border_corners(dome);
  BOOST_TEST(std::count(d.begin(), d.end(), 1) == 0);
}

BOOST_AUTO_TEST_CASE(fine_random_fields_with_border)
{
  // The stress set with a border at the pipeline's sizes (16 modes, a few hundred saddles, d = 3)
  // on a square and a hemisphere, through the pipeline's steps (the border nodes of one quad away
  // from the corners removed; collapse_and_relax, the fit, rotate_and_relax, untangle_quad_soup): nearly every atlas valid,
  // no layout border node of one quad left but at a corner or a few where a side would bend, the
  // output pure quads, a manifold disk (χ = 1) whose border lies on the input's and keeps the
  // square's corners, within 1 % of the input (after the fit and the rotations), its border edges
  // evenly spread on the jagged hemisphere border, and no quad inverted over the set, as issue 5
  // asks (before the removal of those border nodes 1–3 % were left, every one
  // on the squares at such a node, a 180° corner no move or collapse opens)
  std::mt19937 rng(5);
  std::size_t valid = 0, before = 0, after_collapses = 0, after = 0, quads = 0, flat_before = 0, flat_after = 0;
  std::vector<double> distances;
  for(int trial = 0; trial < 10; ++trial)
  {
    const Mesh m = trial % 2 ? upper_hemisphere(6) : planar_grid(100, 100);
    MSC msc(m, random_field(m, rng, 16, 30.));
    msc.simplify(0.01);
    msc.remove_low_valence_extrema(3);
    msc.separate_border_saddles();
    const std::vector<char> corner = SQ::border_corners(m);
    auto flat_nodes = [&]() {   // border nodes of one quad (valence 1) away from the corners
      const auto N = SQ::Quasi_dual_atlas::place_nodes(msc);
      std::size_t n = 0;
      for(std::size_t i = 0; i < N.nodes.size(); ++i) n += N.nodes[i].on_border && N.valence[i] == 1 && !corner[N.nodes[i].vertex];
      return n;
    };
    const std::size_t flat = flat_nodes();
    SQ::internal::remove_flat_border_nodes(msc, m, CGAL::parameters::default_values());
    BOOST_TEST(msc.check_invariants().empty(), msc.check_invariants());
    const SQ::Quasi_dual_atlas A(msc, 3);
    if(!A.is_valid()) { BOOST_TEST_MESSAGE("trial " << trial << ": " << A.error()); continue; }
    ++valid;
    flat_before += flat;
    flat_after += flat_nodes();
    const auto G = SQ::make_layout_geometry(m);
    SQ::Quad_soup soup = SQ::extract_quad_soup(A, SQ::compute_seamless_parameterization(A, G), G);
    SQ::relax_quad_soup(soup, A.complex(), G, 3);
    const std::size_t inverted = SQ::internal::inverted_quads(soup);
    auto distance_of = [&](const SQ::Quad_soup& s) { return SQ::compute_quad_mesh_quality_with_reference(quads_of(s), m).hausdorff_relative; };
    double distance = distance_of(soup);
    SQ::collapse_and_relax(soup, A.complex(), G, {}, distance, distance_of);   // as the pipeline does
    const std::size_t collapsed = SQ::internal::inverted_quads(soup);
    SQ::Quad_soup fitted = soup;   // the fit and the rotations, as the pipeline does
    if(SQ::fit_quad_soup_to_input(fitted, A.complex(), G) > 0 && distance_of(fitted) < distance &&
       SQ::internal::inverted_quads(fitted) <= collapsed)
    {
      soup = std::move(fitted);
      distance = distance_of(soup);
    }
    std::size_t rotations = 0;
    if(distance > 0.008) rotations = SQ::rotate_and_relax(soup, A.complex(), G, {}, distance, distance_of);
    SQ::Quad_soup untangled = soup;   // and the untangling, as the pipeline does
    if(SQ::untangle_quad_soup(untangled, A.complex(), G) > 0 && SQ::internal::inverted_quads(untangled) < collapsed &&
       distance_of(untangled) <= 1.2 * distance)
      soup = std::move(untangled);
    const Mesh q = quads_of(soup);
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST_MESSAGE("trial " << trial << ": " << Qm.quads << " quads, flat border nodes " << flat << " → " << flat_nodes()
                                << ", inverted " << inverted << " → " << collapsed << " → " << Qm.inverted_quads << ", Hausdorff " << Qm.hausdorff_relative
                                << ", " << rotations << " rotations");
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.manifold);
    BOOST_TEST(!Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 1);
    BOOST_TEST(border_gap(q, m) < 1e-9);
    BOOST_TEST(Qm.scaled_jacobian_min > 0, "trial " << trial << ": " << Qm.inverted_quads << " of " << Qm.quads << " inverted");
    // the border's edges: none over ten times the median (on the hemisphere the teeth of its
    // jagged border once took all the points next to a node: 24 times)
    std::vector<double> border_edges;
    for(auto h : q.halfedges())
      if(q.is_border(h)) border_edges.push_back(std::sqrt(CGAL::squared_distance(q.point(q.source(h)), q.point(q.target(h)))));
    std::sort(border_edges.begin(), border_edges.end());
    BOOST_TEST(border_edges.back() < 10 * border_edges[border_edges.size() / 2],
               "trial " << trial << ": " << border_edges.back() / border_edges[border_edges.size() / 2] << " times the median");
    if(trial % 2 == 0)   // every corner of the square is an output point
      for(const Point c : {Point(0, 0, 0), Point(1, 0, 0), Point(1, 1, 0), Point(0, 1, 0)})
      {
        double nearest = 1;
        for(auto v : q.vertices()) nearest = (std::min)(nearest, std::sqrt(CGAL::squared_distance(q.point(v), c)));
        BOOST_TEST(nearest < 1e-9, "trial " << trial << ": corner " << c << " at " << nearest);
      }
    before += inverted;
    after_collapses += collapsed;
    after += Qm.inverted_quads;
    quads += Qm.quads;
    distances.push_back(Qm.hausdorff_relative);
  }
  BOOST_TEST_MESSAGE("inverted " << before << " → " << after_collapses << " → " << after << " of " << quads);
  BOOST_TEST(valid >= 9u);
  BOOST_TEST(flat_before > 100u);
  BOOST_TEST(10 * flat_after <= flat_before, flat_after << " flat border nodes left of " << flat_before);
  BOOST_TEST(after <= before);
  // none inverted over the set, as issue 5 asks (1 of 12 888 before an inverted ear went, a quad
  // of the hemisphere's trial 7 with three sides and four corners along its jagged border, next
  // to an interior node; 2 before a node of one quad moved onto the only convex corner within
  // three points, 7 before the nodes out of order along the border went between their
  // neighbours, 17 before a node of one quad moved onto a square's corner next to it, 188
  // before the border nodes of one quad were removed)
  BOOST_TEST(after < after_collapses);
  BOOST_TEST(after == 0u, after << " inverted quads of " << quads << " (" << before << " before the collapses)");
  // every one within issue 5's 1 % of the diagonal (the hemisphere's trial 3 was 1.65 % without
  // the fit and the rotations, 0.62 % with them; the squares lie on their plane)
  std::sort(distances.begin(), distances.end());
  BOOST_TEST(distances.back() < 0.01, "the farthest at " << distances.back());
}

BOOST_AUTO_TEST_CASE(atlas_refusals_are_named)
{
  // a field without saddles: an error, and the stages refuse it
  const Mesh ball = unit_sphere(3);
  const MSC b(ball, sample(ball, [](const Point& p) { return p.z(); }));
  const SQ::Quasi_dual_atlas B(b, 2);
  BOOST_TEST(!B.is_valid());
  const auto G = SQ::make_layout_geometry(ball);
  BOOST_CHECK_THROW(SQ::compute_seamless_parameterization(B, G), SQ::Invalid_input);
  BOOST_CHECK_THROW(SQ::Quasi_dual_atlas(b, 0), SQ::Invalid_input);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(api)

BOOST_AUTO_TEST_CASE(default_call_on_a_sphere)
{
  // faces ≈ input vertices by default; a closed pure-quad mesh with the sphere's χ near it
  const Mesh m = unit_sphere(4);
  Mesh q;
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q);
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.manifold);
  BOOST_TEST(Qm.euler_characteristic == 2);
  BOOST_TEST(std::abs(double(Qm.quads) - double(m.number_of_vertices())) <= 0.15 * double(m.number_of_vertices()));
  BOOST_TEST(Qm.quads == R.patches * std::size_t(R.subdivision * R.subdivision));
  BOOST_TEST(R.output_faces == Qm.quads);
  BOOST_TEST(Qm.hausdorff_relative < 0.02);
  BOOST_TEST(100 * Qm.inverted_quads <= Qm.quads);   // measured 2 of 2268; the goal is none
}

BOOST_AUTO_TEST_CASE(large_targets_grow_the_subdivision)
{
  // more faces than the mesh resolves patches at d = 3 (one per eight vertices): the automatic
  // subdivision grows and the count is kept; a subdivision given is kept and the count is not
  const Mesh m = unit_sphere(3);
  const double asked = 4. * double(m.number_of_vertices());
  Mesh q;
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q, SQP::number_of_faces(asked));
  const auto Qm = SQ::compute_quad_mesh_quality(q);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.euler_characteristic == 2);
  BOOST_TEST(R.subdivision > 3);
  BOOST_TEST(Qm.quads == R.patches * std::size_t(R.subdivision * R.subdivision));
  BOOST_TEST(std::abs(double(Qm.quads) - asked) <= 0.15 * asked, Qm.quads << " quads for " << asked);
  Mesh q3;
  const SQ::Quadrangulation_report R3 = CGAL::spectral_quadrangulate(m, q3, SQP::number_of_faces(asked).subdivision(3));
  BOOST_TEST(R3.subdivision == 3);
  BOOST_TEST(double(R3.output_faces) < 0.5 * asked);
}

BOOST_AUTO_TEST_CASE(primal_complex_and_layout_lines)
{
  // the primal cells (min, saddle, max, saddle) of p × p quads, read off the quasi-dual grid of 2p:
  // closed, χ kept, p² quads a cell, irregular vertices only at extrema; the layout lines end at nodes
  const Mesh m = unit_sphere(4);
  std::map<std::array<double, 3>, std::size_t> valence_at;
  auto vertex_valences = [&](const Mesh& q) {
    valence_at.clear();
    for(auto v : q.vertices())
    {
      const auto& p = q.point(v);
      valence_at[{p.x(), p.y(), p.z()}] = CGAL::halfedges_around_target(v, q).size();
    }
  };
  for(const bool primal : {false, true})
  {
    Mesh q;
    std::vector<std::vector<K::Point_3>> lines;
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(
      m, q, SQP::number_of_faces(1500).use_quasi_dual_complex(!primal).layout_polylines(std::back_inserter(lines)));
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 2);
    BOOST_TEST(Qm.quads == 9 * R.patches);                    // d = 3: 9 quads a cell
    BOOST_TEST(std::abs(double(Qm.quads) - 1500.) <= 0.15 * 1500.);
    BOOST_TEST(100 * Qm.inverted_quads <= Qm.quads);
    BOOST_TEST(Qm.hausdorff_relative < 0.02);
    // a closed layout: every cell has 4 lines, each shared by 2 cells, of d + 1 output points
    BOOST_TEST(lines.size() == 2 * R.patches);
    vertex_valences(q);
    std::size_t irregular_ends = 0, irregular_inside = 0;
    for(const auto& l : lines)
    {
      BOOST_TEST(l.size() == 4u);
      for(std::size_t i = 0; i < l.size(); ++i)
      {
        const auto it = valence_at.find({l[i].x(), l[i].y(), l[i].z()});
        BOOST_TEST_REQUIRE((it != valence_at.end()));   // on an output vertex
        if(it->second != 4) ++(i == 0 || i + 1 == l.size() ? irregular_ends : irregular_inside);
      }
    }
    BOOST_TEST(irregular_inside == 0u);
    BOOST_TEST(irregular_ends > 0u);   // the sphere needs irregular nodes
    if(primal)   // an arc runs from a saddle, a regular vertex, to an extremum
      for(const auto& l : lines)
      {
        const std::array<double, 3> saddle{l.front().x(), l.front().y(), l.front().z()};
        BOOST_TEST(valence_at[saddle] == 4u);
      }
  }
  // the primal complex needs a closed surface: a clear refusal, the mesh kept
  Mesh dome = atlas::upper_hemisphere(3);
  const std::size_t faces = dome.number_of_faces();
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(dome, SQP::use_quasi_dual_complex(false)), SQ::Invalid_input);
  BOOST_TEST(dome.number_of_faces() == faces);
}

BOOST_AUTO_TEST_CASE(patches_on_a_torus_and_in_place)
{
  Mesh m = torus(80, 40);
  Mesh q;
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q, SQP::number_of_patches(60).subdivision(2));
  const auto Qm = SQ::compute_quad_mesh_quality(q);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.euler_characteristic == 0);
  BOOST_TEST(Qm.quads == 4 * R.patches);
  BOOST_TEST(std::abs(double(R.patches) - 60.) <= 0.15 * 60.);
  // in place: the same result replaces the mesh
  CGAL::spectral_quadrangulate(m, SQP::number_of_patches(60).subdivision(2));
  BOOST_TEST(m.number_of_faces() == q.number_of_faces());
  BOOST_TEST(m.number_of_vertices() == q.number_of_vertices());
}

// A polygon mesh as plain numbers: the points in vertex-index order, then each face's vertex
// indices from its smallest (the face's first half-edge is the data structure's choice).
template <class PolygonMesh>
std::pair<std::vector<std::array<double, 3>>, std::vector<std::vector<std::size_t>>> as_numbers(const PolygonMesh& m)
{
  std::pair<std::vector<std::array<double, 3>>, std::vector<std::vector<std::size_t>>> out;
  const auto vpm = get(CGAL::vertex_point, m);
  const auto vim = CGAL::get_initialized_vertex_index_map(m);
  out.first.resize(num_vertices(m));
  for(auto v : vertices(m))
  {
    const auto& p = get(vpm, v);
    out.first[get(vim, v)] = {double(p[0]), double(p[1]), double(p[2])};
  }
  for(auto f : faces(m))
  {
    std::vector<std::size_t> q;
    for(auto v : CGAL::vertices_around_face(halfedge(f, m), m)) q.push_back(get(vim, v));
    std::rotate(q.begin(), std::min_element(q.begin(), q.end()), q.end());
    out.second.push_back(q);
  }
  return out;
}

BOOST_AUTO_TEST_CASE(same_output_on_every_data_structure)
{
  // the same triangles as a Surface_mesh, a Polyhedron_3 with and without ids (copies that number
  // the vertices otherwise) and an OpenMesh (when found) give the same quads: same faces, same
  // points (bit for bit; OpenMesh to float precision, as CGAL's point map for it stores floats),
  // with and without a sizing map
  typedef CGAL::Polyhedron_3<K, CGAL::Polyhedron_items_with_id_3> Polyhedron;
  Mesh m = unit_sphere(3);   // made less symmetric, so that the eigenfunctions are unique
  for(auto v : m.vertices())
  {
    const Point& x = m.point(v);
    m.point(v) = Point(1.3 * x.x(), x.y() + 0.1 * x.z() * x.z(), 0.8 * x.z());
  }
  auto size_of = [](const Point& p) { return p.z() > 0 ? 0.6 : 1.0; };
  for(int sized = 0; sized < 2; ++sized)
  {
    Mesh from_mesh;
    auto ms = m.add_property_map<Vertex, double>("v:size", 1.).first;
    for(auto v : m.vertices()) ms[v] = size_of(m.point(v));
    if(sized) CGAL::spectral_quadrangulate(m, from_mesh, SQP::number_of_patches(40).sizing_map(ms));
    else CGAL::spectral_quadrangulate(m, from_mesh, SQP::number_of_patches(40));
    const auto expected = as_numbers(from_mesh);
    const auto Qm = SQ::compute_quad_mesh_quality(from_mesh);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 2);

    Polyhedron with_ids;
    CGAL::copy_face_graph(m, with_ids);
    CGAL::set_halfedgeds_items_id(with_ids);
    CGAL::Polyhedron_3<K> plain;
    CGAL::copy_face_graph(m, plain);
    Polyhedron q1;
    CGAL::Polyhedron_3<K> q2;
    if(sized)
    {
      auto size_map = [&](const auto& p) {
        return boost::make_function_property_map<typename boost::graph_traits<std::decay_t<decltype(p)>>::vertex_descriptor>(
          [size_of](auto v) { return size_of(v->point()); });
      };
      CGAL::spectral_quadrangulate(with_ids, q1, SQP::number_of_patches(40).sizing_map(size_map(with_ids)));
      CGAL::spectral_quadrangulate(plain, q2, SQP::number_of_patches(40).sizing_map(size_map(plain)));
    }
    else
    {
      CGAL::spectral_quadrangulate(with_ids, q1, SQP::number_of_patches(40));
      CGAL::spectral_quadrangulate(plain, q2, SQP::number_of_patches(40));
    }
    BOOST_TEST((as_numbers(q1) == expected));
    BOOST_TEST((as_numbers(q2) == expected));
#ifdef SQ_TEST_HAVE_OPENMESH
    Open_mesh om;
    {
      std::vector<Open_mesh::VertexHandle> handle;
      for(auto v : m.vertices()) handle.push_back(om.add_vertex(Open_mesh::Point(m.point(v).x(), m.point(v).y(), m.point(v).z())));
      for(auto f : m.faces())
      {
        std::vector<Open_mesh::VertexHandle> corners;
        for(auto v : CGAL::vertices_around_face(m.halfedge(f), m)) corners.push_back(handle[std::size_t(v)]);
        om.add_face(corners);
      }
    }
    Open_mesh q3;
    if(sized)
    {
      auto om_size = boost::make_function_property_map<boost::graph_traits<Open_mesh>::vertex_descriptor>(
        [&](boost::graph_traits<Open_mesh>::vertex_descriptor v) {
          return om.point(v)[2] > 0 ? 0.6 : 1.0;
        });
      CGAL::spectral_quadrangulate(om, q3, SQP::number_of_patches(40).sizing_map(om_size));
    }
    else CGAL::spectral_quadrangulate(om, q3, SQP::number_of_patches(40));
    const auto got = as_numbers(q3);
    BOOST_TEST((got.second == expected.second));
    BOOST_TEST_REQUIRE(got.first.size() == expected.first.size());
    double worst = 0;
    for(std::size_t i = 0; i < got.first.size(); ++i)
      for(int k = 0; k < 3; ++k) worst = (std::max)(worst, std::abs(got.first[i][k] - expected.first[i][k]));
    BOOST_TEST(worst < 1e-6);
#endif
  }
}

BOOST_AUTO_TEST_CASE(per_element_maps_on_several_components)
{
  // two spheres in one mesh, each with a sizing map of 0.5 on its upper half, a direction map,
  // feature edges and a node: the maps follow each component (the same quads as each sphere
  // alone, side by side)
  Mesh both = unit_sphere(3, true);   // from an octahedron: the equator is made of edges
  Mesh second = unit_sphere(3, true);
  for(auto v : second.vertices()) second.point(v) = second.point(v) + K::Vector_3(5, 0, 0);
  CGAL::copy_face_graph(second, both);
  auto sizing = both.add_property_map<Vertex, double>("v:size", 1.).first;
  auto direction = both.add_property_map<Vertex, K::Vector_3>("v:dir", K::Vector_3(0, 0, 1)).first;
  auto feature = both.add_property_map<Mesh::Edge_index, bool>("e:feature", false).first;
  for(auto v : both.vertices()) sizing[v] = both.point(v).z() > 0 ? 0.5 : 1.;
  // the equator's edges are features on both spheres
  for(auto e : both.edges())
    feature[e] = std::abs(both.point(both.source(both.halfedge(e))).z()) < 1e-9 &&
                 std::abs(both.point(both.target(both.halfedge(e))).z()) < 1e-9;
  std::vector<Vertex> nodes;
  for(auto v : both.vertices())
    if(std::abs(both.point(v).z() - 1) < 1e-9) nodes.push_back(v);   // both north poles
  BOOST_TEST_REQUIRE(nodes.size() == 2u);
  std::size_t equator = 0;
  for(auto e : both.edges()) equator += feature[e];
  BOOST_TEST_REQUIRE(equator > 0u);

  Mesh q;
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(
    both, q, SQP::sizing_map(sizing).direction_map(direction).edge_is_constrained_map(feature).node_vertices(nodes).number_of_patches(80));
  BOOST_TEST(R.components == 2u);
  BOOST_TEST(R.constrained);
  BOOST_TEST(R.feature_edges == equator);
  const auto Qm = SQ::compute_quad_mesh_quality(q);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.euler_characteristic == 4);

  // the first sphere alone, with its half of every map, gives the first half of the output
  // (the components are numbered from their own points)
  Mesh one = unit_sphere(3, true);
  auto s1 = one.add_property_map<Vertex, double>("v:size", 1.).first;
  auto d1 = one.add_property_map<Vertex, K::Vector_3>("v:dir", K::Vector_3(0, 0, 1)).first;
  auto f1 = one.add_property_map<Mesh::Edge_index, bool>("e:feature", false).first;
  for(auto v : one.vertices()) s1[v] = one.point(v).z() > 0 ? 0.5 : 1.;
  for(auto e : one.edges())
    f1[e] = std::abs(one.point(one.source(one.halfedge(e))).z()) < 1e-9 && std::abs(one.point(one.target(one.halfedge(e))).z()) < 1e-9;
  const std::vector<Vertex> n1 = {nodes[0]};
  Mesh q1;
  CGAL::spectral_quadrangulate(one, q1, SQP::sizing_map(s1).direction_map(d1).edge_is_constrained_map(f1).node_vertices(n1).number_of_patches(40));
  const auto a = as_numbers(q), b = as_numbers(q1);
  // (the two spheres' areas differ in the last bits, so the size shared by area is 40 to 1e-15)
  BOOST_TEST_REQUIRE(a.first.size() > b.first.size());
  BOOST_TEST((std::vector<std::vector<std::size_t>>(a.second.begin(), a.second.begin() + b.second.size()) == b.second));
  double worst = 0;
  for(std::size_t i = 0; i < b.first.size(); ++i)
    for(int k = 0; k < 3; ++k) worst = (std::max)(worst, std::abs(a.first[i][k] - b.first[i][k]));
  BOOST_TEST(worst < 1e-8);
}

BOOST_AUTO_TEST_CASE(controls_in_the_pipeline)
{
  // orientation along the automatic field, alignment to detected sharp edges, node vertices:
  // the constrained eigenproblem runs and the output is still a closed quad mesh of the same χ
  const Mesh knot = read(CGAL::data_file_path("meshes/knot1.off"));
  Mesh fandisk = read(CGAL::data_file_path("meshes/fandisk.off"));
  struct Case { const Mesh* m; bool features; };
  for(const Case& c : {Case{&knot, false}, Case{&fandisk, true}})
  {
    Mesh q;
    const SQ::Quadrangulation_report R =
      c.features ? CGAL::spectral_quadrangulate(*c.m, q, SQP::orientation_weight(0.5).feature_angle(60.))
                 : CGAL::spectral_quadrangulate(*c.m, q, SQP::orientation_weight(0.5));
    BOOST_TEST(R.constrained);
    BOOST_TEST(R.iterations >= 1u);
    BOOST_TEST(R.iterations <= 100u);
    if(c.features) BOOST_TEST(R.feature_edges > 100u);
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, *c.m);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == R.input_euler);
    BOOST_TEST(std::abs(double(R.patches) - R.target_patches) <= 0.15 * R.target_patches);
    BOOST_TEST(50 * Qm.inverted_quads <= Qm.quads);
    BOOST_TEST_MESSAGE((c.features ? "fandisk" : "knot1") << ": " << R.iterations << " iterations, layout used "
                       << R.constrained_layout << ", " << Qm.irregular_interior << " irregular, Hausdorff "
                       << Qm.hausdorff_relative << ", inverted " << Qm.inverted_quads);
  }
  // a user direction field turns orientation on by itself; nodes are accepted
  Mesh ball = unit_sphere(3);
  auto d = ball.add_property_map<Vertex, K::Vector_3>("v:d", K::Vector_3(0, 0, 1)).first;
  Mesh q;
  const std::vector<Vertex> nodes = {*ball.vertices().begin()};
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(ball, q, SQP::direction_map(d).node_vertices(nodes).number_of_patches(24));
  BOOST_TEST(R.constrained);
  BOOST_TEST(SQ::compute_quad_mesh_quality(q).closed);
  // e_z seen in the tangent planes has its singularities at the poles: the paper's Hessian term
  // and one size by default, the stripes and the field's sizing when asked for
  BOOST_TEST(!R.stripe_orientation);
  BOOST_TEST(!R.direction_sizing);
  Mesh forced;
  const SQ::Quadrangulation_report F = CGAL::spectral_quadrangulate(
    ball, forced, SQP::direction_map(d).number_of_patches(24).use_stripe_orientation(true).use_direction_sizing(true));
  BOOST_TEST(F.stripe_orientation);
  BOOST_TEST(F.direction_sizing);
  BOOST_TEST(SQ::compute_quad_mesh_quality(forced).closed);
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(ball, q, SQP::use_direction_sizing(true)), SQ::Invalid_input);
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(ball, q, SQP::orientation_weight(-1.)), SQ::Invalid_input);
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(ball, q, SQP::feature_angle(400.)), SQ::Invalid_input);
}

// The field at `degrees` from the parallels of a torus of revolution about z (radius R), and the
// mean angle (modulo 90°, in degrees) between the edges of `q` and it, at the edges' midpoints.
Mesh::Property_map<Vertex, K::Vector_3> turned_field(Mesh& m, double R, double degrees, const std::string& name)
{
  auto field = m.add_property_map<Vertex, K::Vector_3>(name, CGAL::NULL_VECTOR).first;
  const double a = degrees * CGAL_PI / 180.;
  for(Vertex v : m.vertices())
  {
    const K::Point_3& p = m.point(v);
    const double u = std::atan2(p.y(), p.x()), w = std::atan2(p.z(), std::hypot(p.x(), p.y()) - R);
    const K::Vector_3 along_u(-std::sin(u), std::cos(u), 0), along_v(-std::sin(w) * std::cos(u), -std::sin(w) * std::sin(u), std::cos(w));
    field[v] = std::cos(a) * along_u + std::sin(a) * along_v;
  }
  return field;
}
double deviation_from_turned_field(const Mesh& q, double R, double degrees)
{
  double sum = 0;
  for(auto e : q.edges())
  {
    const K::Point_3 a = q.point(q.source(q.halfedge(e))), b = q.point(q.target(q.halfedge(e))), p = CGAL::midpoint(a, b);
    const double u = std::atan2(p.y(), p.x()), w = std::atan2(p.z(), std::hypot(p.x(), p.y()) - R);
    const K::Vector_3 along_u(-std::sin(u), std::cos(u), 0), along_v(-std::sin(w) * std::cos(u), -std::sin(w) * std::sin(u), std::cos(w));
    const double t = std::atan2((b - a) * along_v, (b - a) * along_u) - degrees * CGAL_PI / 180.;
    const double r = std::fmod(std::fmod(t, 0.5 * CGAL_PI) + 0.5 * CGAL_PI, 0.5 * CGAL_PI);
    sum += (std::min)(r, 0.5 * CGAL_PI - r);
  }
  return sum / double(q.number_of_edges()) * 180. / CGAL_PI;
}

BOOST_AUTO_TEST_CASE(the_complex_that_follows_the_field)
{
  // a thin torus of revolution (radii 1 and 1/4, like torus.off), the field along the parallels
  // and at 45°: within 10° (stripe fields and the field's sizing); the reported deviation is the
  // one measured here. The control: with the paper's Hessian term and one size, the quasi-dual
  // frame at 45° is the parallels', where a function of the meridian angle alone has no mixed
  // derivative, and the constrained field degenerates into rings
  Mesh m = torus(128, 32, 1., 0.25);
  for(double degrees : {0., 45.})
  {
    const auto field = turned_field(m, 1., degrees, "v:field" + std::to_string(int(degrees)));
    Mesh q;
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q, SQP::direction_map(field));
    const double deviation = deviation_from_turned_field(q, 1., degrees);
    BOOST_TEST_MESSAGE(degrees << "°: " << deviation << "° mean deviation, primal " << R.primal_complex);
    BOOST_TEST(deviation < 10., degrees << "°: " << deviation << "°");
    BOOST_TEST(std::abs(R.field_deviation - deviation) < 1., R.field_deviation << "° reported, " << deviation << "° measured");
    BOOST_TEST(R.stripe_orientation);
    BOOST_TEST(R.direction_sizing);
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 0);
    BOOST_TEST(Qm.inverted_quads == 0u);
    BOOST_TEST(Qm.hausdorff_relative < 0.01);
    if(degrees == 45.)
    {
      Mesh qd;
      const SQ::Quadrangulation_report D = CGAL::spectral_quadrangulate(
        m, qd, SQP::direction_map(field).use_quasi_dual_complex(true).use_stripe_orientation(false).use_direction_sizing(false));
      BOOST_TEST(!D.primal_complex);
      BOOST_TEST(!D.stripe_orientation);
      BOOST_TEST(!D.direction_sizing);
      BOOST_TEST(deviation_from_turned_field(qd, 1., degrees) > 20.);
    }
  }
}

BOOST_AUTO_TEST_CASE(per_chain_subdivision_in_the_pipeline)
{
  // the per-chain counts asked through the pipeline (cow: its legs' chains are long): a valid
  // closed quad mesh of the same χ and about the same size, but another grid than the d × d one;
  // with the primal complex the parameter is ignored (its cells are read off the uniform grid)
  const Mesh cow = read(CGAL::data_file_path("meshes/cow.off"));
  Mesh uniform, counted;
  CGAL::spectral_quadrangulate(cow, uniform);
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(cow, counted, SQP::per_chain_subdivision(true));
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(counted, cow);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.euler_characteristic == 2);
  BOOST_TEST(200 * Qm.inverted_quads <= Qm.quads);
  BOOST_TEST(Qm.hausdorff_relative < 0.03);
  BOOST_TEST(std::abs(double(Qm.quads) - double(uniform.number_of_faces())) <= 0.15 * double(uniform.number_of_faces()));
  BOOST_TEST(R.output_faces == Qm.quads);
  BOOST_TEST((as_numbers(counted) != as_numbers(uniform)));
  const Mesh knot = read(CGAL::data_file_path("meshes/knot1.off"));
  Mesh primal, primal_counted;
  CGAL::spectral_quadrangulate(knot, primal, SQP::use_quasi_dual_complex(false).number_of_faces(2000));
  CGAL::spectral_quadrangulate(knot, primal_counted, SQP::use_quasi_dual_complex(false).number_of_faces(2000).per_chain_subdivision(true));
  BOOST_TEST((as_numbers(primal) == as_numbers(primal_counted)));
}

BOOST_AUTO_TEST_CASE(cgal_meshes_end_to_end)
{
  // the default call on CGAL's meshes: pure quads, manifold, closed iff the input is, χ kept, the
  // face count within 15 % of the input's vertices. On knot1, no inverted quad and the output
  // within 4 % of the diagonal (its layouts with nodes of valence 9 were 5 % off: those lose now);
  // on elephant within 5 %
  for(const char* name : {"elephant", "fandisk", "cow", "knot1", "mech-holes-shark"})
  {
    const Mesh m = read(CGAL::data_file_path(std::string("meshes/") + name + ".off"));
    Mesh q;
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q);
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST_MESSAGE(name << ": " << Qm.quads << " quads, " << Qm.inverted_quads << " inverted, Hausdorff "
                            << Qm.hausdorff_relative << ", d = " << R.subdivision);
    bool closed = true;
    for(auto h : m.halfedges()) closed = closed && !m.is_border(h);
    BOOST_TEST(Qm.faces == Qm.quads, name);
    BOOST_TEST(Qm.manifold, name);
    BOOST_TEST(Qm.closed == closed, name);
    BOOST_TEST(Qm.euler_characteristic == long(m.number_of_vertices()) - long(m.number_of_edges()) + long(m.number_of_faces()), name);
    BOOST_TEST(std::abs(double(Qm.quads) - double(m.number_of_vertices())) <= 0.15 * double(m.number_of_vertices()), name);
    // cow: no candidate keeps the legs (the extrema along a thin tube meet two saddles each and
    // were removed); kept near the cut-off parts, from the removal and from the persistence
    // order, the hooves and the tail are within 4 % of the diagonal (13.8 % when the legs were
    // cut, 8.9 % with the tail cut)
    if(std::string(name) == "cow")
    {
      BOOST_TEST(R.thin_part_extrema > 0u);
      // (and since the fit moves a corner together with its quads' points, the cap of small quads
      // over a hoof no longer folds: 1.60 % and one inverted quad before)
      BOOST_TEST(Qm.inverted_quads == 0u, Qm.inverted_quads);   // 6 before the collapses
      BOOST_TEST(R.vertex_distance < 0.02);
      // (2.7 % before the fit to the input; 1.17 % before the splits of the long edges from the
      // muzzle's node of valence 8, which the pipeline's midpoint samples did not see)
      BOOST_TEST(Qm.hausdorff_relative < 0.01);
      BOOST_TEST(R.split_edges > 0u);
    }
    // knot1: its nodes of valence six and more left long edges cutting under the tube (2.9 %)
    // until the relaxation repaired stretched quads too
    // (and within issue 6's 1 % since the fit to the input: 1.25 % before it)
    if(std::string(name) == "knot1")
    {
      BOOST_TEST(Qm.inverted_quads == 0u);
      BOOST_TEST(Qm.hausdorff_relative < 0.01);
      BOOST_TEST(R.fitted_points > 0u);
    }
    // fandisk: its sharp edges and corners, cut off by quads across them, drawn back by the fit
    // (1.76 % before it)
    if(std::string(name) == "fandisk")
    {
      BOOST_TEST(Qm.inverted_quads == 0u);
      BOOST_TEST(Qm.hausdorff_relative < 0.01);
    }
    // mech-holes-shark's first layout leaves one quad in a hundred inverted (its parameterization
    // folds at a node of valence 7 on a hole's rim), 1.44 % off: the next candidates are tried for
    // that too, and one with fewer inverted quads and no farther is kept (the rest of them lie
    // between the teeth of the holes' sawtooth rims)
    // (and then the collapses of inverted quads: 3 left, 41 of 5 247 before them; none since an
    // inverted ear goes and, last, collapses that fold a quad at first are relaxed open)
    if(std::string(name) == "mech-holes-shark")
    {
      BOOST_TEST(R.alternatives_tried >= 1u);
      BOOST_TEST(R.collapsed_quads > 0u);
      BOOST_TEST(Qm.inverted_quads == 0u, Qm.inverted_quads << " of " << Qm.quads);
      BOOST_TEST(Qm.hausdorff_relative < 0.01);   // 1.07 % before the fit moved border points too
    }
    // elephant's first choice squeezes the trunk tip into a patch corner (10.6 % off): the next
    // candidates are taken through the chain and the nearest kept; the long edges from its nodes
    // of valence 8 that cut under the mouth are turned (1.68 % before the rotations)
    if(std::string(name) == "elephant")
    {
      BOOST_TEST(R.alternatives_tried >= 1u);
      BOOST_TEST(Qm.inverted_quads == 0u);
      BOOST_TEST(R.rotated_edges > 0u);
      BOOST_TEST(Qm.hausdorff_relative < 0.01);
      BOOST_TEST(R.vertex_distance < 0.01);
    }
  }
}

BOOST_AUTO_TEST_CASE(fandisk_features_become_grid_lines)
{
  // fandisk with its sharp edges (60°): the parameterization puts grid lines on them, so most of
  // their length lies on output edges (without the grid lines, 47 %); no quad inverted
  Mesh m = read(CGAL::data_file_path("meshes/fandisk.off"));
  Mesh q;
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q, SQP::feature_angle(60.));
  const auto Qm = SQ::compute_quad_mesh_quality(q);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.inverted_quads == 0u);
  BOOST_TEST(R.feature_vertices_on_grid_lines > 0u);
  typedef std::vector<K::Segment_3>::const_iterator Iterator;
  typedef CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_segment_primitive<K, Iterator>>> Tree;
  std::vector<K::Segment_3> edges;
  for(auto e : q.edges()) edges.emplace_back(q.point(q.source(q.halfedge(e))), q.point(q.target(q.halfedge(e))));
  Tree tree(edges.begin(), edges.end());
  tree.accelerate_distance_queries();
  auto sharp = m.add_property_map<Mesh::Edge_index, bool>("e:sharp", false).first;
  CGAL::Polygon_mesh_processing::detect_sharp_edges(m, 60., sharp);
  const CGAL::Bbox_3 box = CGAL::Polygon_mesh_processing::bbox(m);
  const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                                    CGAL::square(box.zmax() - box.zmin()));
  // the sharp-edge length within 0.5 % of the diagonal of an output edge, sampled 8 times an edge
  double length = 0, covered = 0;
  for(auto e : m.edges())
  {
    if(!sharp[e]) continue;
    const Point a = m.point(m.source(m.halfedge(e))), b = m.point(m.target(m.halfedge(e)));
    const double l = std::sqrt(CGAL::squared_distance(a, b));
    length += l;
    for(int k = 0; k < 8; ++k)
    {
      const Point p = a + ((k + 0.5) / 8) * (b - a);
      if(std::sqrt(tree.squared_distance(p)) <= 0.005 * diagonal) covered += l / 8;
    }
  }
  BOOST_TEST_MESSAGE("fandisk: " << covered / length << " of the sharp-edge length covered, " << R.feature_vertices_on_grid_lines
                                 << " feature vertices on grid lines");
  BOOST_TEST_REQUIRE(length > 0);
  BOOST_TEST(covered / length > 0.7);
}

BOOST_AUTO_TEST_CASE(same_output_whatever_the_thread_count)
{
  // the candidates are scored in parallel with TBB and chosen in band order, and the next
  // candidates' layouts go through the chain two at a time and are read in band order:
  // bit-identical output (elephant tries the next candidates and a thin-part pass)
  const Mesh m = read(CGAL::data_file_path("meshes/elephant.off"));
  std::size_t tried = 0;
  auto run = [&] {
    Mesh q;
    tried = CGAL::spectral_quadrangulate(m, q).alternatives_tried;
    return q;
  };
  const Mesh a = run();
  BOOST_TEST(tried > 1u);
#ifdef CGAL_LINKED_WITH_TBB
  Mesh b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = run();
  }
#else
  const Mesh b = run();
#endif
  BOOST_TEST_REQUIRE(a.number_of_vertices() == b.number_of_vertices());
  BOOST_TEST_REQUIRE(a.number_of_faces() == b.number_of_faces());
  std::size_t different = 0;
  for(auto v : a.vertices()) different += !(a.point(v) == b.point(v));
  BOOST_TEST(different == 0u);
}

BOOST_AUTO_TEST_CASE(components_without_a_layout_at_first)
{
  // CGAL meshes on which every candidate's atlas was refused (Quadrangulation_failure): cross and
  // u (40 and 86 vertices: no saddle left once extrema of valence < 3 are gone), bones (one part
  // of 146 faces, the same), elephant-with-holes (106 holes of six edges) and boeing (border
  // saddles of small loops sharing their maxima). Now the band goes to twice the value, the
  // component is refined at its edge midpoints, and the separation of border saddles splits
  // maxima: each gives a pure-quad, manifold mesh with the input's Euler characteristic, closed
  // iff the input is. (Their quads are poor at the holes: elephant-with-holes 147 of 2400
  // inverted, boeing 178 of 10109; asserted: under one in ten.)
  std::size_t refined = 0;
  for(const char* name : {"cross", "u", "bones", "elephant-with-holes", "boeing"})
  {
    const Mesh m = read(CGAL::data_file_path(std::string("meshes/") + name + ".off"));
    Mesh q;
    SQ::Quadrangulation_report R;
    BOOST_REQUIRE_NO_THROW(R = CGAL::spectral_quadrangulate(m, q));
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST_MESSAGE(name << ": " << Qm.quads << " quads, " << Qm.inverted_quads << " inverted, Hausdorff "
                            << Qm.hausdorff_relative << ", refinements " << R.refinements);
    BOOST_TEST(Qm.faces > 0u, name);
    BOOST_TEST(Qm.faces == Qm.quads, name);
    BOOST_TEST(Qm.manifold, name);
    BOOST_TEST(Qm.closed == CGAL::is_closed(m), name);
    BOOST_TEST(Qm.euler_characteristic == long(m.number_of_vertices()) - long(m.number_of_edges()) + long(m.number_of_faces()), name);
    BOOST_TEST(Qm.inverted_quads * 10 < Qm.quads, name << ": " << Qm.inverted_quads << " inverted");
    refined += R.refinements;
  }
  BOOST_TEST(refined > 0u);   // u needs its refinement
}

BOOST_AUTO_TEST_CASE(several_components_one_by_one)
{
  // a sphere and a torus of very different sizes in one mesh: each quadrangulated alone, χ kept
  // per component (2 + 0), faces ≈ vertices overall, the size asked shared by area
  Mesh both = unit_sphere(4);
  Mesh ring = torus(120, 48, 3., 1.);
  for(auto v : ring.vertices()) ring.point(v) = ring.point(v) + K::Vector_3(10, 0, 0);
  CGAL::copy_face_graph(ring, both);
  Mesh q;
  const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(both, q);
  BOOST_TEST(R.components == 2u);
  BOOST_TEST_MESSAGE("patches " << R.patches << " of " << R.target_patches << ", d " << R.subdivision);
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, both);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.euler_characteristic == 2);
  std::vector<std::size_t> component(q.number_of_faces());
  const std::size_t parts = CGAL::Polygon_mesh_processing::connected_components(
    q, CGAL::make_property_map(component));
  BOOST_TEST(parts == 2u);
  BOOST_TEST(std::abs(double(Qm.quads) - double(both.number_of_vertices())) <= 0.15 * double(both.number_of_vertices()),
             Qm.quads << " quads for " << both.number_of_vertices() << " vertices");
  Mesh q2;
  const SQ::Quadrangulation_report R2 = CGAL::spectral_quadrangulate(both, q2, SQP::number_of_faces(3000));
  BOOST_TEST(std::abs(double(q2.number_of_faces()) - 3000.) <= 0.15 * 3000., q2.number_of_faces() << " faces for 3000");
  BOOST_TEST(R2.components == 2u);
  // in place: the same
  CGAL::spectral_quadrangulate(both);
  BOOST_TEST(both.number_of_faces() == q.number_of_faces());
}

BOOST_AUTO_TEST_CASE(tiny_components_are_refined_first)
{
  // a component with too few vertices for a layout (an icosahedron, an octahedron: no candidate
  // had a valid atlas) is cut into four until it has 40: the same surface, quadrangulated
  for(const bool octahedron : {false, true})
  {
    const Mesh little = unit_sphere(0, octahedron);
    Mesh alone;
    const SQ::Quadrangulation_report R1 = CGAL::spectral_quadrangulate(little, alone);
    const auto Q1 = SQ::compute_quad_mesh_quality(alone);
    BOOST_TEST(Q1.faces == Q1.quads);
    BOOST_TEST(Q1.closed);
    BOOST_TEST(Q1.euler_characteristic == 2);
    BOOST_TEST(R1.input_vertices == little.number_of_vertices());   // the caller's mesh, not the refinement
    // beside a large sphere
    Mesh both = unit_sphere(4), q;
    Mesh moved = little;
    for(auto v : moved.vertices()) moved.point(v) = moved.point(v) + K::Vector_3(3, 0, 0);
    CGAL::copy_face_graph(moved, both);
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(both, q);
    BOOST_TEST(R.components == 2u);
    const auto Qm = SQ::compute_quad_mesh_quality(q);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 4);
    // the small one's quads lie on its faces: between the inscribed and the circumscribed sphere
    const double inner = octahedron ? 1. / std::sqrt(3.) : 0.79;
    std::size_t near = 0;
    for(auto v : q.vertices())
    {
      const K::Vector_3 d = q.point(v) - Point(3, 0, 0);
      if(d.squared_length() > 2.25) continue;   // the large sphere is 2 away
      ++near;
      BOOST_TEST(std::sqrt(d.squared_length()) >= inner - 1e-9);
      BOOST_TEST(std::sqrt(d.squared_length()) <= 1. + 1e-9);
    }
    BOOST_TEST(near >= 8u);
  }
}

BOOST_AUTO_TEST_CASE(sizing_map_on_half_a_sphere)
{
  // h = ½ on the upper half of a 10k-vertex sphere, the default call: quads of about half the
  // edge length there (4× the density), closed, χ = 2, near the input
  Mesh m = unit_sphere(5);
  auto h = m.add_property_map<Vertex, double>("v:size", 1.).first;
  for(auto v : m.vertices()) h[v] = m.point(v).z() > 0 ? 0.5 : 1.;
  Mesh q;
  CGAL::spectral_quadrangulate(m, q, SQP::sizing_map(h));
  double length[2] = {0, 0};
  std::size_t count[2] = {0, 0};
  for(auto e : q.edges())
  {
    const Point& a = q.point(q.source(q.halfedge(e)));
    const Point& b = q.point(q.target(q.halfedge(e)));
    const int upper = a.z() + b.z() > 0;
    length[upper] += std::sqrt(CGAL::squared_distance(a, b));
    ++count[upper];
  }
  const double ratio = (length[1] / double(count[1])) / (length[0] / double(count[0]));
  const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
  BOOST_TEST_MESSAGE("sizing ½ on half a sphere: " << Qm.quads << " quads, edge length ratio " << ratio << ", Hausdorff "
                     << Qm.hausdorff_relative << ", " << Qm.inverted_quads << " inverted");
  BOOST_TEST(ratio >= 0.4);
  BOOST_TEST(ratio <= 0.65);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed);
  BOOST_TEST(Qm.euler_characteristic == 2);
  BOOST_TEST(Qm.hausdorff_relative < 0.03);
}

BOOST_AUTO_TEST_CASE(meshes_with_border)
{
  // a hemisphere and a square: pure quads, manifold, open, χ kept, the output's border on the
  // input's, close to the input
  for(int which = 0; which < 2; ++which)
  {
    const Mesh m = which == 0 ? atlas::upper_hemisphere(4) : planar_grid(40, 40);
    Mesh q;
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q);
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST_MESSAGE((which ? "square: " : "hemisphere: ") << Qm.quads << " quads, " << R.irregular_nodes << " irregular, "
                       << Qm.inverted_quads << " inverted, Hausdorff " << Qm.hausdorff_relative);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.manifold);
    BOOST_TEST(!Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 1);
    BOOST_TEST(atlas::border_gap(q, m) < 1e-9);
    BOOST_TEST(Qm.hausdorff_relative < 0.03);
    BOOST_TEST(std::abs(double(Qm.quads) - double(m.number_of_vertices())) <= 0.15 * double(m.number_of_vertices()));
    std::size_t zero_edges = 0;   // no two neighbours at one place (the border points are spread)
    for(auto e : q.edges()) zero_edges += q.point(q.source(q.halfedge(e))) == q.point(q.target(q.halfedge(e)));
    BOOST_TEST(zero_edges == 0u);
  }
}

BOOST_AUTO_TEST_CASE(shared_data)
{
  // the default call on meshes with and without border from ../shared/data: pure quads, a
  // manifold closed iff the input is, χ kept, about as many faces as input vertices, the border
  // on the input's border, and within issue 6's 1 % of the diagonal
  const char* dir = std::getenv("SQ_SHARED_DATA_DIR");
  BOOST_TEST_REQUIRE(dir != nullptr);
  for(const char* name : {"face.off", "flatmesh.off", "dome.off", "torus.off", "rocker-arm.off"})
  {
    const Mesh m = read(std::string(dir) + "/" + name);
    const long chi = long(m.number_of_vertices()) - long(m.number_of_edges()) + long(m.number_of_faces());
    Mesh q;
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(m, q);
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, m);
    BOOST_TEST_MESSAGE(name << ": " << Qm.quads << " quads for " << m.number_of_vertices() << " vertices, " << R.irregular_nodes
                            << " irregular nodes, " << Qm.inverted_quads << " inverted, Hausdorff " << Qm.hausdorff_relative);
    BOOST_TEST(Qm.faces == Qm.quads, name);
    BOOST_TEST(Qm.manifold, name);
    BOOST_TEST(Qm.closed == CGAL::is_closed(m), name);
    BOOST_TEST(Qm.euler_characteristic == chi, name);
    BOOST_TEST(std::abs(double(Qm.quads) - double(m.number_of_vertices())) <= 0.15 * double(m.number_of_vertices()), name);
    // since the fit to the input (rocker-arm was 1.29 % before it) and, for flatmesh, the
    // untangling (1.14 %: a quad folded over one of its small holes)
    BOOST_TEST(Qm.hausdorff_relative < 0.01, name);
    // no inverted quad (issue 6): flatmesh had 5 of 1931 and dome 9 of 5052 before the border
    // nodes of one quad were removed, rocker-arm and flatmesh one each before the untangling,
    // face.off 3 of 24475 (slivers at a border node) before the nodes out of order along the
    // border went between their neighbours
    BOOST_TEST(Qm.inverted_quads == 0u, name << ": " << Qm.inverted_quads << " inverted");
    if(std::string(name) == "flatmesh.off" || std::string(name) == "rocker-arm.off") BOOST_TEST(R.untangled_points > 0u, name);
    if(!CGAL::is_closed(m)) BOOST_TEST(atlas::border_gap(q, m) < 1e-9, name);
  }
  // issue 6's rotated fields on torus.off (paper Figure 5b, c: 20° and 45° from the parallels):
  // within 10°, through the stripe fields and the field's sizing (17° at 20° with the paper's
  // Hessian term and one size); the quads are then larger on the outside, like ρ
  Mesh torus_off = read(std::string(dir) + "/torus.off");
  double rho = 0;
  for(auto v : torus_off.vertices()) rho += std::hypot(torus_off.point(v).x(), torus_off.point(v).y());
  rho /= double(torus_off.number_of_vertices());
  for(double turn : {20., 45.})
  {
    const auto field = turned_field(torus_off, rho, turn, "v:field" + std::to_string(int(turn)));
    Mesh q;
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(torus_off, q, SQP::direction_map(field));
    const double deviation = deviation_from_turned_field(q, rho, turn);
    BOOST_TEST_MESSAGE("torus.off, field at " << turn << "°: " << deviation << "° mean deviation, primal " << R.primal_complex);
    BOOST_TEST(deviation < 10., turn << "°: " << deviation);
    BOOST_TEST(R.stripe_orientation);
    BOOST_TEST(R.direction_sizing);
    BOOST_TEST(R.direction_sizing_range > 1.5);   // (R + r)/(R − r) = 1.69
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, torus_off);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 0);
    BOOST_TEST(Qm.inverted_quads == 0u);
    BOOST_TEST(Qm.hausdorff_relative < 0.01, turn << "°: " << Qm.hausdorff_relative);
    BOOST_TEST(std::abs(double(Qm.quads) - double(torus_off.number_of_vertices())) <= 0.15 * double(torus_off.number_of_vertices()));
  }
}

// Records the stages a run visits; asks to stop once `stop_after` has finished.
struct Stage_recorder
{
  std::vector<std::pair<SQ::Quadrangulation_stage, bool>> events;   // (stage, started)
  int stop_after = -1;
  void stage_started(SQ::Quadrangulation_stage s) { events.push_back({s, true}); }
  void stage_finished(SQ::Quadrangulation_stage s, double seconds)
  {
    events.push_back({s, false});
    BOOST_TEST(seconds >= 0.);
  }
  bool should_stop() { return stop_after >= 0 && !events.empty() && !events.back().second && int(events.back().first) == stop_after; }
};

BOOST_AUTO_TEST_CASE(visitor_sees_every_stage_and_can_cancel)
{
  const Mesh m = unit_sphere(3);
  for(double w1 : {0., 0.5})
  {
    Stage_recorder rec;
    Mesh q;
    CGAL::spectral_quadrangulate(m, q, SQP::orientation_weight(w1).visitor(std::ref(rec)));
    // every stage started then finished, in the stages' order, each once
    BOOST_TEST_REQUIRE(rec.events.size() % 2 == 0u);
    for(std::size_t i = 0; i < rec.events.size(); i += 2)
    {
      BOOST_TEST(rec.events[i].second);
      BOOST_TEST(!rec.events[i + 1].second);
      BOOST_TEST(int(rec.events[i].first) == int(rec.events[i + 1].first));
      if(i > 0) BOOST_TEST(int(rec.events[i].first) > int(rec.events[i - 1].first));
    }
    std::set<int> seen;
    for(const auto& e : rec.events) seen.insert(int(e.first));
    const std::set<int> always{int(SQ::Quadrangulation_stage::operators), int(SQ::Quadrangulation_stage::eigenfunction_selection),
                               int(SQ::Quadrangulation_stage::parameterization), int(SQ::Quadrangulation_stage::extraction)};
    for(int s : always) BOOST_TEST(seen.count(s) == 1u);
    BOOST_TEST(seen.count(int(SQ::Quadrangulation_stage::direction_field)) == (w1 > 0 ? 1u : 0u));
    BOOST_TEST(seen.count(int(SQ::Quadrangulation_stage::constrained_eigenproblem)) == (w1 > 0 ? 1u : 0u));
  }
  // cancelled after each stage in turn: the exception, nothing written, the input unchanged
  for(SQ::Quadrangulation_stage s : {SQ::Quadrangulation_stage::operators, SQ::Quadrangulation_stage::eigenfunction_selection,
                                     SQ::Quadrangulation_stage::parameterization})
  {
    Stage_recorder rec;
    rec.stop_after = int(s);
    Mesh q;
    BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(m, q, SQP::visitor(std::ref(rec))), SQ::Quadrangulation_cancelled);
    BOOST_TEST(q.number_of_faces() == 0u);
    BOOST_TEST(int(rec.events.back().first) == int(s));
    Mesh in_place = m;
    rec.events.clear();
    BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(in_place, SQP::visitor(std::ref(rec))), SQ::Quadrangulation_cancelled);
    BOOST_TEST(in_place.number_of_faces() == m.number_of_faces());
    BOOST_TEST(in_place.point(*in_place.vertices().begin()) == m.point(*m.vertices().begin()));
  }
}

// The documented outcomes of a call: a valid pure-quad result, or Invalid_input /
// Quadrangulation_failure with nothing written and the input unchanged.
void documented_outcome(Mesh m, const std::string& what, bool must_refuse)
{
  const Mesh before = m;
  Mesh q;
  bool refused = false;
  try
  {
    CGAL::spectral_quadrangulate(m, q);
    const auto Qm = SQ::compute_quad_mesh_quality(q);
    BOOST_TEST(Qm.faces == Qm.quads, what);
    BOOST_TEST(Qm.faces > 0u, what);
  }
  catch(const SQ::Invalid_input& e) { refused = true; BOOST_TEST_MESSAGE(what << ": Invalid_input: " << e.what()); }
  catch(const SQ::Quadrangulation_failure& e) { refused = true; BOOST_TEST_MESSAGE(what << ": Quadrangulation_failure: " << e.what()); }
  if(must_refuse) BOOST_TEST(refused, what);
  if(refused) BOOST_TEST(q.number_of_faces() == 0u, what);
  // the input is untouched either way, and the in-place call refuses or succeeds the same way
  BOOST_TEST(m.number_of_vertices() == before.number_of_vertices(), what);
  BOOST_TEST(m.number_of_faces() == before.number_of_faces(), what);
  Mesh in_place = before;
  try { CGAL::spectral_quadrangulate(in_place); BOOST_TEST(!refused, what); }
  catch(const std::exception&)
  {
    BOOST_TEST(refused, what);
    BOOST_TEST(in_place.number_of_faces() == before.number_of_faces(), what);
    BOOST_TEST(in_place.number_of_vertices() == before.number_of_vertices(), what);
  }
}

BOOST_AUTO_TEST_CASE(polygon_faces_on_request)
{
  // a mesh of quads (a 24 × 12 torus) and one with an L-shaped hexagon (not convex: the fans from
  // four of its six corners fold over): Invalid_input naming the parameter
  // without triangulate_faces, quads with it, the caller's mesh untouched (read only), and in
  // place replaced by the quads; a comb-shaped octagon (no fan: ear clipping) quadrangulated too;
  // a crossed quad (a bow tie: its normal vanishes) still refused
  Mesh ring;
  {
    const int nu = 24, nv = 12;
    std::vector<Vertex> v;
    for(int i = 0; i < nu; ++i)
      for(int j = 0; j < nv; ++j)
      {
        const double a = 2 * CGAL_PI * i / nu, b = 2 * CGAL_PI * j / nv;
        v.push_back(ring.add_vertex(Point((2 + std::cos(b)) * std::cos(a), (2 + std::cos(b)) * std::sin(a), std::sin(b))));
      }
    for(int i = 0; i < nu; ++i)
      for(int j = 0; j < nv; ++j)
        ring.add_face(v[i * nv + j], v[((i + 1) % nu) * nv + j], v[((i + 1) % nu) * nv + (j + 1) % nv], v[i * nv + (j + 1) % nv]);
  }
  Mesh ell;   // an L of three unit squares: one hexagon and two triangles closing it into a square
  {
    auto a = ell.add_vertex(Point(0, 0, 0)), b = ell.add_vertex(Point(2, 0, 0)), c = ell.add_vertex(Point(2, 1, 0)),
         d = ell.add_vertex(Point(1, 1, 0)), e = ell.add_vertex(Point(1, 2, 0)), f = ell.add_vertex(Point(0, 2, 0)),
         g = ell.add_vertex(Point(2, 2, 0));
    ell.add_face(std::vector<Vertex>{a, b, c, d, e, f});
    ell.add_face(c, g, d);
    ell.add_face(d, g, e);
  }
  Mesh comb;   // a U (two teeth: no corner sees the whole of it), its notch filled by two triangles
  {
    const std::vector<Point> p{Point(0, 0, 0), Point(3, 0, 0), Point(3, 2, 0), Point(2.5, 2, 0), Point(2.5, 0.5, 0),
                               Point(0.5, 0.5, 0), Point(0.5, 2, 0), Point(0, 2, 0)};
    std::vector<Vertex> v;
    for(const Point& x : p) v.push_back(comb.add_vertex(x));
    comb.add_face(v);
    comb.add_face(v[5], v[4], v[3]);
    comb.add_face(v[5], v[3], v[6]);
  }
  for(const Mesh* m : {&ring, &ell, &comb})
  {
    const Mesh before = *m;
    Mesh q;
    try
    {
      CGAL::spectral_quadrangulate(*m, q);
      BOOST_TEST(false, "a polygon mesh was accepted");
    }
    catch(const SQ::Invalid_input& e) { BOOST_TEST(std::string(e.what()).find("triangulate_faces") != std::string::npos, e.what()); }
    SQ::Quadrangulation_report R;
    BOOST_REQUIRE_NO_THROW(R = CGAL::spectral_quadrangulate(*m, q, SQP::triangulate_faces(true)));
    const auto Qm = SQ::compute_quad_mesh_quality_with_reference(q, *m);
    BOOST_TEST(Qm.faces > 0u);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed == CGAL::is_closed(*m));
    BOOST_TEST(Qm.euler_characteristic == long(m->number_of_vertices()) - long(m->number_of_edges()) + long(m->number_of_faces()));
    // (the comb's ears are slivers, refined to 40 vertices: 17 of its quads come out inverted)
    if(m != &comb) BOOST_TEST(Qm.inverted_quads == 0u);
    BOOST_TEST_MESSAGE(Qm.quads << " quads, " << Qm.inverted_quads << " inverted");
    BOOST_TEST(Qm.hausdorff_relative < (m == &ring ? 0.05 : 1e-9));   // planar: the quads lie on the plane
    BOOST_TEST(m->number_of_faces() == before.number_of_faces());
    Mesh in_place = before;
    CGAL::spectral_quadrangulate(in_place, SQP::triangulate_faces(true));
    BOOST_TEST(in_place.number_of_faces() == q.number_of_faces());
  }
  Mesh bow;
  {
    auto a = bow.add_vertex(Point(0, 0, 0)), b = bow.add_vertex(Point(1, 1, 0)), c = bow.add_vertex(Point(1, 0, 0)),
         d = bow.add_vertex(Point(0, 1, 0));
    bow.add_face(a, b, c, d);
  }
  Mesh q;
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(bow, q, SQP::triangulate_faces(true)), SQ::Invalid_input);
  BOOST_TEST(q.number_of_faces() == 0u);
}

BOOST_AUTO_TEST_CASE(bad_input_end_to_end)
{
  documented_outcome(Mesh(), "empty mesh", true);
  Mesh quad;
  {
    auto a = quad.add_vertex(Point(0, 0, 0)), b = quad.add_vertex(Point(1, 0, 0)), c = quad.add_vertex(Point(1, 1, 0)),
         d = quad.add_vertex(Point(0, 1, 0));
    quad.add_face(a, b, c, d);
  }
  documented_outcome(quad, "a quad face", true);
  Mesh bowtie;
  {
    auto o = bowtie.add_vertex(Point(0, 0, 0)), a = bowtie.add_vertex(Point(1, 0, 0)), b = bowtie.add_vertex(Point(1, 1, 0));
    auto c = bowtie.add_vertex(Point(-1, 0, 0)), d = bowtie.add_vertex(Point(-1, -1, 0));
    bowtie.add_face(o, a, b);
    bowtie.add_face(o, c, d);
  }
  documented_outcome(bowtie, "a non-manifold vertex", true);
  Mesh flat = planar_grid(8, 8);
  flat.point(Vertex(10)) = Point(flat.point(Vertex(9)).x(), flat.point(Vertex(9)).y(), 0.);   // two vertices at one place
  documented_outcome(flat, "zero-area faces", true);
  Mesh nan = unit_sphere(2);
  nan.point(Vertex(7)) = Point(0, std::nan(""), 0);
  documented_outcome(nan, "a NaN coordinate", true);
  Mesh triangle;
  triangle.add_face(triangle.add_vertex(Point(0, 0, 0)), triangle.add_vertex(Point(1, 0, 0)), triangle.add_vertex(Point(0, 1, 0)));
  documented_outcome(triangle, "a single triangle", false);
  Mesh tetrahedron;
  {
    auto a = tetrahedron.add_vertex(Point(1, 1, 1)), b = tetrahedron.add_vertex(Point(1, -1, -1)),
         c = tetrahedron.add_vertex(Point(-1, 1, -1)), d = tetrahedron.add_vertex(Point(-1, -1, 1));
    tetrahedron.add_face(a, b, c); tetrahedron.add_face(a, c, d); tetrahedron.add_face(a, d, b); tetrahedron.add_face(b, d, c);
  }
  documented_outcome(tetrahedron, "a tetrahedron", false);
  // absurd targets: clamped to the smallest layout (6 patches) and to one patch per 8 vertices,
  // with an automatic subdivision grown to at most 16 faces per input vertex
  const Mesh ball = unit_sphere(3);
  for(double faces : {1., 1e9})
  {
    Mesh q;
    CGAL::spectral_quadrangulate(ball, q, SQP::number_of_faces(faces));
    const auto Qm = SQ::compute_quad_mesh_quality(q);
    BOOST_TEST(Qm.faces == Qm.quads);
    BOOST_TEST(Qm.closed);
    BOOST_TEST(Qm.euler_characteristic == 2);
    if(faces > 1) BOOST_TEST(double(Qm.quads) <= 1.15 * 16. * double(ball.number_of_vertices()));
    else BOOST_TEST(Qm.quads <= 6u * 9u * 2u);
  }
}

BOOST_AUTO_TEST_CASE(bad_input_is_refused_and_the_mesh_kept)
{
  Mesh empty, q;
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(empty, q), SQ::Invalid_input);
  Mesh square = planar_grid(6, 6);
  const std::size_t V = square.number_of_vertices();
  const Point first = square.point(*square.vertices().begin());
  square.point(*std::next(square.vertices().begin(), 9)) = Point(std::nan(""), 0, 0);   // not finite
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(square, SQP::number_of_patches(10)), SQ::Invalid_input);
  BOOST_TEST(square.number_of_vertices() == V);
  BOOST_TEST(square.point(*square.vertices().begin()) == first);
  Mesh two = unit_sphere(2), other = unit_sphere(2);
  for(auto v : other.vertices()) other.point(v) = other.point(v) + K::Vector_3(5, 0, 0);
  CGAL::copy_face_graph(other, two);
  auto size = two.add_property_map<Vertex, double>("v:size", 1.).first;
  size[*std::prev(two.vertices().end())] = 0.;   // a zero size on the second component
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(two, q, SQP::sizing_map(size)), SQ::Invalid_input);
  const Mesh ball = unit_sphere(3);
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(ball, q, SQP::number_of_patches(20).number_of_faces(100)), SQ::Invalid_input);
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(ball, q, SQP::subdivision(-1)), SQ::Invalid_input);
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(ball, q, SQP::number_of_faces(-5.)), SQ::Invalid_input);
  BOOST_CHECK_THROW(CGAL::spectral_quadrangulate(ball, q, SQP::number_of_candidate_eigenfunctions(std::size_t(1))), SQ::Invalid_input);
  BOOST_TEST(q.number_of_faces() == 0u);   // nothing written by the failed calls
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(robustness)

// Either the layout is valid and the whole chain gives a pure-quad mesh, closed iff the input
// is, with the input's Euler characteristic, or the failure is a message and the later stages
// refuse the layout with Invalid_input.
void valid_or_reported(const Mesh& m, const MSC& msc)
{
  const auto G = SQ::make_layout_geometry(m);
  const long chi = long(m.number_of_vertices()) - long(m.number_of_edges()) + long(m.number_of_faces());
  SQ::Quad_layout L;
  if(!SQ::make_quasi_dual_layout(msc, G.edge_length, L))
  {
    BOOST_TEST(!L.error().empty());
    BOOST_CHECK_THROW(SQ::compute_seamless_parameterization(L, G), SQ::Invalid_input);
    BOOST_CHECK_THROW(SQ::extract_quad_soup(L, SQ::Seamless_parameterization(), G), SQ::Invalid_input);
    return;
  }
  L.set_uniform_subdivision(3);
  const auto S = SQ::compute_seamless_parameterization(L, G);
  Mesh q;
  SQ::quad_soup_to_mesh(SQ::extract_quad_soup(L, S, G), q);
  const auto Qm = SQ::compute_quad_mesh_quality(q);
  BOOST_TEST(Qm.faces == Qm.quads);
  BOOST_TEST(Qm.closed == CGAL::is_closed(m));
  BOOST_TEST(Qm.euler_characteristic == chi);
}

BOOST_AUTO_TEST_CASE(shared_data)
{
  // meshes with and without border from ../shared/data
  const char* dir = std::getenv("SQ_SHARED_DATA_DIR");
  BOOST_TEST_REQUIRE(dir != nullptr);
  std::mt19937 rng(5);
  for(const char* name : {"torus.off", "face.off", "flatmesh.off"})
  {
    const Mesh m = read(std::string(dir) + "/" + name);
    for(int trial = 0; trial < 3; ++trial)
    {
      MSC msc(m, random_field(m, rng, 6));
      msc.simplify(0.02);
      valid_or_reported(m, msc);
    }
  }
}

BOOST_AUTO_TEST_CASE(failures_are_reported_never_silent)
{
  // complexes of random smooth fields on real meshes: either the layout is valid and the
  // whole chain gives a closed pure-quad mesh with the input's Euler characteristic, or the
  // failure is a message (and the later stages refuse the layout with Invalid_input)
  std::mt19937 rng(77);
  for(const char* name : {"meshes/elephant.off", "meshes/knot1.off"})
  {
    const Mesh m = read(CGAL::data_file_path(name));
    for(int trial = 0; trial < 4; ++trial)
    {
      MSC msc(m, random_field(m, rng, 6));
      msc.simplify(0.02);
      valid_or_reported(m, msc);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
