// Internal: numbers in messages and reports.
#pragma once
#include <Eigen/Dense>

#include <cstdio>
#include <string>

namespace empcc {

// "1.5, -0.25, 3": a point in a message (9 significant digits, enough to reproduce it).
inline std::string join(const Eigen::VectorXd& v) {
    std::string out;
    char buf[32];
    for (Eigen::Index i = 0; i < v.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%.9g", i ? ", " : "", v(i));
        out += buf;
    }
    return out;
}

}  // namespace empcc
