// One JSON line per mesh: sizes, seconds for stage 1 (operators), for a band of 16 eigenpairs
// near the eigenvalue predicted for P = n/25 patches, and for the Morse–Smale complex of the
// band's eigenfunction nearest that eigenvalue (construction: classification, gradient,
// separatrices; then cancellation at 1 % persistence with the cells and quasi-dual quads);
// peak memory.
// usage: benchmark_spectral_quadrangulation mesh1 [mesh2 ...]
//        benchmark_spectral_quadrangulation --morse-smale mesh   (the stage's phases for fields
//        of ~100, ~1000 and ~10000 saddles: eigenfunctions for P = 100, 1000, 10000 patches)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace SQ = CGAL::Spectral_quadrangulation;

static double peak_memory_mb()
{
  rusage r;
  getrusage(RUSAGE_SELF, &r);
  return r.ru_maxrss / 1024.;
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
  int status = 0;
  for(int a = 1; a < argc; ++a)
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
