#pragma once
// Lifted-system tools for iterative learning control (docs/theory.md section 5):
//   y_j = P u_j + d, P lower-triangular Toeplitz of the Markov parameters p1, p2, ...
//   u_{j+1} = Q (u_j + L e_j); the error iteration matrix is Q (I - L P).
#include <Eigen/Core>

namespace bruce::ilc {

/// Lower-triangular Toeplitz matrix (N x N) from Markov parameters m[0] = p1, m[1] = p2, ...
Eigen::MatrixXd toeplitz(const Eigen::VectorXd& markov, int N);
/// Spectral radius of A.
double spectralRadius(const Eigen::MatrixXd& A);
/// Largest singular value of A.
double maxSingularValue(const Eigen::MatrixXd& A);

}  // namespace bruce::ilc
