// A user's sparse solver: every SPD system of the package (the direction field, the amplitude
// normalisation, the constrained eigenproblem, the parameterization) goes through a model of
// CGAL's `SparseLinearAlgebraWithFactorTraits_d`, given as the `sparse_linear_solver` named
// parameter. This model wraps Eigen's simplicial LLᵀ and counts what it is asked to do.
// Default input: CGAL's knot1, quadrangulated with orientation on (so every system is used).
//
// usage: custom_solver_traits [INPUT]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/Eigen_sparse_matrix.h>
#include <CGAL/Eigen_vector.h>

#include <CGAL/spectral_quadrangulation.h>

#include <Eigen/SparseCholesky>

#include <atomic>
#include <iostream>
#include <memory>
#include <string>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace SQP = CGAL::Spectral_quadrangulation::parameters;

// A model of SparseLinearAlgebraWithFactorTraits_d. The package copies its solver where it needs
// one and may use copies from several threads, so what copies share is behind a shared_ptr.
class Counting_LLT_solver
{
public:
  typedef double NT;
  typedef CGAL::Eigen_sparse_matrix<double> Matrix;   // set_coef(i, j, value, new_coef) assembles it
  typedef CGAL::Eigen_vector<double> Vector;

  struct Counts
  {
    std::atomic<std::size_t> factorizations{0}, solves{0}, unknowns{0};
  };
  std::shared_ptr<Counts> counts = std::make_shared<Counts>();

  /// Factors A (symmetric positive definite); `D` is the determinant's scale (1 here).
  bool factor(const Matrix& A, NT& D)
  {
    llt_ = std::make_shared<Eigen::SimplicialLLT<Matrix::EigenType>>(A.eigen_object());
    D = 1;
    ++counts->factorizations;
    counts->unknowns += std::size_t(A.row_dimension());
    return llt_->info() == Eigen::Success;
  }
  /// Solves with the last factorization.
  bool linear_solver(const Vector& B, Vector& X)
  {
    if(!llt_) return false;
    static_cast<Vector::EigenType&>(X) = llt_->solve(static_cast<const Vector::EigenType&>(B));
    ++counts->solves;
    return llt_->info() == Eigen::Success;
  }
  /// Factors and solves at once (the SparseLinearAlgebraTraits_d part of the concept).
  bool linear_solver(const Matrix& A, const Vector& B, Vector& X, NT& D) { return factor(A, D) && linear_solver(B, X); }

private:
  std::shared_ptr<Eigen::SimplicialLLT<Matrix::EigenType>> llt_;
};

int main(int argc, char** argv)
{
  const std::string input = argc > 1 ? argv[1] : CGAL::data_file_path("meshes/knot1.off");
  Mesh mesh, quads;
  if(!CGAL::IO::read_polygon_mesh(input, mesh))
  {
    std::cerr << "cannot read " << input << "\n";
    return 1;
  }
  Counting_LLT_solver solver;
  try
  {
    const auto report = CGAL::spectral_quadrangulate(
      mesh, quads, SQP::number_of_faces(2000).orientation_weight(0.5).sparse_linear_solver(solver));
    std::cout << quads.number_of_faces() << " quads in " << report.seconds_total << " s; the solver factored "
              << solver.counts->factorizations << " systems (" << solver.counts->unknowns << " unknowns in all) and solved "
              << solver.counts->solves << " right-hand sides\n";
  }
  catch(const std::exception& e)
  {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return solver.counts->factorizations > 0 && quads.number_of_faces() > 0 ? 0 : 2;
}
