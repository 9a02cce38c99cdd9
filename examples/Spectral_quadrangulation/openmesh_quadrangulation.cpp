// Quadrangulates an OpenMesh triangle mesh through CGAL's graph traits for OpenMesh (default:
// CGAL's meshes/elephant.off) into another OpenMesh, and writes it as elephant_quad_openmesh.off.
// Note: CGAL's point map for OpenMesh stores points as floats.
//
// usage: openmesh_quadrangulation [INPUT] [OUTPUT]
#include <CGAL/boost/graph/graph_traits_PolyMesh_ArrayKernelT.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <CGAL/spectral_quadrangulation.h>
#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>

#include <iostream>
#include <string>

struct Traits : OpenMesh::DefaultTraits
{
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
typedef OpenMesh::PolyMesh_ArrayKernelT<Traits> Open_mesh;
namespace SQ = CGAL::Spectral_quadrangulation;

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/elephant.off");
  const std::string output = argc > 2 ? argv[2] : "elephant_quad_openmesh.off";
  Open_mesh mesh, quads;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  try
  {
    const SQ::Quadrangulation_report R = CGAL::spectral_quadrangulate(mesh, quads);   // faces ≈ input vertices
    const SQ::Quad_mesh_quality Q = SQ::compute_quad_mesh_quality(quads);
    if(!CGAL::IO::write_polygon_mesh(output, quads))
    {
      std::cerr << "cannot write " << output << "\n";
      return 1;
    }
    std::cout << input << ": " << R.input_vertices << " vertices → " << output << ": " << Q.quads << " quads of "
              << Q.faces << " faces, " << Q.irregular_interior << " irregular vertices, χ " << Q.euler_characteristic
              << (Q.closed ? ", closed" : "") << "\n";
    return Q.faces == Q.quads && Q.manifold && Q.euler_characteristic == R.input_euler ? 0 : 2;   // pure quads, same χ
  }
  catch(const SQ::Invalid_input& e) { std::cerr << "invalid input: " << e.what() << "\n"; return 1; }
  catch(const SQ::Quadrangulation_failure& e) { std::cerr << "failed: " << e.what() << "\n"; return 2; }
}
