#include "model/linearize.h"

#include <unsupported/Eigen/AutoDiff>

namespace rdip::model {

Linearization linearize(const Coefficients& h, const State& x, double u) {
  using Deriv = Eigen::Matrix<double, 7, 1>;  // d/d(x1..x6, u)
  using AD = Eigen::AutoDiffScalar<Deriv>;
  const Vector6 x0 = to_vector(x);
  AD xs[6];
  for (int i = 0; i < 6; ++i) xs[i] = AD(x0[i], 7, i);
  const StateT<AD> xa{xs[0], xs[1], xs[2], xs[3], xs[4], xs[5]};
  const AD ua(u, 7, 6);
  const StateT<AD> f = derivative<AD>(h, xa, ua);
  const AD* rows[6] = {&f.theta, &f.alpha, &f.beta, &f.dtheta, &f.dalpha, &f.dbeta};
  Linearization lin;
  for (int i = 0; i < 6; ++i) {
    const Deriv& d = rows[i]->derivatives();
    // Rows whose value does not depend on any input carry an empty derivative vector.
    for (int j = 0; j < 6; ++j) lin.A(i, j) = d.size() ? d[j] : 0.0;
    lin.B[i] = d.size() ? d[6] : 0.0;
  }
  return lin;
}

}  // namespace rdip::model
