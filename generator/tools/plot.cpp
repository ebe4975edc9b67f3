#include "tools/plot.hpp"

#include "crane/alpha.hpp"

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/gnuplot.hpp"

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace empcc {

namespace {

// Region containing theta: the hints first (neighbouring pixels), then a scan; -1 if none.
int find_region(const Partition& part, const Eigen::VectorXd& theta, std::initializer_list<int> hints) {
    for (int h : hints)
        if (h >= 0 && contains(part.regions[static_cast<std::size_t>(h)], theta, part.tolerances.probe_inside))
            return h;
    return locate(part, theta, part.tolerances.probe_inside);
}

}  // namespace

SliceStats plot_slice(const Partition& part, const ParamBox& box, const SliceOptions& opt, const std::string& png) {
    const Eigen::Index d = box.lo.size();
    if (opt.x < 0 || opt.y < 0 || opt.x >= d || opt.y >= d || opt.x == opt.y)
        throw OptionError("--slice " + std::to_string(opt.x) + "," + std::to_string(opt.y) +
                          ": two different parameter indices in [0, " + std::to_string(d - 1) + "] expected");
    if (opt.at.size() != d) throw OptionError("--at: " + std::to_string(d) + " values expected");
    if (opt.pixels < 2) throw OptionError("--pixels = " + std::to_string(opt.pixels) + ": must be >= 2");
    const int n = opt.pixels;
    std::vector<int> region(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), -1);
    std::vector<double> u(region.size(), 0);
    Eigen::VectorXd th = opt.at;
    SliceStats st;
    std::set<int> regions;
    std::set<std::pair<double, std::vector<double>>> laws;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            th(opt.x) = box.lo(opt.x) + (i + 0.5) * (box.hi(opt.x) - box.lo(opt.x)) / n;
            th(opt.y) = box.lo(opt.y) + (j + 0.5) * (box.hi(opt.y) - box.lo(opt.y)) / n;
            const std::size_t k =
                static_cast<std::size_t>(j) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
            const int r = find_region(
                part, th, {i > 0 ? region[k - 1] : -1, j > 0 ? region[k - static_cast<std::size_t>(n)] : -1});
            region[k] = r;
            if (r < 0) {
                ++st.infeasible;
                continue;
            }
            const CriticalRegion& reg = part.regions[static_cast<std::size_t>(r)];
            u[k] = reg.K0.dot(th) + reg.k0;
            regions.insert(r);
            laws.insert({reg.k0, std::vector<double>(reg.K0.data(), reg.K0.data() + reg.K0.size())});
        }
    st.regions = regions.size();
    st.laws = laws.size();

    AtomicFile data_file(png + ".dat");  // gnuplot's input; removed when done
    const std::string data = data_file.temp_path();
    const std::string data_file_q = gnuplot_file(data);
    {
        std::ostream& f = data_file.out();
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                const std::size_t k =
                    static_cast<std::size_t>(j) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
                const double x = box.lo(opt.x) + (i + 0.5) * (box.hi(opt.x) - box.lo(opt.x)) / n;
                const double y = box.lo(opt.y) + (j + 0.5) * (box.hi(opt.y) - box.lo(opt.y)) / n;
                f << x << ' ' << y << ' ';
                if (region[k] < 0)
                    f << "NaN\n";
                else
                    f << u[k] << '\n';
            }
            f << '\n';
        }
        f << "\n\n";  // index 1: region boundaries (a pixel whose region differs from its left or lower one)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const std::size_t k =
                    static_cast<std::size_t>(j) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
                if ((i > 0 && region[k - 1] != region[k]) ||
                    (j > 0 && region[k - static_cast<std::size_t>(n)] != region[k]))
                    f << box.lo(opt.x) + (i + 0.5) * (box.hi(opt.x) - box.lo(opt.x)) / n << ' '
                      << box.lo(opt.y) + (j + 0.5) * (box.hi(opt.y) - box.lo(opt.y)) / n << '\n';
            }
        f << 2 * box.lo(opt.x) - box.hi(opt.x) << ' ' << 2 * box.lo(opt.y) - box.hi(opt.y)
          << '\n';  // never empty; off the plot
        if (!f.flush()) throw InputError(png + ": cannot write the plot data next to it");
    }
    double lo = opt.u_min, hi = opt.u_max;
    if (!(hi > lo)) {
        lo = 0;
        hi = 0;
        for (std::size_t k = 0; k < u.size(); ++k)
            if (region[k] >= 0) {
                lo = std::min(lo, u[k]);
                hi = std::max(hi, u[k]);
            }
        if (!(hi > lo)) hi = lo + 1;
    }
    std::ostringstream f;
    f << "set title " << gnuplot_quote(opt.title) << " noenhanced\n"
      << "set xlabel " << gnuplot_quote(box.names[static_cast<std::size_t>(opt.x)]) << " noenhanced\n"
      << "set ylabel " << gnuplot_quote(box.names[static_cast<std::size_t>(opt.y)]) << " noenhanced\n"
      << "set cblabel 'u0 (grey: no feasible MPC problem; black: region boundaries)'\n"
      << "set object 1 rectangle from graph 0,0 to graph 1,1 behind fillcolor rgb '#909090' fillstyle solid noborder\n"
      << "set xrange [" << box.lo(opt.x) << ":" << box.hi(opt.x) << "]\nset yrange [" << box.lo(opt.y) << ":"
      << box.hi(opt.y) << "]\n"
      << "set cbrange [" << lo << ":" << hi << "]\n"
      << "set palette defined (0 '#2040c0', 0.5 '#f0f0f0', 1 '#c02020')\n"
      << "plot " << data_file_q
      << " index 0 using 1:2:3 with image notitle, '' index 1 using 1:2 with dots lc "
         "rgb 'black' notitle\n";
    run_gnuplot(f.str(), png, 900, 760);
    return st;
}

SliceOptions default_slice(const LoadedProblem& lp) {
    SliceOptions so;
    so.at = (lp.mpqp.theta_box.lo + lp.mpqp.theta_box.hi) / 2;
    if (!lp.is_crane()) return so;
    so.at(reference_index(lp)) = solve_alpha(release_problem(lp.crane), lp.crane.dx_max).alpha;
    so.u_min = lp.crane.limits.u_min;
    so.u_max = lp.crane.limits.u_max;
    return so;
}

}  // namespace empcc
