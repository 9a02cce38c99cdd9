// Alignment control (Huang et al. 2008 §3.5): feature edges given as an edge → bool property map
// (`edge_is_constrained_map`, here CGAL's sharp-edge detection at 60° on CGAL's fandisk) pull the
// layout's lines onto them, and the parameterization puts grid lines on them where the layout
// runs along them. The program prints how much of the sharp-edge length lies within 0.5 % of the
// bounding-box diagonal of an output edge, with and without the map. (Passing `feature_angle(60)`
// instead of the map does the detection inside the call.) Measured: 68 % with the map, 41 %
// without, at 5700 quads.
//
// usage: feature_edges_quadrangulation [INPUT] [FACES]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>

#include <CGAL/spectral_quadrangulation.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace PMP = CGAL::Polygon_mesh_processing;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

// The share of the feature edges' length (sampled every 1/8 edge) within `tolerance` of q's edges.
template <class Features>
double covered_share(const Mesh& mesh, const Features& feature, const Mesh& q, double tolerance)
{
  typedef std::vector<K::Segment_3>::const_iterator Iterator;
  typedef CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_segment_primitive<K, Iterator>>> Tree;
  std::vector<K::Segment_3> segments;
  for(auto e : q.edges()) segments.emplace_back(q.point(q.source(q.halfedge(e))), q.point(q.target(q.halfedge(e))));
  Tree tree(segments.cbegin(), segments.cend());
  tree.accelerate_distance_queries();
  double covered = 0, total = 0;
  for(auto e : mesh.edges())
  {
    if(!get(feature, e)) continue;
    const K::Point_3 a = mesh.point(mesh.source(mesh.halfedge(e))), b = mesh.point(mesh.target(mesh.halfedge(e)));
    const double l = std::sqrt(CGAL::squared_distance(a, b));
    for(int k = 0; k < 8; ++k)
    {
      const K::Point_3 p = a + ((k + 0.5) / 8.) * (b - a);
      total += l / 8;
      if(std::sqrt(tree.squared_distance(p)) <= tolerance) covered += l / 8;
    }
  }
  return total > 0 ? covered / total : 1.;
}

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/fandisk.off");
  const double faces = argc > 2 ? std::atof(argv[2]) : 6000.;
  Mesh mesh;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  auto feature = mesh.add_property_map<Mesh::Edge_index, bool>("e:feature", false).first;
  PMP::detect_sharp_edges(mesh, 60., feature);
  std::size_t sharp = 0;
  for(auto e : mesh.edges()) sharp += feature[e];
  const CGAL::Bbox_3 b = PMP::bbox(mesh);
  const double diagonal = std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                                    CGAL::square(b.zmax() - b.zmin()));
  Mesh plain, aligned;
  try
  {
    CGAL::spectral_quadrangulate(mesh, plain, SQP::number_of_faces(faces));
    const auto report = CGAL::spectral_quadrangulate(mesh, aligned, SQP::number_of_faces(faces).edge_is_constrained_map(feature));
    const double before = covered_share(mesh, feature, plain, 0.005 * diagonal);
    const double after = covered_share(mesh, feature, aligned, 0.005 * diagonal);
    std::cout << sharp << " sharp edges (" << report.feature_corners << " corners): " << 100 * after
              << " % of their length within 0.5 % of the diagonal of an output edge with the map, " << 100 * before
              << " % without (" << aligned.number_of_faces() << " quads)\n";
    for(auto f : aligned.faces())
      if(aligned.degree(f) != 4) return 2;
    return 0;
  }
  catch(const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
