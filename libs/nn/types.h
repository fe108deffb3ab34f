// Shared vocabulary of rdip::nn: column-major dynamic matrices of a scalar S (float for
// training, double for gradient checks) and the views the layers take and return.
//
// Layout: a batch is a matrix of features x batch, one sample per column, so a batch of B
// samples of F features is F*B contiguous values with sample j at [j*F, (j+1)*F). This is the
// memory of PyTorch's (B, F) row-major tensor, and the first b columns of a workspace sized for
// a larger batch are themselves a contiguous F x b matrix.
//
// Ref parameters bind to Matrix, Map and column blocks without copying; binding one to a
// row-major or strided expression would make Eigen copy (allocate), so callers pass plain
// column-major storage.
#pragma once

#include <Eigen/Core>

namespace rdip::nn {

using Index = Eigen::Index;

template <class S>
using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
template <class S>
using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S>
using RowVector = Eigen::Matrix<S, 1, Eigen::Dynamic>;

template <class S>
using MatrixMap = Eigen::Map<Matrix<S>>;
template <class S>
using ConstMatrixMap = Eigen::Map<const Matrix<S>>;
template <class S>
using VectorMap = Eigen::Map<Vector<S>>;
template <class S>
using ConstVectorMap = Eigen::Map<const Vector<S>>;

template <class S>
using MatrixRef = Eigen::Ref<Matrix<S>>;
template <class S>
using ConstMatrixRef = Eigen::Ref<const Matrix<S>>;
template <class S>
using VectorRef = Eigen::Ref<Vector<S>>;
template <class S>
using ConstVectorRef = Eigen::Ref<const Vector<S>>;

}  // namespace rdip::nn
