/*!
\ingroup PkgSpectralQuadrangulationConcepts
\cgalConcept

The concept `SpectralEigenSolverTraits` describes the sparse generalized symmetric eigensolver
of the package: a few eigenpairs of \f$ A x = \lambda B x \f$ nearest a shift \f$ \sigma \f$, with
\f$ A \f$ symmetric (the cotangent stiffness \f$ K \f$, positive semi-definite) and \f$ B \f$
symmetric positive definite (the lumped mass \f$ D \f$), plus the eigenvalue count below a shift
that the interval driver uses to never lose or duplicate members of a multiple eigenvalue.

CGAL has no sparse eigensolver concept; this one is deliberately small so that a user can wrap
another library (ARPACK, SLEPc, a GPU solver) in a few lines.

\cgalHasModel `CGAL::Spectral_quadrangulation::Spectra_eigen_solver_traits`
*/
class SpectralEigenSolverTraits
{
public:
  /// Sparse matrix type: `Eigen::SparseMatrix<double>`.
  typedef unspecified_type Matrix;
  /// Dense vector type: `Eigen::VectorXd`.
  typedef unspecified_type Vector;
  /// Dense matrix type: `Eigen::MatrixXd`.
  typedef unspecified_type Dense_matrix;

  /// Default constructible and copyable.
  SpectralEigenSolverTraits();

  /// Computes the `k` eigenpairs nearest `sigma`: `values` in ascending order, `vectors` with
  /// \f$ B \f$-orthonormal columns in the same order. Returns `false` on failure (the caller
  /// then retries with a slightly moved shift and finally throws `Quadrangulation_failure`).
  bool eigenpairs_near(const Matrix& A, const Matrix& B, std::size_t k, double sigma,
                       Vector& values, Dense_matrix& vectors);

  /// Sets `count` to the number of eigenvalues below `sigma` (e.g. from the inertia of an
  /// \f$ LDL^T \f$ factorization of \f$ A - \sigma B \f$, by Sylvester's law). Returns `false`
  /// when `sigma` is too close to an eigenvalue for the count to be reliable.
  bool count_eigenvalues_below(const Matrix& A, const Matrix& B, double sigma, std::size_t& count) const;
};
