#pragma once
// The sparse matrix type of the rigidity analysis: column-major with 64-bit indices, the
// layout SuiteSparse's long-index interface (needed by SPQR) reads without a copy.
#include <cstdint>

#include <Eigen/SparseCore>

namespace loosepack::rigidity {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t>;
using Triplet = Eigen::Triplet<double, std::int64_t>;

}  // namespace loosepack::rigidity
