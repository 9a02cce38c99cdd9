// Quadrangulates a triangle mesh (default: CGAL's elephant) with the package's defaults
// and writes the quads next to it as <stem>_quad.off, with a line of figures on stdout.
//
// usage: quadrangulate [INPUT] [OUTPUT] [--faces N | --patches P | --edge-length H] [--subdivision D]
//                      [--sizing FILE] [--direction curvature|none|FILE] [--features ANGLE|none|FILE]
//                      [--nodes FILE] [--orientation-weight W] [--alignment-weight W] [--primal | --quasi-dual]
//                      [--per-chain] [--hessian-orientation] [--uniform-size] [--triangulate] [--threads N] [--report FILE.json]
//                      [--complex FILE] [--quiet]
// Files are plain numbers in the input's vertex order: --sizing one relative edge length per
// vertex, --direction one vector (3 numbers) per vertex, --features vertex-index pairs (one
// edge each), --nodes vertex indices. --complex writes the layout's lines (the quad sides of the
// quasi-dual complex, or the primal arcs of a primal layout) on the output's points: a Wavefront OBJ of
// `l` elements when FILE ends in .obj, else CGAL's polylines text (one line "n x1 y1 z1 ... xn yn zn"
// per polyline).
// --per-chain gives each chain of layout sides its own grid count (per_chain_subdivision).
// --triangulate accepts faces of more than three vertices (triangulate_faces: cut into triangles first).
// Along a --direction FILE without singularities the package uses two stripe fields and the
// field's own sizing;
// --hessian-orientation asks for the paper's orientation term (use_stripe_orientation(false)),
// --uniform-size for one size (use_direction_sizing(false)); a --sizing FILE also gives one.
// --primal and --quasi-dual ask for that complex; without either the package chooses (the
// quasi-dual one, and along a user direction field the primal one when it follows the field better).
// An input whose faces are not oriented alike is read as a polygon soup and oriented (when that
// needs no duplicated vertex).
// exit status: 0 done, 1 invalid input (nothing written), 2 the method failed, 64 bad usage
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <CGAL/spectral_quadrangulation.h>
#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>
#include <CGAL/Spectral_quadrangulation/write_report.h>

#include <sys/resource.h>

#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/global_control.h>
#endif

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

static double peak_memory_mb()
{
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.;   // kilobytes on Linux
}

// One line per stage on stderr (nothing with --quiet).
struct Progress
{
  bool quiet = false;
  void stage_started(SQ::Quadrangulation_stage) {}
  void stage_finished(SQ::Quadrangulation_stage s, double seconds)
  {
    if(!quiet) std::cerr << "quadrangulate: " << SQ::stage_name(s) << " done in " << seconds << " s\n";
  }
  bool should_stop() { return false; }
};

int main(int argc, char** argv)
{
  std::vector<std::string> files;
  std::string report_file, complex_file;
  bool quiet = false;
  double faces = 0, patches = 0, w1 = 0, w2 = 1.0, feature_angle = -1;
  int d = 0;   // automatic
  double edge_length = 0;
  int threads = 0;
  bool per_chain = false, hessian_orientation = false, uniform_size = false, regular_field = false, triangulate = false;
  int complex = -1;   // -1: the package's choice (quasi-dual, primal tried along a user field), 0 quasi-dual, 1 primal
  std::string sizing_file, direction_file, features_file, nodes_file;
  const char* usage = "usage: quadrangulate [INPUT] [OUTPUT] [--faces N | --patches P | --edge-length H] [--subdivision D]\n"
                      "                     [--sizing FILE] [--direction curvature|none|FILE] [--features ANGLE|none|FILE]\n"
                      "                     [--nodes FILE] [--orientation-weight W] [--alignment-weight W] [--primal | --quasi-dual]\n"
                      "                     [--per-chain] [--hessian-orientation] [--uniform-size] [--triangulate] [--threads N]\n"
                      "                     [--report FILE.json] [--complex FILE] [--quiet]\n"
                      "INPUT defaults to CGAL's meshes/elephant.off, OUTPUT to <input-stem>_quad.off.\n"
                      "FILEs hold plain numbers in the input's vertex order: --sizing one relative edge length per vertex,\n"
                      "--direction one vector (x y z) per vertex, --features vertex-index pairs (one edge each),\n"
                      "--nodes vertex indices (critical points of the field).\n"
                      "--complex FILE writes the layout's lines (OBJ if FILE ends in .obj, else one \"n x1 y1 z1 ...\" line each).\n"
                      "exit status: 0 done, 1 invalid input (nothing written), 2 the method failed, 64 bad usage\n";
  for(int a = 1; a < argc; ++a)
  {
    const std::string arg = argv[a];
    auto value = [&]() -> double {
      if(a + 1 >= argc) { std::cerr << "quadrangulate: " << arg << " needs a value\n"; std::exit(64); }
      try { return std::stod(argv[++a]); }
      catch(const std::exception&) { std::cerr << "quadrangulate: " << arg << " needs a number\n"; std::exit(64); }
    };
    if(arg == "--faces") faces = value();
    else if(arg == "--patches") patches = value();
    else if(arg == "--edge-length") edge_length = value();
    else if(arg == "--threads") threads = static_cast<int>(value());
    else if(arg == "--primal") complex = 1;
    else if(arg == "--quasi-dual") complex = 0;
    else if(arg == "--per-chain") per_chain = true;
    else if(arg == "--triangulate") triangulate = true;
    else if(arg == "--hessian-orientation") hessian_orientation = true;
    else if(arg == "--uniform-size") uniform_size = true;
    else if(arg == "--subdivision") d = static_cast<int>(value());
    else if(arg == "--orientation-weight") w1 = value();
    else if(arg == "--alignment-weight") w2 = value();
    else if(arg == "--direction" || arg == "--features")
    {
      if(a + 1 >= argc) { std::cerr << "quadrangulate: " << arg << " needs a value\n"; return 64; }
      const std::string v = argv[a + 1];
      const bool number = !v.empty() && (std::isdigit(static_cast<unsigned char>(v[0])) || v[0] == '.');
      if(arg == "--direction" && v == "none") { w1 = 0; direction_file.clear(); ++a; }
      else if(arg == "--direction" && v == "curvature") { if(w1 == 0) w1 = 0.5; direction_file.clear(); ++a; }
      else if(arg == "--direction") { direction_file = v; ++a; }
      else if(v == "none") { feature_angle = -1; features_file.clear(); ++a; }
      else if(number) { feature_angle = value(); features_file.clear(); }
      else { features_file = v; feature_angle = -1; ++a; }
    }
    else if(arg == "--sizing" || arg == "--nodes")
    {
      if(a + 1 >= argc) { std::cerr << "quadrangulate: " << arg << " needs a file\n"; return 64; }
      (arg == "--sizing" ? sizing_file : nodes_file) = argv[++a];
    }
    else if(arg == "--report" || arg == "--complex")
    {
      if(a + 1 >= argc) { std::cerr << "quadrangulate: " << arg << " needs a file\n"; return 64; }
      (arg == "--report" ? report_file : complex_file) = argv[++a];
    }
    else if(arg == "--quiet") quiet = true;
    else if(arg == "--help") { std::cout << usage; return 0; }
    else if(!arg.empty() && arg[0] == '-') { std::cerr << "quadrangulate: unknown option " << arg << "\n"; return 64; }
    else files.push_back(arg);
  }
  if(files.size() > 2 || int(faces > 0) + int(patches > 0) + int(edge_length > 0) > 1 || threads < 0)
  { std::cerr << "quadrangulate: bad usage (see --help)\n"; return 64; }
#ifdef CGAL_LINKED_WITH_TBB
  std::unique_ptr<tbb::global_control> limit;
  if(threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
#endif
  const std::string input = files.empty() ? CGAL::data_file_path("meshes/elephant.off") : files[0];
  std::string output = files.size() > 1 ? files[1] : input.substr(0, input.find_last_of('.')) + "_quad.off";
  if(files.empty()) output = "elephant_quad.off";
  Mesh mesh, quads;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    // faces not oriented alike (CGAL's *-shuffled.off): read as a soup and oriented, unless that
    // has to duplicate vertices (a non-manifold input is the package's to refuse, by name)
    std::vector<Mesh::Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    bool oriented = CGAL::IO::read_polygon_soup(input, points, polygons) && !polygons.empty();
    const std::size_t read_points = points.size();
    oriented = oriented && CGAL::Polygon_mesh_processing::orient_polygon_soup(points, polygons) && points.size() == read_points &&
               CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons);
    if(!oriented)
    {
      std::cerr << "quadrangulate: cannot read a polygon mesh from " << input << "\n";
      return 1;
    }
    mesh.clear();
    CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, mesh);
    if(!quiet) std::cerr << "quadrangulate: " << input << ": faces reoriented alike\n";
  }
  // the per-vertex and per-edge files, in the input's vertex order
  typedef Mesh::Vertex_index Vertex;
  auto numbers = [&](const std::string& file, std::size_t per_item, std::size_t items, const char* what) {
    std::ifstream in(file);
    std::vector<double> x;
    double y;
    while(in >> y) x.push_back(y);
    if(!in.eof() || x.empty() || x.size() % per_item != 0 || (items > 0 && x.size() != per_item * items))
    {
      std::cerr << "quadrangulate: invalid input: " << file << " must hold " << what << "\n";
      std::exit(1);
    }
    return x;
  };
  auto sizing = mesh.add_property_map<Vertex, double>("v:quadrangulate_sizing", 1.).first;
  auto direction = mesh.add_property_map<Vertex, K::Vector_3>("v:quadrangulate_direction", CGAL::NULL_VECTOR).first;
  auto feature = mesh.add_property_map<Mesh::Edge_index, bool>("e:quadrangulate_feature", false).first;
  std::vector<Vertex> nodes;
  const std::size_t V = mesh.number_of_vertices();
  auto vertex_of = [&](double i, const std::string& file) {
    if(!(i >= 0 && i < double(V) && i == std::floor(i)))
    {
      std::cerr << "quadrangulate: invalid input: " << file << " names vertex " << i << " (the mesh has " << V << ")\n";
      std::exit(1);
    }
    return Vertex(Mesh::size_type(i));
  };
  if(!sizing_file.empty())
  {
    const std::vector<double> h = numbers(sizing_file, 1, V, "one size per vertex");
    for(std::size_t i = 0; i < V; ++i) sizing[Vertex(Mesh::size_type(i))] = h[i];
  }
  if(!direction_file.empty())
  {
    const std::vector<double> x = numbers(direction_file, 3, V, "one vector (x y z) per vertex");
    for(std::size_t i = 0; i < V; ++i) direction[Vertex(Mesh::size_type(i))] = K::Vector_3(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    // the package's defaults (stripes and the field's sizing where the field has no
    // singularity), decided here for the whole mesh since a sizing map is always passed
    try
    {
      std::vector<double> unused(V, 1.);
      const SQ::Direction_sizing_report S = SQ::compute_direction_sizing(mesh, direction, CGAL::make_property_map(unused));
      regular_field = S.singular_faces == 0 && S.singular_vertices == 0;
    }
    catch(const std::exception&) { regular_field = false; }   // the call itself reports bad input
  }
  if(!features_file.empty())
  {
    const std::vector<double> x = numbers(features_file, 2, 0, "vertex-index pairs");
    for(std::size_t i = 0; i < x.size(); i += 2)
    {
      const auto h = CGAL::halfedge(vertex_of(x[i], features_file), vertex_of(x[i + 1], features_file), mesh);
      if(!h.second)
      {
        std::cerr << "quadrangulate: invalid input: " << features_file << ": " << x[i] << " " << x[i + 1] << " is not an edge\n";
        return 1;
      }
      feature[mesh.edge(h.first)] = true;
    }
  }
  if(!direction_file.empty() && w1 == 0) w1 = 0.5;   // a user field is followed by default
  if(!nodes_file.empty())
    for(double i : numbers(nodes_file, 1, 0, "vertex indices")) nodes.push_back(vertex_of(i, nodes_file));
  std::vector<std::vector<K::Point_3>> lines;
  try
  {
    // the package compiles its stages once for all these variants (they differ in the front only)
    auto run = [&](const auto& np) {
      const auto np2 = np.subdivision(d).orientation_weight(w1).alignment_weight(w2).visitor(Progress{quiet})
                         .sizing_map(sizing).node_vertices(nodes).layout_polylines(std::back_inserter(lines))
                         .per_chain_subdivision(per_chain).triangulate_faces(triangulate).use_stripe_orientation(regular_field && !hessian_orientation)
                         .use_direction_sizing(regular_field && sizing_file.empty() && !uniform_size);
      auto with_complex = [&](const auto& np4) {
        if(complex < 0) return CGAL::spectral_quadrangulate(mesh, quads, np4);
        return CGAL::spectral_quadrangulate(mesh, quads, np4.use_quasi_dual_complex(complex == 0));
      };
      auto with_features = [&](const auto& np3) {
        if(!features_file.empty()) return with_complex(np3.edge_is_constrained_map(feature));
        if(feature_angle >= 0) return with_complex(np3.feature_angle(feature_angle));
        return with_complex(np3);
      };
      if(!direction_file.empty()) return with_features(np2.direction_map(direction));
      return with_features(np2);
    };
    SQ::Quadrangulation_report R;
    if(patches > 0) R = run(SQP::number_of_patches(patches));
    else if(faces > 0) R = run(SQP::number_of_faces(faces));
    else if(edge_length > 0) R = run(SQP::target_edge_length(edge_length));
    else R = run(SQP::number_of_candidate_eigenfunctions(8));
    const SQ::Quad_mesh_quality Q = SQ::compute_quad_mesh_quality_with_reference(quads, mesh);
    if(!CGAL::IO::write_polygon_mesh(output, quads, CGAL::parameters::stream_precision(17)))
    {
      std::cerr << "quadrangulate: cannot write " << output << "\n";
      return 1;
    }
    if(!complex_file.empty())
    {
      std::ofstream out(complex_file);
      out.precision(17);
      const bool obj = complex_file.size() >= 4 && complex_file.compare(complex_file.size() - 4, 4, ".obj") == 0;
      if(obj)
      {
        out << "# layout of " << output << ": " << lines.size() << " lines\n";
        for(const auto& l : lines)
          for(const auto& p : l) out << "v " << p << "\n";
        std::size_t first = 1;
        for(const auto& l : lines)
        {
          out << "l";
          for(std::size_t i = 0; i < l.size(); ++i) out << " " << first + i;
          out << "\n";
          first += l.size();
        }
      }
      else
        for(const auto& l : lines)
        {
          out << l.size();
          for(const auto& p : l) out << " " << p;
          out << "\n";
        }
      if(!out)
      {
        std::cerr << "quadrangulate: cannot write " << complex_file << "\n";
        return 1;
      }
    }
    if(!report_file.empty())
    {
      // one JSON object, keys as documented in write_report.h (scripts rely on them)
      std::ofstream out(report_file);
      SQ::write_report_JSON(out, R, Q, input, output, peak_memory_mb());
      if(!out)
      {
        std::cerr << "quadrangulate: cannot write " << report_file << "\n";
        return 1;
      }
    }
    if(quiet) return 0;
    std::cout << input << ": " << R.input_vertices << " vertices → " << output << ": " << Q.quads << " quads, "
              << Q.irregular_interior << " irregular vertices, χ " << Q.euler_characteristic << (Q.closed ? ", closed" : "")
              << ", " << Q.inverted_quads << " inverted, angle deviation " << Q.angle_deviation_mean << "°, Hausdorff "
              << 100 * Q.hausdorff_relative << " % of the diagonal; " << R.seconds_total << " s";
    if(R.constrained)
      std::cout << " (constrained: " << R.iterations << " iterations" << (R.constrained_layout ? "" : ", its layout not used")
                << (R.feature_edges ? ", " + std::to_string(R.feature_edges) + " feature edges" : std::string()) << ")";
    std::cout << "\n";
    return 0;
  }
  catch(const SQ::Invalid_input& e) { std::cerr << "quadrangulate: invalid input: " << e.what() << "\n"; return 1; }
  catch(const SQ::Quadrangulation_failure& e) { std::cerr << "quadrangulate: failed: " << e.what() << "\n"; return 2; }
}
