// The benchmark harness (issue 7).
// usage: benchmark_spectral_quadrangulation mesh1 [mesh2 ...]
//          the whole pipeline (CGAL::spectral_quadrangulate with its defaults) on each mesh: one
//          JSON line each with the keys of the tool's --report (write_report.h), the output's
//          quality measured against the input
//        benchmark_spectral_quadrangulation --scaling mesh levels
//          the same on the mesh Loop-subdivided 0..levels times (one JSON line per level; the
//          distance to the input is not measured there)
//        benchmark_spectral_quadrangulation --stages mesh1 [mesh2 ...]
//          stage 1 (operators), a band of 16 eigenpairs near the eigenvalue for P = n/25 patches,
//          and the Morse–Smale complex of the band's eigenfunction nearest it (construction, then
//          cancellation at 1 % persistence with the cells and quasi-dual quads); peak memory
//        benchmark_spectral_quadrangulation --morse-smale mesh   (the stage's phases for fields
//        of ~100, ~1000 and ~10000 saddles: eigenfunctions for P = 100, 1000, 10000 patches)
//        benchmark_spectral_quadrangulation --quads mesh [P] [d]   (stages 5–6: of 8 candidate
//        eigenfunctions near P patches, how many give a valid quasi-dual layout; for the first
//        one, seconds of layout, parameterization and extraction, and the quad mesh quality)
//        benchmark_spectral_quadrangulation --atlas mesh [P] [d]   (stages 5–6 through the
//          quasi-dual atlas on each of 8 candidates; one JSON line each)
//        benchmark_spectral_quadrangulation --controls mesh [P]   (stage 2b: the selection of
//          one eigenfunction among 8 for P patches (default n/9), the automatic cross field,
//          feature detection at 60°, and the constrained eigenproblem with the default weights)
//        benchmark_spectral_quadrangulation --quads-sphere level [d]   (the same stages on the
//        cube layout of f = xyz on an icosphere of 10·4^level + 2 vertices)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/constrained_eigenproblem.h>
#include <CGAL/Spectral_quadrangulation/direction_field.h>
#include <CGAL/Spectral_quadrangulation/eigenfunction_selection.h>
#include <CGAL/Spectral_quadrangulation/feature_lines.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/parameterization.h>
#include <CGAL/Spectral_quadrangulation/quad_extraction.h>
#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_atlas.h>
#include <CGAL/Spectral_quadrangulation/quasi_dual_layout.h>
#include <CGAL/Spectral_quadrangulation/write_report.h>
#include <CGAL/spectral_quadrangulation.h>
#include <CGAL/subdivision_method_3.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <array>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

static double peak_memory_mb()
{
  rusage r;
  getrusage(RUSAGE_SELF, &r);
  return r.ru_maxrss / 1024.;
}

static double seconds_since(std::chrono::steady_clock::time_point t)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Stages 5–6 on a complex: layout, parameterization, extraction, quality; one JSON tail.
static void quad_stages(const Mesh& mesh, const SQ::Morse_smale_complex<Mesh>& msc, int d, std::ostream& os)
{
  const auto t0 = std::chrono::steady_clock::now();
  const SQ::Layout_geometry G = SQ::make_layout_geometry(mesh);
  SQ::Quad_layout layout;
  const bool valid = SQ::make_quasi_dual_layout(msc, G.edge_length, layout);
  const double t_layout = seconds_since(t0);
  os << ",\"layout_valid\":" << (valid ? "true" : "false") << ",\"seconds_layout\":" << t_layout;
  if(!valid) { os << ",\"layout_error\":\"" << layout.error() << "\""; return; }
  layout.set_uniform_subdivision(d);
  const SQ::Seamless_parameterization S = SQ::compute_seamless_parameterization(layout, G);
  const SQ::Quad_soup soup = SQ::extract_quad_soup(layout, S, G);
  Mesh quads;
  bool extracted = true;
  try { SQ::quad_soup_to_mesh(soup, quads); } catch(const std::exception&) { extracted = false; }
  os << ",\"patches\":" << layout.number_of_patches() << ",\"unknowns\":" << S.unknowns
     << ",\"flipped_faces\":" << S.flipped_faces << ",\"weights\":" << int(S.weights)
     << ",\"seconds_parameterization\":" << S.seconds << ",\"seconds_extraction\":" << soup.seconds
     << ",\"unlocated_samples\":" << soup.unlocated_samples << ",\"extracted\":" << (extracted ? "true" : "false");
  if(!extracted) return;
  const SQ::Quad_mesh_quality Q = SQ::compute_quad_mesh_quality_with_reference(quads, mesh);
  os << ",\"quads\":" << Q.quads << ",\"irregular_interior\":" << Q.irregular_interior << ",\"euler\":" << Q.euler_characteristic
     << ",\"min_scaled_jacobian\":" << Q.scaled_jacobian_min << ",\"angle_deviation_mean\":" << Q.angle_deviation_mean
     << ",\"hausdorff_relative\":" << Q.hausdorff_relative;
}

int main(int argc, char** argv)
{
  if(argc < 2)
  {
    std::cerr << "usage: " << argv[0] << " mesh [mesh ...]\n";
    return 64;
  }
  if(std::string(argv[1]) == "--morse-smale" && argc > 2)
  {
    Mesh mesh;
    if(!CGAL::IO::read_polygon_mesh(argv[2], mesh)) return 1;
    const SQ::Discrete_operators ops = SQ::compute_discrete_operators(mesh);
    for(double patches : {100., 1000., 10000.})
    {
      const double sigma = 2. * CGAL_PI * CGAL_PI * patches / ops.total_area;
      const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 4, sigma);
      SQ::Morse_smale_complex<Mesh> msc(mesh, band.vectors.col(0));
      const SQ::Morse_smale_timings built = msc.timings();
      const std::size_t raw = msc.saddles().size();
      msc.simplify(0.01);
      (void)msc.number_of_quasi_dual_quads();    // builds the cells and the quasi-dual complex
      const SQ::Morse_smale_timings simplified = msc.timings();
      std::cout << "{\"mesh\":\"" << argv[2] << "\",\"vertices\":" << mesh.number_of_vertices() << ",\"patches\":" << patches
                << ",\"saddles_raw\":" << raw << ",\"saddles\":" << msc.saddles().size()
                << ",\"seconds_classification\":" << built.classification << ",\"seconds_gradient\":" << built.gradient
                << ",\"seconds_separatrices\":" << built.separatrices + simplified.separatrices
                << ",\"seconds_cancellation\":" << simplified.cancellation << ",\"seconds_cells\":" << simplified.cells
                << ",\"seconds_quasi_dual\":" << simplified.quasi_dual
                << ",\"seconds_stage\":" << built.total() + simplified.total() << "}" << std::endl;
    }
    return 0;
  }
  if(std::string(argv[1]) == "--quads-sphere" && argc > 2)
  {
    const int level = std::atoi(argv[2]), d = argc > 3 ? std::atoi(argv[3]) : 8;
    Mesh mesh;
    {
      // icosphere by midpoint subdivision, projected
      const double t = (1. + std::sqrt(5.)) / 2.;
      std::vector<K::Point_3> P = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                   {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
      std::vector<std::array<std::size_t, 3>> T = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                                   {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                                   {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
      for(int l = 0; l < level; ++l)
      {
        std::map<std::pair<std::size_t, std::size_t>, std::size_t> mid;
        auto m = [&](std::size_t a, std::size_t b) {
          const auto key = std::minmax(a, b);
          const auto it = mid.find(key);
          if(it != mid.end()) return it->second;
          P.push_back(CGAL::midpoint(P[a], P[b]));
          return mid[key] = P.size() - 1;
        };
        std::vector<std::array<std::size_t, 3>> U;
        for(const auto& f : T)
        {
          const std::size_t a = m(f[0], f[1]), b = m(f[1], f[2]), c = m(f[2], f[0]);
          U.push_back({f[0], a, c}); U.push_back({f[1], b, a}); U.push_back({f[2], c, b}); U.push_back({a, b, c});
        }
        T.swap(U);
      }
      std::vector<Mesh::Vertex_index> vs;
      for(const auto& p : P)
      {
        const double r = std::sqrt(CGAL::to_double(p.x() * p.x() + p.y() * p.y() + p.z() * p.z()));
        vs.push_back(mesh.add_vertex(K::Point_3(p.x() / r, p.y() / r, p.z() / r)));
      }
      for(const auto& f : T) mesh.add_face(vs[f[0]], vs[f[1]], vs[f[2]]);
    }
    Eigen::VectorXd f(mesh.number_of_vertices());
    for(auto v : mesh.vertices())
    {
      const auto& p = mesh.point(v);
      // a generic rotation of xyz, so that no critical point sits on a vertex
      const double x = 0.8 * p.x() + 0.6 * p.z(), z = -0.6 * p.x() + 0.8 * p.z(), y = 0.96 * p.y() + 0.28 * z, zz = -0.28 * p.y() + 0.96 * z;
      f[v] = x * y * zz;
    }
    const auto t0 = std::chrono::steady_clock::now();
    SQ::Morse_smale_complex<Mesh> msc(mesh, f);
    std::cout << "{\"mesh\":\"icosphere-" << level << "\",\"vertices\":" << mesh.number_of_vertices() << ",\"d\":" << d
              << ",\"seconds_complex\":" << seconds_since(t0);
    quad_stages(mesh, msc, d, std::cout);
    std::cout << ",\"peak_memory_mb\":" << peak_memory_mb() << "}" << std::endl;
    return 0;
  }
  if(std::string(argv[1]) == "--controls" && argc > 2)
  {
    Mesh mesh;
    if(!CGAL::IO::read_polygon_mesh(argv[2], mesh)) return 1;
    const double patches = argc > 3 ? std::atof(argv[3]) : double(mesh.number_of_vertices()) / 9.;
    auto t0 = std::chrono::steady_clock::now();
    SQ::Discrete_operators ops = SQ::compute_discrete_operators(mesh);
    const double t_operators = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    auto ecm = mesh.add_property_map<Mesh::Edge_index, bool>("e:feature", false).first;
    const SQ::Feature_lines L = SQ::detect_feature_lines(mesh, 60., ecm);
    const SQ::Direction_field F = SQ::compute_direction_field(mesh, SQP::edge_is_constrained_map(ecm));
    SQ::orient_frames(ops, F.angle);
    const double t_field = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    const SQ::Eigenfunction_selection S = SQ::select_eigenfunction(mesh, ops, patches, 8, 3);
    const double t_selection = seconds_since(t0);
    if(!S.atlas) { std::cout << "{\"mesh\":\"" << argv[2] << "\",\"error\":\"no valid candidate\"}" << std::endl; return 2; }
    t0 = std::chrono::steady_clock::now();
    SQ::Constrained_eigenproblem_options o;
    o.frame_rotation = 0.25 * CGAL_PI;
    o.orientation_weights = F.anisotropy;
    o.alignment = SQ::feature_alignment(mesh, L);
    const SQ::Constrained_eigenfunction C = SQ::solve_constrained_eigenproblem(ops, S.eigenvalue, S.f, o);
    const double t_constrained = seconds_since(t0);
    std::cout << "{\"mesh\":\"" << argv[2] << "\",\"vertices\":" << mesh.number_of_vertices() << ",\"target_patches\":" << patches
              << ",\"seconds_operators\":" << t_operators << ",\"seconds_direction_field\":" << t_field
              << ",\"singularities\":" << F.number_of_singularities << ",\"feature_edges\":" << L.number_of_edges
              << ",\"seconds_selection\":" << t_selection << ",\"seconds_selection_eigenfunctions\":" << S.seconds_eigenfunctions
              << ",\"candidates\":" << S.candidates.size() << ",\"chosen_saddles\":" << S.candidates[S.chosen].saddles
              << ",\"e_square\":" << S.e_square << ",\"seconds_constrained\":" << t_constrained
              << ",\"seconds_constrained_factorization\":" << C.seconds_factorization
              << ",\"seconds_constrained_assembly\":" << C.seconds_assembly
              << ",\"seconds_constrained_iteration\":" << C.seconds_iteration << ",\"iterations\":" << C.iterations
              << ",\"converged\":" << (C.converged ? "true" : "false") << ",\"peak_memory_mb\":" << peak_memory_mb() << "}"
              << std::endl;
    return 0;
  }
  if(std::string(argv[1]) == "--atlas" && argc > 2)
  {
    // stages 5–6 through the quasi-dual atlas, on each of 8 eigenfunctions near the target
    Mesh mesh;
    if(!CGAL::IO::read_polygon_mesh(argv[2], mesh)) return 1;
    const double patches = argc > 3 ? std::atof(argv[3]) : 100.;
    const int d = argc > 4 ? std::atoi(argv[4]) : 3;
    auto t0 = std::chrono::steady_clock::now();
    const SQ::Discrete_operators ops = SQ::compute_discrete_operators(mesh);
    const double sigma = 2. * CGAL_PI * CGAL_PI * patches / ops.total_area;
    const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 8, sigma);
    const double t_band = seconds_since(t0);
    const SQ::Layout_geometry G = SQ::make_layout_geometry(mesh);
    for(Eigen::Index c = 0; c < band.values.size(); ++c)
    {
      t0 = std::chrono::steady_clock::now();
      SQ::Morse_smale_complex<Mesh> msc(mesh, band.vectors.col(c));
      msc.simplify(1.0, static_cast<std::size_t>(patches));
      const std::size_t removed = msc.remove_low_valence_extrema(3);
      const double t_complex = seconds_since(t0);
      t0 = std::chrono::steady_clock::now();
      const SQ::Quasi_dual_atlas atlas(msc, d);
      const double t_atlas = seconds_since(t0);
      std::cout << "{\"mesh\":\"" << argv[2] << "\",\"vertices\":" << mesh.number_of_vertices() << ",\"target_patches\":" << patches
                << ",\"d\":" << d << ",\"candidate\":" << c << ",\"seconds_operators_band\":" << t_band
                << ",\"seconds_complex\":" << t_complex << ",\"low_valence_removed\":" << removed
                << ",\"saddles\":" << msc.saddles().size() << ",\"seconds_layout\":" << t_atlas
                << ",\"layout_valid\":" << (atlas.is_valid() ? "true" : "false");
      if(atlas.is_valid())
      {
        const SQ::Seamless_parameterization S = SQ::compute_seamless_parameterization(atlas, G);
        SQ::Quad_soup soup = SQ::extract_quad_soup(atlas, S, G);
        const auto t_relax = std::chrono::steady_clock::now();
        SQ::relax_quad_soup(soup, atlas.complex(), G, 3);
        std::cout << ",\"seconds_relaxation\":" << seconds_since(t_relax);
        std::cout << ",\"unknowns\":" << S.unknowns << ",\"flipped_faces\":" << S.flipped_faces << ",\"weights\":" << int(S.weights)
                  << ",\"seconds_parameterization\":" << S.seconds << ",\"seconds_extraction\":" << soup.seconds
                  << ",\"unlocated_samples\":" << soup.unlocated_samples;
        Mesh quads;
        try
        {
          SQ::quad_soup_to_mesh(soup, quads);
          const SQ::Quad_mesh_quality Q = SQ::compute_quad_mesh_quality_with_reference(quads, mesh);
          std::cout << ",\"quads\":" << Q.quads << ",\"faces\":" << Q.faces << ",\"irregular_interior\":" << Q.irregular_interior
                    << ",\"euler\":" << Q.euler_characteristic << ",\"closed\":" << (Q.closed ? "true" : "false")
                    << ",\"inverted_quads\":" << Q.inverted_quads << ",\"min_scaled_jacobian\":" << Q.scaled_jacobian_min
                    << ",\"angle_deviation_mean\":" << Q.angle_deviation_mean << ",\"hausdorff_relative\":" << Q.hausdorff_relative
                    << ",\"mean_distance_relative\":" << Q.mean_distance_relative;
        }
        catch(const std::exception& e) { std::cout << ",\"extraction_error\":\"" << e.what() << "\""; }
      }
      else std::cout << ",\"layout_error\":\"" << atlas.error() << "\"";
      std::cout << ",\"peak_memory_mb\":" << peak_memory_mb() << "}" << std::endl;
    }
    return 0;
  }
  if(std::string(argv[1]) == "--quads" && argc > 2)
  {
    Mesh mesh;
    if(!CGAL::IO::read_polygon_mesh(argv[2], mesh)) return 1;
    const double patches = argc > 3 ? std::atof(argv[3]) : 100.;
    const int d = argc > 4 ? std::atoi(argv[4]) : 3;
    const SQ::Discrete_operators ops = SQ::compute_discrete_operators(mesh);
    const double sigma = 2. * CGAL_PI * CGAL_PI * patches / ops.total_area;
    const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 8, sigma);
    std::size_t valid = 0;
    std::string first;
    for(Eigen::Index c = 0; c < band.values.size(); ++c)
    {
      SQ::Morse_smale_complex<Mesh> msc(mesh, band.vectors.col(c));
      msc.simplify(1.0, static_cast<std::size_t>(patches));
      std::ostringstream os;
      quad_stages(mesh, msc, d, os);
      if(os.str().find("\"layout_valid\":true") != std::string::npos && ++valid == 1) first = os.str();
    }
    std::cout << "{\"mesh\":\"" << argv[2] << "\",\"vertices\":" << mesh.number_of_vertices() << ",\"target_patches\":" << patches
              << ",\"d\":" << d << ",\"candidates\":" << band.values.size() << ",\"valid_layouts\":" << valid << first
              << ",\"peak_memory_mb\":" << peak_memory_mb() << "}" << std::endl;
    return 0;
  }
  // the whole pipeline, with its defaults
  // (the distance to the input samples 20 points a face on both meshes: at 400k vertices it took
  // longer than the pipeline, so the scaling run leaves it out)
  auto pipeline = [](const Mesh& mesh, const std::string& file, bool distance = true) {
    Mesh quads;
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(mesh, quads);
    const SQ::Quad_mesh_quality Q =
      distance ? SQ::compute_quad_mesh_quality_with_reference(quads, mesh) : SQ::compute_quad_mesh_quality(quads);
    SQ::write_report_JSON(std::cout, R, Q, file, "", peak_memory_mb());
    std::cout.flush();
  };
  if(std::string(argv[1]) == "--scaling" && argc > 3)
  {
    Mesh mesh;
    if(!CGAL::IO::read_polygon_mesh(argv[2], mesh)) return 1;
    const int levels = std::atoi(argv[3]);
    for(int level = 0; level <= levels; ++level)
    {
      if(level > 0) CGAL::Subdivision_method_3::Loop_subdivision(mesh, CGAL::parameters::number_of_iterations(1));
      try { pipeline(mesh, std::string(argv[2]) + "@loop" + std::to_string(level), false); }
      catch(const std::exception& e)
      {
        std::cout << "{\"mesh\":\"" << argv[2] << "\",\"level\":" << level << ",\"error\":\"" << e.what() << "\"}" << std::endl;
        return 2;
      }
    }
    return 0;
  }
  if(std::string(argv[1]) != "--stages")
  {
    int status = 0;
    for(int a = 1; a < argc; ++a)
    {
      Mesh mesh;
      if(!CGAL::IO::read_polygon_mesh(argv[a], mesh))
      {
        std::cout << "{\"mesh\":\"" << argv[a] << "\",\"error\":\"cannot read\"}" << std::endl;
        status = 1;
        continue;
      }
      try { pipeline(mesh, argv[a]); }
      catch(const std::exception& e)
      {
        std::cout << "{\"mesh\":\"" << argv[a] << "\",\"error\":\"" << e.what() << "\"}" << std::endl;
        status = 2;
      }
    }
    return status;
  }
  int status = 0;
  for(int a = 2; a < argc; ++a)
  {
    const std::string file = argv[a];
    Mesh mesh;
    if(!CGAL::IO::read_polygon_mesh(file, mesh))
    {
      std::cout << "{\"mesh\":\"" << file << "\",\"error\":\"cannot read\"}" << std::endl;
      status = 1;
      continue;
    }
    try
    {
      auto t0 = std::chrono::steady_clock::now();
      const SQ::Discrete_operators ops = SQ::compute_discrete_operators(mesh);
      auto t1 = std::chrono::steady_clock::now();
      const double patches = mesh.number_of_vertices() / 25.;
      const double sigma = 2. * CGAL_PI * CGAL_PI * patches / ops.total_area;
      SQ::Default_eigen_solver_traits es;
      const SQ::Eigen_band band = SQ::eigenpairs_near(ops.K, ops.mass_matrix(), 16, sigma, es);
      auto t2 = std::chrono::steady_clock::now();
      Eigen::Index nearest = 0;
      for(Eigen::Index i = 1; i < band.values.size(); ++i)
        if(std::abs(band.values[i] - sigma) < std::abs(band.values[nearest] - sigma)) nearest = i;
      SQ::Morse_smale_complex<Mesh> msc(mesh, band.vectors.col(nearest));
      auto t3 = std::chrono::steady_clock::now();
      const std::size_t raw_saddles = msc.saddles().size();
      msc.simplify(0.01);
      const std::size_t quads = msc.number_of_quasi_dual_quads();   // builds the cells and quads
      auto t4 = std::chrono::steady_clock::now();
      std::cout << "{\"mesh\":\"" << file << "\",\"vertices\":" << mesh.number_of_vertices()
                << ",\"faces\":" << mesh.number_of_faces() << ",\"patches\":" << patches
                << ",\"shift\":" << sigma << ",\"band_min\":" << band.values[0]
                << ",\"band_max\":" << band.values[band.values.size() - 1]
                << ",\"lu_fallback\":" << (es.used_lu_fallback() ? "true" : "false")
                << ",\"widened_fits\":" << ops.number_of_widened_fits
                << ",\"regularized_fits\":" << ops.number_of_regularized_fits
                << ",\"seconds_operators\":" << std::chrono::duration<double>(t1 - t0).count()
                << ",\"seconds_band\":" << std::chrono::duration<double>(t2 - t1).count()
                << ",\"saddles_raw\":" << raw_saddles << ",\"saddles\":" << msc.saddles().size()
                << ",\"quasi_dual_quads\":" << quads
                << ",\"seconds_complex\":" << std::chrono::duration<double>(t3 - t2).count()
                << ",\"seconds_simplify_cells_quads\":" << std::chrono::duration<double>(t4 - t3).count()
                << ",\"peak_memory_mb\":" << peak_memory_mb() << "}" << std::endl;
    }
    catch(const std::exception& e)
    {
      std::cout << "{\"mesh\":\"" << file << "\",\"error\":\"" << e.what() << "\"}" << std::endl;
      status = 2;
    }
  }
  return status;
}
