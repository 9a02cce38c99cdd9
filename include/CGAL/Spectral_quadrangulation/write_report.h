// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// A run's report and its output's quality as one JSON object on one line, with the keys the
// `quadrangulate` tool's --report and the benchmark harness print (scripts rely on them):
// input.{file,vertices,faces,euler,components}, output.{file,vertices,faces,quads,
// irregular_interior,irregular_boundary,euler,closed,manifold,min_scaled_jacobian,inverted_quads,
// angle_deviation_mean,angle_deviation_p95,edge_length_cv,hausdorff_relative,mean_distance_relative},
// layout.{patches,target_patches,nodes,irregular_nodes,subdivision,eigenvalue,e_square,candidates,
// valid_candidates,constrained,constrained_layout,iterations,feature_edges,feature_vertices_on_grid_lines,
// alternatives_tried,thin_part_extrema,vertex_distance,primal_complex,stripe_orientation,
// direction_sizing,direction_sizing_range,field_deviation,collapsed_quads,fitted_points,untangled_points,rotated_edges,split_edges,refinements}, seconds.{operators,
// direction_field,eigenfunctions,selection,constrained,parameterization,extraction,total},
// peak_memory_mb.
#ifndef CGAL_SPECTRAL_QUADRANGULATION_WRITE_REPORT_H
#define CGAL_SPECTRAL_QUADRANGULATION_WRITE_REPORT_H

#include <CGAL/spectral_quadrangulation.h>
#include <CGAL/Spectral_quadrangulation/quad_mesh_quality.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

namespace CGAL {
namespace Spectral_quadrangulation {
namespace internal {

inline std::string json_string(const std::string& x)
{
  std::string y = "\"";
  for(unsigned char c : x)
  {
    if(c == '"' || c == '\\') { y += '\\'; y += char(c); }
    else if(c < 0x20)
    {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      y += buf;
    }
    else y += char(c);
  }
  return y + "\"";
}

// JSON has no NaN or infinity: they are written as null
inline std::string json_number(double x)
{
  if(!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

} // namespace internal

/// Writes `R` (the call's report) and `Q` (the output's quality, with a reference for the
/// distances) as one JSON object on one line, followed by a newline. `input_file`,
/// `output_file` and `peak_memory_mb` are copied in as given (a negative memory is left out).
inline void write_report_JSON(std::ostream& out, const Quadrangulation_report& R, const Quad_mesh_quality& Q,
                              const std::string& input_file, const std::string& output_file, double peak_memory_mb)
{
  using internal::json_number;
  auto flag = [](bool b) { return b ? "true" : "false"; };
  out << "{\"input\":{\"file\":" << internal::json_string(input_file) << ",\"vertices\":" << R.input_vertices
      << ",\"faces\":" << R.input_faces << ",\"euler\":" << R.input_euler << ",\"components\":" << R.components << "},"
      << "\"output\":{\"file\":" << internal::json_string(output_file) << ",\"vertices\":" << Q.vertices << ",\"faces\":" << Q.faces
      << ",\"quads\":" << Q.quads << ",\"irregular_interior\":" << Q.irregular_interior
      << ",\"irregular_boundary\":" << Q.irregular_boundary << ",\"euler\":" << Q.euler_characteristic
      << ",\"closed\":" << flag(Q.closed) << ",\"manifold\":" << flag(Q.manifold)
      << ",\"min_scaled_jacobian\":" << json_number(Q.scaled_jacobian_min) << ",\"inverted_quads\":" << Q.inverted_quads
      << ",\"angle_deviation_mean\":" << json_number(Q.angle_deviation_mean)
      << ",\"angle_deviation_p95\":" << json_number(Q.angle_deviation_p95)
      << ",\"edge_length_cv\":" << json_number(Q.edge_length_cv) << ",\"hausdorff_relative\":" << json_number(Q.hausdorff_relative)
      << ",\"mean_distance_relative\":" << json_number(Q.mean_distance_relative) << "},"
      << "\"layout\":{\"patches\":" << R.patches << ",\"target_patches\":" << json_number(R.target_patches)
      << ",\"nodes\":" << R.nodes << ",\"irregular_nodes\":" << R.irregular_nodes << ",\"subdivision\":" << R.subdivision
      << ",\"eigenvalue\":" << json_number(R.eigenvalue) << ",\"e_square\":" << json_number(R.e_square)
      << ",\"candidates\":" << R.candidates << ",\"valid_candidates\":" << R.valid_candidates
      << ",\"constrained\":" << flag(R.constrained) << ",\"constrained_layout\":" << flag(R.constrained_layout)
      << ",\"iterations\":" << R.iterations << ",\"feature_edges\":" << R.feature_edges
      << ",\"feature_vertices_on_grid_lines\":" << R.feature_vertices_on_grid_lines
      << ",\"alternatives_tried\":" << R.alternatives_tried << ",\"thin_part_extrema\":" << R.thin_part_extrema
      << ",\"vertex_distance\":" << json_number(R.vertex_distance) << ",\"primal_complex\":" << flag(R.primal_complex)
      << ",\"stripe_orientation\":" << flag(R.stripe_orientation) << ",\"direction_sizing\":" << flag(R.direction_sizing)
      << ",\"direction_sizing_range\":" << json_number(R.direction_sizing_range)
      << ",\"field_deviation\":" << json_number(R.field_deviation) << ",\"collapsed_quads\":" << R.collapsed_quads << ",\"fitted_points\":" << R.fitted_points << ",\"untangled_points\":" << R.untangled_points << ",\"rotated_edges\":" << R.rotated_edges << ",\"split_edges\":" << R.split_edges << ",\"refinements\":" << R.refinements << "},"
      << "\"seconds\":{\"operators\":" << json_number(R.seconds_operators)
      << ",\"direction_field\":" << json_number(R.seconds_direction_field)
      << ",\"eigenfunctions\":" << json_number(R.seconds_eigenfunctions) << ",\"selection\":" << json_number(R.seconds_selection)
      << ",\"constrained\":" << json_number(R.seconds_constrained)
      << ",\"parameterization\":" << json_number(R.seconds_parameterization)
      << ",\"extraction\":" << json_number(R.seconds_extraction) << ",\"total\":" << json_number(R.seconds_total) << "}";
  if(peak_memory_mb >= 0) out << ",\"peak_memory_mb\":" << json_number(peak_memory_mb);
  out << "}\n";
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
