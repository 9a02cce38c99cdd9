// Loads a triangle mesh (default: CGAL's elephant), builds the discrete operators of stage 1 and
// prints their figures and two bands of the spectrum K φ = μ D φ: the lowest eigenvalues and the
// band near the eigenvalue that a layout of n/25 patches would use; then the Morse–Smale
// complex of one eigenfunction of that band, simplified, and its quasi-dual complex.
//
// usage: mesh_spectrum [mesh-file] [number-of-patches] [complex.obj]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <CGAL/Spectral_quadrangulation/discrete_operators.h>
#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>
#include <CGAL/Spectral_quadrangulation/eigen_band.h>
#include <CGAL/Spectral_quadrangulation/write_complex.h>

#include <fstream>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace SQ = CGAL::Spectral_quadrangulation;

int main(int argc, char** argv)
{
  const std::string file = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/elephant.off");
  Mesh mesh;
  if(!CGAL::IO::read_polygon_mesh(file, mesh))
  {
    std::cerr << "error: cannot read a polygon mesh from " << file << "\n";
    return 1;
  }
  const double patches = argc > 2 ? std::stod(argv[2]) : mesh.number_of_vertices() / 25.;

  try
  {
    auto t0 = std::chrono::steady_clock::now();
    const SQ::Discrete_operators ops = SQ::compute_discrete_operators(mesh);
    auto t1 = std::chrono::steady_clock::now();
    const double t_ops = std::chrono::duration<double>(t1 - t0).count();
    const Eigen::VectorXd k1 = ops.K * Eigen::VectorXd::Ones(ops.K.cols());
    const long euler = static_cast<long>(mesh.number_of_vertices()) - static_cast<long>(mesh.number_of_edges()) +
                       static_cast<long>(mesh.number_of_faces());

    std::cout << std::setprecision(6);
    std::cout << "mesh            " << file << "\n"
              << "vertices        " << mesh.number_of_vertices() << "\n"
              << "faces           " << mesh.number_of_faces() << "\n"
              << "euler           " << euler << "\n"
              << "area            " << ops.total_area << "\n"
              << "K nonzeros      " << ops.K.nonZeros() << "\n"
              << "|K 1|_inf       " << k1.lpNorm<Eigen::Infinity>() << "\n"
              << "widened fits    " << ops.number_of_widened_fits << "\n"
              << "regularised     " << ops.number_of_regularized_fits << "\n"
              << "operators (s)   " << t_ops << "\n";

    const SQ::Eigen_band low = SQ::compute_eigen_band(ops, 10, -1e-3 * 4. * CGAL_PI / ops.total_area);
    auto t2 = std::chrono::steady_clock::now();
    std::cout << "lowest 10 mu    ";
    for(Eigen::Index i = 0; i < low.values.size(); ++i) std::cout << low.values[i] << " ";
    std::cout << "\n(lowest band " << std::chrono::duration<double>(t2 - t1).count() << " s)\n";

    // λ for P quasi-dual patches (FEM normalisation): 2π² P / area
    const double sigma = 2. * CGAL_PI * CGAL_PI * patches / ops.total_area;
    const SQ::Eigen_band band = SQ::compute_eigen_band(ops, 16, sigma);
    auto t3 = std::chrono::steady_clock::now();
    std::cout << "patches         " << patches << "  ->  shift " << sigma << " (Weyl index ~"
              << std::lround(ops.total_area * sigma / (4. * CGAL_PI)) << ")\n"
              << "band of 16 mu   ";
    for(Eigen::Index i = 0; i < band.values.size(); ++i) std::cout << band.values[i] << " ";
    std::cout << "\nband (s)        " << std::chrono::duration<double>(t3 - t2).count() << "\n";

    // the complex of the band's eigenfunction nearest the shift, with its noise cancelled
    Eigen::Index nearest = 0;
    for(Eigen::Index i = 1; i < band.values.size(); ++i)
      if(std::abs(band.values[i] - sigma) < std::abs(band.values[nearest] - sigma)) nearest = i;
    SQ::Morse_smale_complex<Mesh> msc(mesh, band.vectors.col(nearest));
    const std::size_t raw = msc.saddles().size();
    msc.simplify(0.01);
    auto t4 = std::chrono::steady_clock::now();
    const std::string invariants = msc.check_invariants();
    std::cout << "complex of mu   " << band.values[nearest] << ": " << raw << " saddles, " << msc.saddles().size()
              << " after cancellation; " << msc.maxima().size() << " maxima, " << msc.minima().size() << " minima, "
              << msc.number_of_cells() << " cells, " << msc.number_of_quasi_dual_quads() << " quasi-dual quads\n"
              << "invariants      " << (invariants.empty() ? "hold" : invariants) << "\n"
              << "complex (s)     " << std::chrono::duration<double>(t4 - t3).count() << "\n";
    if(argc > 3)
    {
      std::ofstream out(argv[3]);
      if(!SQ::write_complex_OBJ(out, mesh, mesh.points(), msc))
      {
        std::cerr << "error: cannot write " << argv[3] << "\n";
        return 1;
      }
      std::cout << "wrote           " << argv[3] << "\n";
    }
  }
  catch(const SQ::Invalid_input& e)
  {
    std::cerr << "invalid input: " << e.what() << "\n";
    return 1;
  }
  catch(const SQ::Quadrangulation_failure& e)
  {
    std::cerr << "failure: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
