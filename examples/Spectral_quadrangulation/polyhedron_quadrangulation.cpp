// Quadrangulates a CGAL::Polyhedron_3 in place (default: CGAL's meshes/knot1.off) and prints the
// quality report of the quads. The same triangles as a Surface_mesh give the same quads.
//
// usage: polyhedron_quadrangulation [INPUT] [FACES]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <CGAL/spectral_quadrangulation.h>
#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>

#include <cstdlib>
#include <iostream>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Polyhedron_3<K> Polyhedron;
namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/knot1.off");
  const double faces = argc > 2 ? std::atof(argv[2]) : 2000.;
  Polyhedron mesh;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  const Polyhedron triangles = mesh;   // kept to measure the distance of the quads to it
  try
  {
    // in place: on any exception `mesh` is left as it was
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(mesh, SQP::number_of_faces(faces));
    const SQ::Quad_mesh_quality Q = SQ::compute_quad_mesh_quality_with_reference(mesh, triangles);
    std::cout << input << ": " << R.input_faces << " triangles → " << Q.quads << " quads (" << Q.faces << " faces), "
              << Q.irregular_interior << " irregular vertices, χ " << Q.euler_characteristic << ", scaled Jacobian min "
              << Q.scaled_jacobian_min << ", angle deviation " << Q.angle_deviation_mean << "° (P95 "
              << Q.angle_deviation_p95 << "°), Hausdorff " << 100 * Q.hausdorff_relative << " % of the diagonal, "
              << R.seconds_total << " s\n";
    return Q.faces == Q.quads && Q.manifold && Q.euler_characteristic == R.input_euler ? 0 : 2;   // pure quads, same χ
  }
  catch(const SQ::Invalid_input& e) { std::cerr << "invalid input: " << e.what() << "\n"; return 1; }
  catch(const SQ::Quadrangulation_failure& e) { std::cerr << "failed: " << e.what() << "\n"; return 2; }
}
