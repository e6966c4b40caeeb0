#pragma once

// Sparse symmetric positive definite solves with CHOLMOD (SuiteSparse, the library Ceres factorizes with):
// AMD ordering, simplicial or supernodal as CHOLMOD judges, and the symbolic analysis kept while the
// sparsity pattern stays the same, so that a sequence of systems with one pattern (the two linear solves
// of chordal initialization, repeated marginalizations) pays for the ordering once.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace ralc::pose_graph {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  // Factorizes the n x n matrix whose upper triangle is given by `upper` (row <= col; entries below the
  // diagonal are ignored, duplicates summed). False when the matrix is not positive definite.
  bool Factorize(int n, const std::vector<Eigen::Triplet<double>>& upper);

  // X = A^-1 B with the last successful factorization (B: n rows, any number of columns).
  Eigen::MatrixXd Solve(const Eigen::MatrixXd& b) const;

  int symbolic_analyses() const { return analyses_; }  // how often the ordering was computed

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int analyses_ = 0;
};

}  // namespace ralc::pose_graph
