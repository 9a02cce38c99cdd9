// Stage 4: the Morse–Smale complex: critical points, gradient, separatrices, cells, cancellation,
// quasi-dual complex and export, on analytic and random fields.
#define BOOST_TEST_MODULE morse_smale_complex
// every invariant is checked after each operation, and after every single cancellation
#define CGAL_SQ_CHECK_INVARIANTS
#define CGAL_SQ_CHECK_EVERY_STEP
#include <boost/test/unit_test.hpp>

#include "test_fields.h"

#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/write_complex.h>

#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>

namespace SQ = CGAL::Spectral_quadrangulation;
using namespace sq_test;
typedef SQ::Morse_smale_complex<Mesh> MSC;

BOOST_AUTO_TEST_SUITE(critical_points)

BOOST_AUTO_TEST_CASE(flat_torus_figure_2)
{
  // [0,2)² with samples at (i + ½)h: the analytic critical points fall between vertices
  for(int N : {20, 28, 36})
  {
    const Mesh m = flat_torus(N, N, 2. / N);
    for(double eps : {0., 1e-9})
    {
      const MSC msc(m, figure_2_field(N, eps, static_cast<unsigned>(N)));
      BOOST_TEST(msc.check_invariants() == "");
      if(eps == 0.)
      {
        BOOST_TEST(msc.number_of_maxima() == 2u, "N " << N);
        BOOST_TEST(msc.number_of_minima() == 2u);
        BOOST_TEST(msc.number_of_saddles() == 4u);
      }
      else
      {
        // the noise may split a symmetric extremum into extremum–saddle pairs (of persistence
        // ~eps, for the cancellation to remove), never remove one
        BOOST_TEST(msc.number_of_maxima() >= 2u);
        BOOST_TEST(msc.number_of_minima() >= 2u);
        BOOST_TEST(msc.number_of_saddles() == 4u + (msc.number_of_maxima() - 2u) + (msc.number_of_minima() - 2u));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(sphere_xyz_and_x2_minus_y2)
{
  const Mesh m = unit_sphere(4);
  const MSC xyz(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); }));
  BOOST_TEST(xyz.number_of_maxima() == 4u);
  BOOST_TEST(xyz.number_of_minima() == 4u);
  BOOST_TEST(xyz.number_of_saddles() == 6u);
  BOOST_TEST(xyz.check_invariants() == "");
  const MSC quad(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.x() - q.y() * q.y(); }));
  BOOST_TEST(quad.number_of_maxima() == 2u);
  BOOST_TEST(quad.number_of_minima() == 2u);
  BOOST_TEST(quad.number_of_saddles() == 2u);
  BOOST_TEST(quad.check_invariants() == "");
}

BOOST_AUTO_TEST_CASE(monkey_saddle_is_double)
{
  // a disk fan of 12 triangles around the origin, f = Re((x+iy)³)
  std::vector<Point> P{Point(0, 0, 0)};
  std::vector<std::array<std::size_t, 3>> T;
  for(int k = 0; k < 12; ++k)
  {
    const double t = 2. * CGAL_PI * k / 12 + 0.1;
    P.emplace_back(std::cos(t), std::sin(t), 0.);
    T.push_back({0, static_cast<std::size_t>(1 + k), static_cast<std::size_t>(1 + (k + 1) % 12)});
  }
  const Mesh m = from_soup(P, T);
  const MSC msc(m, sample(m, [](const Point& p) { return p.x() * p.x() * p.x() - 3 * p.x() * p.y() * p.y(); }));
  BOOST_TEST_REQUIRE(msc.type(0) == SQ::Critical_point_type::saddle);
  std::size_t found = 0;
  for(const SQ::Critical_point& c : msc.critical_points())
    if(c.vertex == 0) { BOOST_TEST(c.multiplicity == 2); BOOST_TEST(!c.on_border); ++found; }
  BOOST_TEST(found == 1u);
  BOOST_TEST(msc.number_of_saddles() == 2u);          // counted with multiplicity
  BOOST_TEST(msc.check_invariants() == "");           // the border maxima and minima balance it
  // the gradient unfolds it: two simple saddles (critical edges) at the centre, 4 arcs each
  std::size_t at_centre = 0;
  for(std::size_t e : msc.saddles())
  {
    const auto& ev = msc.triangle_complex().edge_vertices[e];
    at_centre += (ev[0] == 0 || ev[1] == 0);
  }
  BOOST_TEST(at_centre == 2u);
  std::size_t arcs_at_centre = 0;
  for(const SQ::Separatrix& sp : msc.separatrices())
  {
    const auto& ev = msc.triangle_complex().edge_vertices[sp.saddle];
    arcs_at_centre += (ev[0] == 0 || ev[1] == 0);
  }
  BOOST_TEST(arcs_at_centre == 8u);
}

BOOST_AUTO_TEST_CASE(border_rule_on_a_disk)
{
  // f = x on a planar grid: one border minimum, one border maximum, nothing else
  const Mesh m = planar_grid(8, 6, 1.3, 1.);
  const MSC msc(m, sample(m, [](const Point& p) { return p.x() + 0.01 * p.y(); }));
  BOOST_TEST(msc.number_of_minima(true) == 1u);
  BOOST_TEST(msc.number_of_maxima(true) == 1u);
  BOOST_TEST(msc.number_of_minima() + msc.number_of_maxima() + msc.number_of_saddles() + msc.number_of_saddles(true) == 0u);
  BOOST_TEST(msc.check_invariants() == "");
}

// Banchoff's formula holds for every field: a test of the classification as a whole.
BOOST_AUTO_TEST_CASE(euler_characteristic_of_random_fields)
{
  std::vector<Mesh> meshes;
  meshes.push_back(read(CGAL::data_file_path("meshes/elephant.off")));
  meshes.push_back(read(CGAL::data_file_path("meshes/knot1.off")));
  meshes.push_back(read(CGAL::data_file_path("meshes/mech-holes-shark.off")));
  Mesh noisy = unit_sphere(3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for(auto v : noisy.vertices())
  {
    const Point& p = noisy.point(v);
    noisy.point(v) = Point(p.x() + jitter(rng), p.y() + jitter(rng), p.z() + jitter(rng));
  }
  meshes.push_back(noisy);
  meshes.push_back(planar_grid(12, 9, 1., 1., true));
  for(const Mesh& m : meshes)
    for(int trial = 0; trial < 40; ++trial)
    {
      const MSC msc(m, random_field(m, rng));
      BOOST_TEST(msc.check_invariants() == "", "trial " << trial);
    }
}

BOOST_AUTO_TEST_CASE(degenerate_fields)
{
  const Mesh m = unit_sphere(3);
  // constant and flat fields: the total order still gives a valid set of critical points
  const MSC constant(m, Eigen::VectorXd::Constant(m.number_of_vertices(), 2.5));
  BOOST_TEST(constant.check_invariants() == "");
  BOOST_TEST(constant.number_of_minima() >= 1u);
  BOOST_TEST(constant.number_of_maxima() >= 1u);
  const MSC flat(m, sample(m, [](const Point& p) { return std::round(3 * p.x()) + std::round(2 * p.z()); }));
  BOOST_TEST(flat.check_invariants() == "");

  Eigen::VectorXd nan = Eigen::VectorXd::Zero(m.number_of_vertices());
  nan[7] = std::nan("");
  BOOST_CHECK_EXCEPTION(MSC(m, nan), SQ::Invalid_input, [](const SQ::Invalid_input& e) {
    return std::string(e.what()).find("vertex 7") != std::string::npos;
  });
  BOOST_CHECK_THROW(MSC(m, Eigen::VectorXd::Zero(3)), SQ::Invalid_input);
}

BOOST_AUTO_TEST_CASE(shared_data)
{
  const char* dir = std::getenv("SQ_SHARED_DATA_DIR");
  BOOST_TEST_REQUIRE(dir != nullptr, "SQ_SHARED_DATA_DIR is not set");
  std::mt19937 rng(17);
  for(const char* name : {"face", "flatmesh", "rocker-arm", "dome"})
  {
    const Mesh m = read(std::string(dir) + "/" + name + ".off");
    for(int trial = 0; trial < 10; ++trial)
    {
      const MSC msc(m, random_field(m, rng));
      BOOST_TEST(msc.check_invariants() == "", name << " trial " << trial);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(gradient_separatrices_cells)

namespace {

// On a closed mesh the critical cells of the gradient match the PL critical points.
void check_gradient_matches_pl(const MSC& msc)
{
  BOOST_TEST(msc.minima().size() == msc.number_of_minima());
  BOOST_TEST(msc.maxima().size() == msc.number_of_maxima());
  BOOST_TEST(msc.saddles().size() == msc.number_of_saddles());
}

} // namespace

BOOST_AUTO_TEST_CASE(flat_torus_figure_2)
{
  const int N = 20;
  const Mesh m = flat_torus(N, N, 2. / N);
  const MSC msc(m, figure_2_field(N));
  BOOST_TEST(msc.check_invariants() == "");
  check_gradient_matches_pl(msc);
  BOOST_TEST(msc.separatrices().size() == 16u);
  BOOST_TEST(msc.number_of_cells() == 8u);
}

BOOST_AUTO_TEST_CASE(sphere_cells)
{
  const Mesh m = unit_sphere(4);
  const MSC xyz(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); }));
  BOOST_TEST(xyz.check_invariants() == "");
  check_gradient_matches_pl(xyz);
  BOOST_TEST(xyz.separatrices().size() == 24u);
  BOOST_TEST(xyz.number_of_cells() == 12u);
  const MSC quad(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.x() - q.y() * q.y(); }));
  BOOST_TEST(quad.check_invariants() == "");
  BOOST_TEST(quad.number_of_cells() == 4u);
}

// the selection builds its candidates' complexes on one connectivity: each must be the complex
// of its field built alone (same critical cells, separatrices and cells), and a connectivity of
// another mesh is refused
BOOST_AUTO_TEST_CASE(shared_connectivity)
{
  std::mt19937 rng(31);
  const Mesh m = read(CGAL::data_file_path("meshes/knot1.off"));
  const auto mesh = MSC::make_connectivity(m);
  for(int trial = 0; trial < 6; ++trial)
  {
    const Eigen::VectorXd f = random_field(m, rng);
    MSC alone(m, f), shared(mesh, m, f);
    BOOST_TEST(shared.connectivity() == mesh);
    BOOST_TEST(alone.connectivity() != mesh);
    const std::size_t saddles = shared.saddles().size();
    alone.simplify(1.0, saddles / 2);
    shared.simplify(1.0, saddles / 2);
    BOOST_TEST(shared.check_invariants() == "");
    BOOST_TEST(shared.minima() == alone.minima());
    BOOST_TEST(shared.saddles() == alone.saddles());
    BOOST_TEST(shared.maxima() == alone.maxima());
    BOOST_TEST(shared.saddles().size() < saddles);   // the simplification ran
    BOOST_REQUIRE(shared.separatrices().size() == alone.separatrices().size());
    for(std::size_t k = 0; k < shared.separatrices().size(); ++k)
      BOOST_TEST(shared.separatrices()[k].cells == alone.separatrices()[k].cells);
    BOOST_REQUIRE(shared.number_of_cells() == alone.number_of_cells());
    for(std::size_t t = 0; t < m.number_of_faces(); t += 97) BOOST_TEST(shared.cell(t) == alone.cell(t));
  }
  const Mesh sphere = unit_sphere(2);
  BOOST_CHECK_THROW(MSC(mesh, sphere, Eigen::VectorXd::Zero(sphere.number_of_vertices())), SQ::Invalid_input);
  BOOST_CHECK_THROW(MSC(nullptr, m, Eigen::VectorXd::Zero(m.number_of_vertices())), SQ::Invalid_input);
}

BOOST_AUTO_TEST_CASE(random_fields_closed_meshes)
{
  std::mt19937 rng(23);
  std::vector<Mesh> meshes;
  meshes.push_back(read(CGAL::data_file_path("meshes/elephant.off")));
  meshes.push_back(read(CGAL::data_file_path("meshes/knot1.off")));
  meshes.push_back(unit_sphere(3));
  for(const Mesh& m : meshes)
    for(int trial = 0; trial < 30; ++trial)
    {
      const MSC msc(m, random_field(m, rng));
      BOOST_TEST(msc.check_invariants() == "", "trial " << trial);
      check_gradient_matches_pl(msc);
      BOOST_TEST(msc.separatrices().size() == 4 * msc.saddles().size());
      BOOST_TEST(msc.number_of_cells() == 2 * msc.saddles().size());
      std::size_t faces = 0;
      for(std::size_t c = 0; c < msc.number_of_cells(); ++c)
      {
        faces += msc.cell_faces(c).size();
        BOOST_TEST(!msc.cell_saddles(c).empty());
        BOOST_TEST(msc.cell_saddles(c).size() <= 2u);
        BOOST_TEST(msc.gradient().is_critical_face(msc.cell_maximum(c)));
        BOOST_TEST(msc.gradient().is_critical_vertex(msc.cell_minimum(c)));
      }
      BOOST_TEST(faces == m.number_of_faces());
    }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cancellation)

namespace {

void check_monotone(const std::vector<double>& cancelled)
{
  for(std::size_t k = 1; k < cancelled.size(); ++k) BOOST_TEST(cancelled[k - 1] <= cancelled[k]);
}

} // namespace

// analytic fields plus noise: cancellation with a threshold far above the noise recovers the
// counts of the clean field exactly
BOOST_AUTO_TEST_CASE(noise_is_cancelled)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(-1., 1.);
  {
    const int N = 28;
    const Mesh m = flat_torus(N, N, 2. / N);
    MSC msc(m, figure_2_field(N, 1e-3, 3));
    BOOST_TEST(msc.saddles().size() > 4u);            // the noise made spurious pairs
    const std::vector<double> cancelled = msc.simplify(0.05);
    check_monotone(cancelled);
    BOOST_TEST(msc.check_invariants() == "");
    BOOST_TEST(msc.maxima().size() == 2u);
    BOOST_TEST(msc.minima().size() == 2u);
    BOOST_TEST(msc.saddles().size() == 4u);
    BOOST_TEST(msc.separatrices().size() == 16u);
    BOOST_TEST(msc.number_of_cells() == 8u);
  }
  {
    const Mesh m = unit_sphere(4);
    Eigen::VectorXd f = sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); });
    for(Eigen::Index i = 0; i < f.size(); ++i) f[i] += 1e-2 * noise(rng);
    MSC msc(m, f);
    BOOST_TEST(msc.saddles().size() > 6u);
    check_monotone(msc.simplify(0.1));
    BOOST_TEST(msc.check_invariants() == "");
    BOOST_TEST(msc.maxima().size() == 4u);
    BOOST_TEST(msc.minima().size() == 4u);
    BOOST_TEST(msc.saddles().size() == 6u);
    BOOST_TEST(msc.number_of_cells() == 12u);
  }
}

// cancellation to a target number of saddles, with the invariants after every step
BOOST_AUTO_TEST_CASE(target_saddle_count)
{
  std::mt19937 rng(41);
  const Mesh elephant = read(CGAL::data_file_path("meshes/elephant.off"));
  for(const Mesh* m : {&elephant})
    for(int trial = 0; trial < 10; ++trial)
    {
      MSC msc(*m, random_field(*m, rng, 12));
      const std::size_t start = msc.saddles().size();
      const std::size_t target = start / 2;
      const std::vector<double> cancelled = msc.simplify(1.0, target);
      check_monotone(cancelled);
      BOOST_TEST(msc.check_invariants() == "", "trial " << trial);
      BOOST_TEST(msc.saddles().size() == start - cancelled.size());
      BOOST_TEST(msc.saddles().size() >= target);
      BOOST_TEST(msc.number_of_cells() == 2 * msc.saddles().size());
    }
  // step by step on a small sphere: the invariants hold after each cancellation
  const Mesh m = unit_sphere(2);
  MSC msc(m, random_field(m, rng, 8));
  while(msc.saddles().size() > 0)
  {
    const std::size_t before = msc.saddles().size();
    const std::vector<double> c = msc.simplify(1.0, before - 1);
    if(c.empty()) break;                              // no legal cancellation left
    BOOST_TEST(msc.saddles().size() == before - 1);
    BOOST_TEST(msc.check_invariants() == "");
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(quasi_dual)

namespace {

// node valences of the quasi-dual graph: one edge per cell
std::map<std::pair<bool, std::size_t>, std::size_t> valences(const MSC& msc)
{
  std::map<std::pair<bool, std::size_t>, std::size_t> v;
  for(std::size_t c = 0; c < msc.number_of_cells(); ++c)
  {
    ++v[{true, msc.cell_maximum(c)}];
    ++v[{false, msc.cell_minimum(c)}];
  }
  return v;
}

// the faces of quasi-dual quad k form one edge-connected piece
bool connected_quad(const MSC& msc, std::size_t k)
{
  const auto& C = msc.triangle_complex();
  const auto& faces = msc.quasi_dual_faces(k);
  if(faces.empty()) return false;
  std::vector<std::size_t> stack{faces.front()};
  std::set<std::size_t> seen{faces.front()};
  while(!stack.empty())
  {
    const std::size_t t = stack.back();
    stack.pop_back();
    for(std::size_t e : C.face_edges[t])
    {
      const std::size_t u = C.other_face(e, t);
      if(u != SQ::internal::no_cell && msc.quasi_dual_quad(u) == k && seen.insert(u).second) stack.push_back(u);
    }
  }
  return seen.size() == faces.size();
}

void check_patches(const MSC& msc, const Mesh& m)
{
  std::size_t faces = 0;
  for(std::size_t k = 0; k < msc.number_of_quasi_dual_quads(); ++k)
  {
    BOOST_TEST(!msc.quasi_dual_faces(k).empty());
    faces += msc.quasi_dual_faces(k).size();
    for(std::size_t t : msc.quasi_dual_faces(k)) BOOST_TEST(msc.quasi_dual_quad(t) == k);
    BOOST_TEST(connected_quad(msc, k));
  }
  BOOST_TEST(faces == m.number_of_faces());
}

} // namespace

BOOST_AUTO_TEST_CASE(flat_torus_four_quads)
{
  const int N = 20;
  const Mesh m = flat_torus(N, N, 2. / N);
  const MSC msc(m, figure_2_field(N));
  BOOST_TEST(msc.check_invariants() == "");
  BOOST_TEST(msc.number_of_quasi_dual_quads() == 4u);
  const auto val = valences(msc);
  BOOST_TEST(val.size() == 4u);
  for(const auto& kv : val) BOOST_TEST(kv.second == 4u);
  check_patches(msc, m);
}

BOOST_AUTO_TEST_CASE(sphere_cube_and_pillow)
{
  const Mesh m = unit_sphere(4);
  const MSC xyz(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); }));
  BOOST_TEST(xyz.check_invariants() == "");
  BOOST_TEST(xyz.number_of_quasi_dual_quads() == 6u);   // a cube: 8 nodes of valence 3, 12 edges, 6 quads
  const auto val = valences(xyz);
  BOOST_TEST(val.size() == 8u);
  for(const auto& kv : val) BOOST_TEST(kv.second == 3u);
  BOOST_TEST(xyz.number_of_cells() == 12u);
  check_patches(xyz, m);
  for(std::size_t k = 0; k < 6; ++k)                   // a cube's faces have 4 distinct corners
  {
    const auto& q = xyz.quasi_dual_corners(k);
    BOOST_TEST((q[0] != q[2] && q[1] != q[3]));
  }
  const MSC pillow(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.x() - q.y() * q.y(); }));
  BOOST_TEST(pillow.check_invariants() == "");
  BOOST_TEST(pillow.number_of_quasi_dual_quads() == 2u);  // two quads on the same 4 nodes
  BOOST_TEST(valences(pillow).size() == 4u);
  check_patches(pillow, m);
}

BOOST_AUTO_TEST_CASE(random_fields)
{
  std::mt19937 rng(77);
  for(const char* name : {"elephant", "knot1"})
  {
    const Mesh m = read(CGAL::data_file_path(std::string("meshes/") + name + ".off"));
    for(int trial = 0; trial < 20; ++trial)
    {
      MSC msc(m, random_field(m, rng, 10));
      msc.simplify(0.02);
      BOOST_TEST(msc.check_invariants() == "", name << " trial " << trial);
      BOOST_TEST(msc.number_of_quasi_dual_quads() == msc.saddles().size());
      std::size_t faces = 0;
      for(std::size_t k = 0; k < msc.number_of_quasi_dual_quads(); ++k)
      {
        faces += msc.quasi_dual_faces(k).size();
        BOOST_TEST(connected_quad(msc, k), name << " trial " << trial << " quad " << k);
      }
      BOOST_TEST(faces == m.number_of_faces());
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(obj_export)
{
  const Mesh m = unit_sphere(3);
  const MSC msc(m, sample(m, [](const Point& p) { const Point q = rotated(p); return q.x() * q.y() * q.z(); }));
  std::stringstream ss;
  BOOST_TEST_REQUIRE(SQ::write_complex_OBJ(ss, m, m.points(), msc));
  std::map<std::string, std::size_t> per_group;
  std::size_t vertices = 0, bad_index = 0;
  const std::size_t total_vertices = m.number_of_vertices() + m.number_of_edges() + m.number_of_faces();
  std::string line, group;
  while(std::getline(ss, line))
  {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if(tag == "v") ++vertices;
    else if(tag == "g") ls >> group;
    else if(tag == "p" || tag == "l" || tag == "f")
    {
      ++per_group[group.substr(0, group.find('_'))];
      std::size_t id;
      while(ls >> id) bad_index += (id < 1 || id > total_vertices);
    }
  }
  BOOST_TEST(vertices == total_vertices);
  BOOST_TEST(bad_index == 0u);
  BOOST_TEST(per_group["minima"] == 4u);
  BOOST_TEST(per_group["maxima"] == 4u);
  BOOST_TEST(per_group["saddles"] == 6u);
  BOOST_TEST(per_group["descending"] == 12u);
  BOOST_TEST(per_group["ascending"] == 12u);
  BOOST_TEST(per_group["cell"] == m.number_of_faces());   // every face once in the cells
  BOOST_TEST(per_group["quad"] == m.number_of_faces());   // and once in the quasi-dual quads
}

BOOST_AUTO_TEST_SUITE(border)

// The Neumann eigenfunction cos πx cos πy of the unit square: the complex is that of the doubled
// square, cut in two. Corner maxima become interior maximum faces with a border saddle each.
BOOST_AUTO_TEST_CASE(neumann_square)
{
  const Mesh m = planar_grid(24, 24);
  MSC msc(m, sample(m, [](const Point& p) { return std::cos(CGAL_PI * p.x()) * std::cos(CGAL_PI * p.y()) + 0.01 * p.x(); }));
  msc.simplify(0.02);
  BOOST_TEST(msc.check_invariants() == "");
  std::size_t border_saddles = 0;
  for(std::size_t e : msc.saddles()) border_saddles += (msc.triangle_complex().edge_faces[e][1] == SQ::internal::no_cell);
  BOOST_TEST(msc.saddles().size() - border_saddles == 1u);   // the centre
  BOOST_TEST(border_saddles == 2u);                          // beside the two corner maxima
  BOOST_TEST(msc.maxima().size() == 2u);
  BOOST_TEST(msc.minima().size() == 2u);                     // the two other corners
  BOOST_TEST(msc.number_of_cells() == 4u);
  BOOST_TEST(msc.number_of_quasi_dual_quads() == 3u);        // one quad and two halves along the border
  // the border is made of descending separatrices: every border edge is paired with a border
  // vertex or is a border saddle, never with a face
  const auto& C = msc.triangle_complex();
  for(std::size_t e = 0; e < C.number_of_edges(); ++e)
    if(C.edge_faces[e][1] == SQ::internal::no_cell) BOOST_TEST(msc.gradient().edge_face[e] == SQ::internal::no_cell);
  // ascending separatrices never run into the border
  for(const SQ::Separatrix& sp : msc.separatrices()) BOOST_TEST(sp.extremum != SQ::internal::no_cell);
}

BOOST_AUTO_TEST_CASE(random_fields_with_border)
{
  std::mt19937 rng(91);
  std::vector<Mesh> meshes;
  meshes.push_back(read(CGAL::data_file_path("meshes/mech-holes-shark.off")));
  meshes.push_back(planar_grid(20, 14, 1.4, 1.));
  meshes.push_back(irregular_planar_mesh(16, 12, 4, 400, 4));
  for(const Mesh& m : meshes)
    for(int trial = 0; trial < 20; ++trial)
    {
      MSC msc(m, random_field(m, rng, 8));
      BOOST_TEST(msc.check_invariants() == "", "trial " << trial);
      msc.simplify(0.05);
      BOOST_TEST(msc.check_invariants() == "", "trial " << trial);
      for(const SQ::Separatrix& sp : msc.separatrices()) BOOST_TEST(sp.extremum != SQ::internal::no_cell);
    }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(anti_cancellation)

BOOST_AUTO_TEST_CASE(high_valence_extrema_are_split)
{
  std::mt19937 rng(5);
  const Mesh m = read(CGAL::data_file_path("meshes/elephant.off"));
  std::size_t split_somewhere = 0;
  for(int trial = 0; trial < 15; ++trial)
  {
    MSC msc(m, random_field(m, rng, 10));
    msc.simplify(0.02);
    auto highest = [&]() {
      std::map<std::pair<bool, std::size_t>, std::size_t> v;
      for(std::size_t c = 0; c < msc.number_of_cells(); ++c) { ++v[{true, msc.cell_maximum(c)}]; ++v[{false, msc.cell_minimum(c)}]; }
      std::size_t h = 0;
      for(const auto& kv : v) h = std::max(h, kv.second);
      return h;
    };
    const std::size_t before = highest(), saddles = msc.saddles().size();
    const std::size_t extrema = msc.maxima().size() + msc.minima().size();
    const std::size_t splits = msc.anti_cancel(7);
    BOOST_TEST(msc.check_invariants() == "", "trial " << trial);
    BOOST_TEST(msc.saddles().size() == saddles + splits);          // each split adds a saddle
    BOOST_TEST(msc.maxima().size() + msc.minima().size() == extrema + splits);   // and an extremum
    if(before > 7) BOOST_TEST(splits > 0u);
    BOOST_TEST(highest() <= 7u);                                   // every extremum now meets at most 7 cells
    split_somewhere += splits;
  }
  BOOST_TEST(split_somewhere > 0u);   // the fields above do have extrema of valence > 7
}

BOOST_AUTO_TEST_SUITE_END()
