// cddlib's own redundancy removal, for comparison with the generic methods.
#pragma once
#include <Eigen/Dense>
#include <vector>

namespace empcc::bench {

enum class CddMethod {
    RedundantRows,  // dd_RedundantRows: one LP per row, redundant rows dropped as found
    Shooting,  // dd_RedundantRowsViaShooting: ray shooting from an interior point
    DoubleDescription,  // dd_DDMatrix2Poly (vertices), facets from the row-vertex incidence
};

bool cdd_available();
// Non-redundant rows of the full-dimensional polytope {x : A x <= b}, in GMP or double.
std::vector<int> cdd_native_facets(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, bool gmp, CddMethod method,
                                   bool& ok);

}  // namespace empcc::bench
