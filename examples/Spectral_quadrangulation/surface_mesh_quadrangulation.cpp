// The default call: a CGAL::Surface_mesh of triangles (default: CGAL's meshes/elephant.off) is
// replaced by its quadrangulation, about as many quads as it had vertices, written to
// elephant_quads.off.
//
// usage: surface_mesh_quadrangulation [INPUT] [OUTPUT]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <CGAL/spectral_quadrangulation.h>

#include <iostream>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/elephant.off");
  const std::string output = argc > 2 ? argv[2] : "elephant_quads.off";
  Mesh mesh;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  try
  {
    const auto report = CGAL::spectral_quadrangulate(mesh);   // in place; unchanged if it throws
    std::cout << report.input_vertices << " vertices → " << mesh.number_of_faces() << " quads in " << report.patches
              << " patches of " << report.subdivision << " × " << report.subdivision << ", " << report.seconds_total
              << " s\n";
  }
  catch(const std::exception& e)   // Invalid_input, Quadrangulation_failure
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
  for(auto f : mesh.faces())
    if(mesh.degree(f) != 4) return 2;
  return CGAL::IO::write_polygon_mesh(output, mesh, CGAL::parameters::stream_precision(17)) ? 0 : 1;
}
