// CGAL's own tags, re-exposed as members of the package's pack so that one chain holds both.
// No include guard on purpose.
CGAL_SQ_NP(vertex_point_t,          vertex_point,          vertex_point_map)
CGAL_SQ_NP(geom_traits_t,           geom_traits,           geom_traits)
CGAL_SQ_NP(vertex_index_t,          vertex_index,          vertex_index_map)
CGAL_SQ_NP(face_index_t,            face_index,            face_index_map)
CGAL_SQ_NP(edge_index_t,            edge_index,            edge_index_map)
CGAL_SQ_NP(halfedge_index_t,        halfedge_index,        halfedge_index_map)
CGAL_SQ_NP(edge_is_constrained_t,   edge_is_constrained,   edge_is_constrained_map)
CGAL_SQ_NP(visitor_t,               visitor,               visitor)
CGAL_SQ_NP(number_of_iterations_t,  number_of_iterations,  number_of_iterations)
CGAL_SQ_NP(verbose_t,               verbose,               verbose)
CGAL_SQ_NP(sparse_linear_solver_t,  sparse_linear_solver,  sparse_linear_solver)
