// Reading the figures of a run: the Quadrangulation_report returned by the call (layout, chosen
// eigenfunction, seconds per stage) and the Quad_mesh_quality of the output against the input
// (irregular vertices, angles, scaled Jacobian, edge lengths, distance). Default: CGAL's fandisk.
//
// usage: quality_report [INPUT] [FACES]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <CGAL/spectral_quadrangulation.h>
#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>

#include <cstdlib>
#include <iostream>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace SQ = CGAL::Spectral_quadrangulation;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/fandisk.off");
  Mesh mesh, quads;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  SQ::Quadrangulation_report R;
  try
  {
    R = argc > 2 ? CGAL::spectral_quadrangulate(mesh, quads, SQP::number_of_faces(std::atof(argv[2])))
                 : CGAL::spectral_quadrangulate(mesh, quads);
  }
  catch(const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
  // the quality of any polygon mesh; with a reference, its two-sided distance to it as well
  const SQ::Quad_mesh_quality Q = SQ::compute_quad_mesh_quality_with_reference(quads, mesh);
  std::cout << "input      " << R.input_vertices << " vertices, " << R.input_faces << " triangles, χ " << R.input_euler
            << ", " << R.components << " component(s)\n"
            << "layout     " << R.patches << " patches (target " << R.target_patches << "), " << R.nodes << " nodes of which "
            << R.irregular_nodes << " irregular, d = " << R.subdivision << "\n"
            << "field      eigenvalue " << R.eigenvalue << " (candidate " << R.candidate << " of " << R.candidates << ", "
            << R.valid_candidates << " valid), E_square " << R.e_square << "\n"
            << "output     " << Q.vertices << " vertices, " << Q.faces << " faces, " << Q.quads << " quads, χ "
            << Q.euler_characteristic << (Q.closed ? ", closed" : ", with border") << (Q.manifold ? ", manifold" : "") << "\n"
            << "irregular  " << Q.irregular_interior << " interior, " << Q.irregular_boundary << " on the border\n"
            << "angles     mean |θ − 90°| " << Q.angle_deviation_mean << "°, P95 " << Q.angle_deviation_p95 << "°, range ["
            << Q.angle_min << "°, " << Q.angle_max << "°]\n"
            << "jacobian   scaled: min " << Q.scaled_jacobian_min << ", P5 " << Q.scaled_jacobian_p5 << ", mean "
            << Q.scaled_jacobian_mean << "; " << Q.inverted_quads << " inverted quads\n"
            << "edges      length CV " << Q.edge_length_cv << "\n"
            << "distance   Hausdorff " << 100 * Q.hausdorff_relative << " %, mean " << 100 * Q.mean_distance_relative
            << " % of the bounding-box diagonal\n"
            << "seconds    operators " << R.seconds_operators << ", eigenfunctions " << R.seconds_eigenfunctions
            << ", selection " << R.seconds_selection << ", constrained " << R.seconds_constrained << ", parameterization "
            << R.seconds_parameterization << ", extraction " << R.seconds_extraction << ", total " << R.seconds_total << "\n";
  return Q.faces == Q.quads ? 0 : 2;
}
