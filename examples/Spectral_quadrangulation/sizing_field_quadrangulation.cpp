// Size control (Huang et al. 2008 §3.4): a sizing map gives the relative edge length wanted at
// each vertex. On CGAL's elephant (by default) the quads are made half as long on the front half
// (x above the middle of the bounding box); the program prints the mean output edge length on
// each side (measured: 0.6 at 1500 quads). The mesh must resolve the denser part: past about one
// patch per 8 vertices there, the number of patches is capped (see the report's target_patches).
//
// usage: sizing_field_quadrangulation [INPUT] [FACES]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>

#include <CGAL/spectral_quadrangulation.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
typedef Mesh::Vertex_index Vertex;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/elephant.off");
  const double faces = argc > 2 ? std::atof(argv[2]) : 1500.;
  Mesh mesh;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  const CGAL::Bbox_3 box = CGAL::Polygon_mesh_processing::bbox(mesh);
  const double middle = 0.5 * (box.xmin() + box.xmax());
  // any readable vertex → double property map; 1 is the default size
  auto sizing = mesh.add_property_map<Vertex, double>("v:sizing", 1.).first;
  for(Vertex v : mesh.vertices()) sizing[v] = mesh.point(v).x() > middle ? 0.5 : 1.0;
  Mesh quads;
  try
  {
    CGAL::spectral_quadrangulate(mesh, quads, SQP::number_of_faces(faces).sizing_map(sizing));
  }
  catch(const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
  double length[2] = {0, 0};
  std::size_t count[2] = {0, 0};
  for(auto e : quads.edges())
  {
    const K::Point_3 a = quads.point(quads.source(quads.halfedge(e))), b = quads.point(quads.target(quads.halfedge(e)));
    const int front = CGAL::midpoint(a, b).x() > middle;
    length[front] += std::sqrt(CGAL::squared_distance(a, b));
    ++count[front];
  }
  const double back = length[0] / double(count[0]), front = length[1] / double(count[1]);
  std::cout << quads.number_of_faces() << " quads; mean edge length " << front << " where the size is ½, " << back
            << " elsewhere (ratio " << front / back << ")\n";
  for(auto f : quads.faces())
    if(quads.degree(f) != 4) return 2;
  return 0;
}
