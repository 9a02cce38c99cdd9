// Node constraints (Huang et al. 2008 eq. 16): chosen vertices become critical points of the
// field, hence nodes of the layout (corners of its patches). On CGAL's elephant (by default) the
// six vertices of extreme x, y and z are chosen; the program prints how far each is from the
// nearest layout node (the ends of the `layout_polylines`), in output edge lengths, with and
// without the constraint. Measured: 1 to 6 edge lengths either way: the constrained field's
// critical points move in the complex's simplification, so the constraint is weak for now.
//
// usage: node_constraints_quadrangulation [INPUT] [FACES]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <CGAL/spectral_quadrangulation.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
typedef Mesh::Vertex_index Vertex;
typedef std::vector<std::vector<K::Point_3>> Polylines;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

double mean_edge_length(const Mesh& q)
{
  double sum = 0;
  for(auto e : q.edges()) sum += std::sqrt(CGAL::squared_distance(q.point(q.source(q.halfedge(e))), q.point(q.target(q.halfedge(e)))));
  return sum / double(q.number_of_edges());
}

// Distance from p to the nearest end of a layout line (a node), over the mean edge length.
double to_nearest_node(const K::Point_3& p, const Polylines& lines, double h)
{
  double best = std::numeric_limits<double>::infinity();
  for(const auto& l : lines)
    for(const K::Point_3& end : {l.front(), l.back()}) best = (std::min)(best, CGAL::squared_distance(p, end));
  return std::sqrt(best) / h;
}

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/elephant.off");
  const double faces = argc > 2 ? std::atof(argv[2]) : 3000.;
  Mesh mesh;
  if(!CGAL::IO::read_polygon_mesh(input, mesh) || mesh.is_empty())
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  // the vertices of smallest and largest x, y and z
  std::vector<Vertex> nodes;
  for(int axis = 0; axis < 3; ++axis)
    for(int sign : {-1, 1})
    {
      Vertex best = *mesh.vertices().begin();
      for(Vertex v : mesh.vertices())
        if(sign * mesh.point(v)[axis] > sign * mesh.point(best)[axis]) best = v;
      if(std::find(nodes.begin(), nodes.end(), best) == nodes.end()) nodes.push_back(best);
    }
  Mesh free_quads, pinned;
  Polylines free_lines, pinned_lines;
  try
  {
    CGAL::spectral_quadrangulate(mesh, free_quads, SQP::number_of_faces(faces).layout_polylines(std::back_inserter(free_lines)));
    const auto report = CGAL::spectral_quadrangulate(
      mesh, pinned, SQP::number_of_faces(faces).node_vertices(nodes).layout_polylines(std::back_inserter(pinned_lines)));
    std::cout << nodes.size() << " vertices asked to be nodes (" << report.iterations << " iterations"
              << (report.constrained_layout ? "" : ", the constrained layout was not used") << "):\n";
    const double h0 = mean_edge_length(free_quads), h1 = mean_edge_length(pinned);
    double worst = 0;
    for(Vertex v : nodes)
    {
      const double before = to_nearest_node(mesh.point(v), free_lines, h0), after = to_nearest_node(mesh.point(v), pinned_lines, h1);
      worst = (std::max)(worst, after);
      std::cout << "  vertex " << std::size_t(v) << ": nearest node at " << after << " edge lengths (" << before
                << " without the constraint)\n";
    }
    for(auto f : pinned.faces())
      if(pinned.degree(f) != 4) return 2;
    return worst < std::numeric_limits<double>::infinity() ? 0 : 2;
  }
  catch(const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
