// Copyright (c) 2026 The CGAL Spectral Quadrangulation authors.
// SPDX-License-Identifier: LGPL-3.0-or-later OR LicenseRef-Commercial
//
// Writes a Morse–Smale complex over its mesh as a Wavefront OBJ that any mesh viewer opens:
// groups `minima`, `saddles`, `maxima` (points), `descending`, `ascending` (polylines),
// `cell_<k>` and `quad_<k>` (the mesh faces of each cell and of each quasi-dual quad).
#ifndef CGAL_SPECTRAL_QUADRANGULATION_WRITE_COMPLEX_H
#define CGAL_SPECTRAL_QUADRANGULATION_WRITE_COMPLEX_H

#include <CGAL/Spectral_quadrangulation/Morse_smale_complex.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/number_utils.h>

#include <array>
#include <ostream>
#include <vector>

namespace CGAL {
namespace Spectral_quadrangulation {

/// Writes `msc`, built on `tm` with its default vertex index map, to `os` as OBJ. Vertices
/// 1..n are the mesh vertices, then one per edge midpoint and one per face centroid (the
/// ascending separatrices run through them). Returns false if the stream failed.
template <class TriangleMesh, class VertexPointMap>
bool write_complex_OBJ(std::ostream& os, const TriangleMesh& tm, const VertexPointMap& vpm,
                       const Morse_smale_complex<TriangleMesh>& msc)
{
  const internal::Triangle_complex& C = msc.triangle_complex();
  std::vector<std::array<double, 3>> P(C.number_of_vertices());
  const auto vim = CGAL::get_initialized_vertex_index_map(tm);
  for(auto v : vertices(tm))
  {
    const auto& p = get(vpm, v);
    P[get(vim, v)] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
  }
  os.precision(17);
  os << "# Morse-Smale complex: " << msc.minima().size() << " minima, " << msc.saddles().size() << " saddles, "
     << msc.maxima().size() << " maxima, " << msc.number_of_cells() << " cells\n";
  for(const auto& p : P) os << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  for(const auto& ev : C.edge_vertices)
    os << "v " << 0.5 * (P[ev[0]][0] + P[ev[1]][0]) << ' ' << 0.5 * (P[ev[0]][1] + P[ev[1]][1]) << ' '
       << 0.5 * (P[ev[0]][2] + P[ev[1]][2]) << '\n';
  for(const auto& fv : C.face_vertices)
    os << "v " << (P[fv[0]][0] + P[fv[1]][0] + P[fv[2]][0]) / 3. << ' ' << (P[fv[0]][1] + P[fv[1]][1] + P[fv[2]][1]) / 3.
       << ' ' << (P[fv[0]][2] + P[fv[1]][2] + P[fv[2]][2]) / 3. << '\n';
  const std::size_t n = C.number_of_vertices(), m = C.number_of_edges();
  auto vertex_id = [&](std::size_t v) { return v + 1; };
  auto midpoint_id = [&](std::size_t e) { return n + e + 1; };
  auto centroid_id = [&](std::size_t t) { return n + m + t + 1; };

  os << "g minima\n";
  for(std::size_t v : msc.minima()) os << "p " << vertex_id(v) << '\n';
  os << "g saddles\n";
  for(std::size_t e : msc.saddles()) os << "p " << midpoint_id(e) << '\n';
  os << "g maxima\n";
  for(std::size_t t : msc.maxima()) os << "p " << centroid_id(t) << '\n';
  os << "g descending\n";
  for(const Separatrix& s : msc.separatrices())
  {
    if(s.ascending) continue;
    os << "l " << midpoint_id(s.saddle);
    for(std::size_t v : s.cells) os << ' ' << vertex_id(v);
    os << '\n';
  }
  os << "g ascending\n";
  for(const Separatrix& s : msc.separatrices())
  {
    if(!s.ascending) continue;
    os << "l " << midpoint_id(s.saddle);
    for(std::size_t k = 0; k < s.cells.size(); ++k)
    {
      os << ' ' << centroid_id(s.cells[k]);
      if(k + 1 < s.cells.size()) os << ' ' << midpoint_id(msc.gradient().face_edge[s.cells[k]]);
    }
    os << '\n';
  }
  auto write_faces = [&](const std::vector<std::size_t>& faces) {
    for(std::size_t t : faces)
    {
      const auto& fv = C.face_vertices[t];
      os << "f " << vertex_id(fv[0]) << ' ' << vertex_id(fv[1]) << ' ' << vertex_id(fv[2]) << '\n';
    }
  };
  for(std::size_t c = 0; c < msc.number_of_cells(); ++c)
  {
    os << "g cell_" << c << '\n';
    write_faces(msc.cell_faces(c));
  }
  for(std::size_t k = 0; k < msc.number_of_quasi_dual_quads(); ++k)
  {
    os << "g quad_" << k << '\n';
    write_faces(msc.quasi_dual_faces(k));
  }
  return static_cast<bool>(os);
}

} // namespace Spectral_quadrangulation
} // namespace CGAL

#endif
