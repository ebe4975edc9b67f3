// bench_lp: which LP library for the per-region LPs of the mpQP enumerator?
//
// Builds real candidate critical regions of the crane mpQP (random theta in the box ->
// exact optimal active set -> KKT laws -> H-representation in theta, unit rows) and times,
// per LP library: the Chebyshev-centre LP, redundancy removal by one LP per row ("classic")
// and by Clarkson's method (Chebyshev centre + ray shooting, LPs over the kept rows only),
// plus cddlib's own redundancy removal. Facet sets are compared with an exact reference
// (Clarkson with CGAL, exact LP and exact ray shooting) and disagreements are described.
//
//   bench_lp [--c 5,50] [--regions 200] [--samples 20000/c] [--walk 1000] [--step 1e-9] [--seed 1] [--budget 10]
//            [--solvers a,b] [--reference cdd-gmp] [--details 6]
#include "cdd_native.hpp"
#include "lp.hpp"
#include "redundancy.hpp"
#include "regions.hpp"

#include "crane/crane_file.hpp"
#include "crane/qp.hpp"
#include "support/problems.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>
#include <string>

using namespace empcc;
using namespace empcc::bench;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Args {
    std::vector<int> horizons{5, 50};
    InstanceOptions inst;
    double budget = 10;  // seconds per (solver, method, horizon); the rest of the regions are skipped
    std::vector<std::string> solvers;  // empty: all
    int details = 4;  // disagreements described per (solver, method)
    std::string reference = "cdd-gmp";
    std::string margin_solver = "glpk-dual-warm";  // screens facet margins, exact recheck below 1e-6
};

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        auto val = [&]() -> std::string {
            if (i + 1 >= argc) throw std::runtime_error("missing value after " + k);
            return argv[++i];
        };
        if (k == "--c") {
            a.horizons.clear();
            for (const auto& s : split(val())) a.horizons.push_back(std::stoi(s));
        } else if (k == "--regions")
            a.inst.regions = std::stoi(val());
        else if (k == "--samples")
            a.inst.samples = std::stoi(val());
        else if (k == "--walk")
            a.inst.walk = std::stoi(val());
        else if (k == "--step")
            a.inst.step = std::stod(val());
        else if (k == "--seed")
            a.inst.seed = static_cast<unsigned>(std::stoul(val()));
        else if (k == "--budget")
            a.budget = std::stod(val());
        else if (k == "--solvers")
            a.solvers = split(val());
        else if (k == "--details")
            a.details = std::stoi(val());
        else if (k == "--reference")
            a.reference = val();
        else
            throw std::runtime_error("unknown option " + k);
    }
    return a;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

// Row i's class of (nearly) identical rows: the smallest index describing the same hyperplane.
std::vector<int> twin_classes(const Region& reg) {
    const int m = static_cast<int>(reg.A.rows());
    std::vector<int> cls(static_cast<size_t>(m));
    for (int i = 0; i < m; ++i) {
        cls[i] = i;
        for (int k = 0; k < i; ++k)
            if ((reg.A.row(k) - reg.A.row(i)).cwiseAbs().maxCoeff() <= 1e-12 &&
                std::abs(reg.b(k) - reg.b(i)) <= 1e-12) {
                cls[i] = cls[k];
                break;
            }
    }
    return cls;
}

// Per region: the exact reference and what describes its facets.
struct Reference {
    Chebyshev cheb;
    FacetResult facets;
    std::vector<int> cls;
};

// How far row k sticks out of the polytope of the other reference facets (exact LP):
// > 0 for a facet, 0 for a row that touches it, < 0 for a row that clears it.
double margin_of(LpSolver& lp, const Region& reg, const std::vector<int>& facets, int k) {
    lp.load(reg.A, reg.b);
    for (int i = 0; i < reg.A.rows(); ++i) lp.set_row(i, false, reg.b(i));
    for (int f : facets)
        if (f != k) lp.set_row(f, true, reg.b(f));
    lp.set_row(k, true, reg.b(k) + 1);
    const LpAnswer a = lp.maximize(reg.A.row(k).transpose(), reg.b(k));
    return a.status == LpAnswer::Optimal ? a.value - reg.b(k) : NAN;
}

// Largest |cos| between row k and another reference facet (near-parallel rows are close to 1).
double max_cos(const Region& reg, const std::vector<int>& facets, int k) {
    double best = 0;
    for (int f : facets)
        if (f != k) best = std::max(best, std::abs(reg.A.row(k).dot(reg.A.row(f))));
    return best;
}

struct Agreement {
    int regions = 0, differ = 0, differ_mod_twins = 0, missing = 0, extra = 0, failed = 0;
    std::vector<std::string> notes;
};

void compare(const Region& reg, const Reference& ref, const FacetResult& got, LpSolver& exact_lp, int index,
             int details, Agreement& ag) {
    ++ag.regions;
    if (!got.ok) ++ag.failed;
    if (got.facets == ref.facets.facets) return;
    ++ag.differ;
    std::set<int> a, b;
    for (int f : ref.facets.facets) a.insert(ref.cls[f]);
    for (int f : got.facets) b.insert(ref.cls[f]);
    if (a == b) return;
    ++ag.differ_mod_twins;
    auto note = [&](int row, bool missing) {
        if (static_cast<int>(ag.notes.size()) >= details) return;
        char buf[256];
        const double mg = margin_of(exact_lp, reg, ref.facets.facets, row);
        std::snprintf(buf, sizeof buf, "region %3d r=%.1e facets %zu/%zu: %s %-24s margin %8.1e, 1-max|cos| %.1e",
                      index, ref.cheb.radius, got.facets.size(), ref.facets.facets.size(),
                      missing ? "missing" : "extra  ", reg.names[row].c_str(), mg,
                      1 - max_cos(reg, ref.facets.facets, row));
        ag.notes.push_back(buf);
    };
    for (int f : ref.facets.facets)
        if (!b.count(ref.cls[f])) ++ag.missing, note(f, true);
    for (int f : got.facets)
        if (!a.count(ref.cls[f])) ++ag.extra, note(f, false);
}

std::string agreement_cell(const Agreement& ag) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%d/%d (-%d +%d)%s", ag.differ_mod_twins, ag.regions, ag.missing, ag.extra,
                  ag.failed ? (" fail " + std::to_string(ag.failed)).c_str() : "");
    return buf;
}

// Time and counts of one (solver, method) over the regions it got through within the budget.
struct Timed {
    int done = 0;
    double seconds = 0;
    long lps = 0;
    long screened = 0;
    long near = 0;
    double per_region_ms() const { return done ? 1e3 * seconds / done : NAN; }
    double lps_per_region() const { return done ? static_cast<double>(lps) / done : NAN; }
};

void run_horizon(int c, const Args& args, const std::vector<SolverFactory>& solvers) {
    const CraneProblem pb = test::paper_crane(c);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    auto find = [&](const std::string& name) -> const SolverFactory* {
        for (const auto& f : solvers)
            if (f.name == name) return &f;
        return nullptr;
    };
    const SolverFactory* margin_factory = find(args.margin_solver);
    std::unique_ptr<LpSolver> margin_lp = margin_factory ? margin_factory->make() : nullptr;
    InstanceStats st;
    const auto t_inst = Clock::now();
    InstanceOptions inst = args.inst;
    if (inst.samples <= 0) inst.samples = 20000 / c;  // the reference QP costs ~ c^2
    const std::vector<Region> regions = sample_regions(qp, inst, margin_lp.get(), st);
    const double inst_s = seconds_since(t_inst);
    std::vector<double> nrows;
    int zero_rows = 0;
    for (const auto& r : regions) nrows.push_back(static_cast<double>(r.A.rows())), zero_rows += r.zero_rows;
    int walked = 0;
    for (const auto& r : regions) walked += r.from_walk ? 1 : 0;
    std::printf(
        "\n== crane c = %d, p = %d: QP %d vars x %d rows; %d random theta (seed %u): %d distinct active sets;"
        " %d more across facets (step %.0e); %d regions taken at random (%d sampled, %d walked); %.1f s\n",
        c, pb.mpc.p, qp.n_vars(), qp.n_rows(), st.samples, args.inst.seed, st.distinct, st.walked, args.inst.step,
        st.regions, st.regions - walked, walked, inst_s);
    std::printf("   infeasible samples (QP without feasible point): %d\n", st.infeasible);
    std::printf("   rows per region: median %.0f (min %.0f, max %.0f); constant rows dropped: %d\n",
                quantile(nrows, 0.5), quantile(nrows, 0), quantile(nrows, 1), zero_rows);
    std::printf(
        "   active sets: max |W| = %d; %d samples with |W| > n or dependent rows (reduced greedily,"
        " largest multipliers first)\n",
        st.max_active, st.licq_failures);
    std::printf("   KKT law at the sample vs reference QP: max |U - U_ref| = %.1e; max violation of own region %.1e\n",
                st.max_law_error, st.max_violation);

    // Exact reference: Chebyshev and Clarkson with exact LP and exact ray shooting.
    const SolverFactory* ref_factory = find(args.reference);
    if (!ref_factory || !ref_factory->exact)
        throw std::runtime_error("exact reference solver " + args.reference + " not available");
    std::unique_ptr<LpSolver> ref_lp = ref_factory->make();
    if (!margin_lp) margin_lp = ref_factory->make();
    std::vector<Reference> ref(regions.size());
    std::vector<double> radii, radii_walk, nfacets, margins;
    int lowdim = 0, ref_ties = 0;
    const auto t_ref = Clock::now();
    for (size_t i = 0; i < regions.size(); ++i) {
        ref[i].cheb = chebyshev(*ref_lp, regions[i]);
        ref[i].cls = twin_classes(regions[i]);
        if (!ref[i].cheb.ok || !ref[i].cheb.positive) {
            ++lowdim;
            continue;
        }
        (regions[i].from_walk ? radii_walk : radii).push_back(ref[i].cheb.radius);
        ref[i].facets = facets_clarkson(*ref_lp, regions[i], ref[i].cheb.centre);
        ref_ties += ref[i].facets.ties;
        nfacets.push_back(static_cast<double>(ref[i].facets.facets.size()));
        for (int f : ref[i].facets.facets) {
            double mg = margin_of(*margin_lp, regions[i], ref[i].facets.facets, f);
            if (!(mg >= 1e-6)) mg = margin_of(*ref_lp, regions[i], ref[i].facets.facets, f);
            margins.push_back(mg);
        }
    }
    const double ref_s = seconds_since(t_ref);
    auto count_below = [](const std::vector<double>& v, double x) {
        return std::count_if(v.begin(), v.end(), [x](double y) { return y < x; });
    };
    std::printf(
        "   reference (%s: exact Chebyshev, exact Clarkson with exact ray shooting, facet margins) in %.1f s;"
        " not full-dimensional: %d; ray ties: %d\n",
        args.reference.c_str(), ref_s, lowdim, ref_ties);
    for (const auto* r : {&radii, &radii_walk})
        std::printf(
            "   Chebyshev radius (exact), %s regions: median %.2e, quartile %.2e, min %.2e; below 1e-5: %ld,"
            " below 1e-8: %ld of %zu\n",
            r == &radii ? "sampled" : "walked ", quantile(*r, 0.5), quantile(*r, 0.25), quantile(*r, 0),
            count_below(*r, 1e-5), count_below(*r, 1e-8), r->size());
    std::printf(
        "   facets per region: median %.0f, max %.0f; facet margins (how far a facet sticks out): min %.1e;"
        " below 1e-6: %ld, 1e-8: %ld, 1e-10: %ld of %zu\n",
        quantile(nfacets, 0.5), quantile(nfacets, 1), quantile(margins, 0), count_below(margins, 1e-6),
        count_below(margins, 1e-8), count_below(margins, 1e-10), margins.size());

    std::printf("\n   %-20s %8s %7s |%8s %4s %4s %-17s|%8s %4s %4s %-17s|%8s %4s %4s %4s %4s %-17s\n", "solver",
                "cheb us", "dr max", "classic", "LPs", "done", "disagree", "clarkson", "LPs", "done", "disagree",
                "clk+box", "LPs", "scr", "near", "done", "disagree");
    std::vector<std::string> notes;
    for (const auto& f : solvers) {
        if (!args.solvers.empty() && std::find(args.solvers.begin(), args.solvers.end(), f.name) == args.solvers.end())
            continue;
        std::unique_ptr<LpSolver> lp = f.make();
        // Chebyshev: repeat passes over all regions for a stable per-LP time.
        std::vector<Chebyshev> cheb(regions.size());
        long cheb_lps = 0;
        const auto t0 = Clock::now();
        do {
            for (size_t i = 0; i < regions.size(); ++i) cheb[i] = chebyshev(*lp, regions[i]), ++cheb_lps;
        } while (seconds_since(t0) < 0.3 && cheb_lps < 50 * static_cast<long>(regions.size()));
        const double cheb_us = 1e6 * seconds_since(t0) / static_cast<double>(cheb_lps);
        double dr = 0;
        int sign_mismatch = 0;
        for (size_t i = 0; i < regions.size(); ++i) {
            if (!cheb[i].ok) {
                ++sign_mismatch;
                continue;
            }
            if (cheb[i].positive != ref[i].cheb.positive) ++sign_mismatch;
            dr = std::max(dr, std::abs(cheb[i].radius - ref[i].cheb.radius));
        }

        // mode 0: classic, 1: Clarkson, 2: Clarkson after the bounding-box screen
        auto run = [&](int mode, Timed& tm, Agreement& ag) {
            const auto start = Clock::now();
            for (size_t i = 0; i < regions.size() && seconds_since(start) < args.budget; ++i) {
                if (!ref[i].cheb.positive) continue;
                const auto t1 = Clock::now();
                FacetResult res;
                if (mode > 0) {
                    const Chebyshev ch = chebyshev(*lp, regions[i]);
                    res = ch.ok && ch.positive ? facets_clarkson(*lp, regions[i], ch.centre, mode == 2)
                                               : FacetResult{false, {}, 0, 0, 0};
                    res.lps += 1;
                } else {
                    res = facets_classic(*lp, regions[i]);
                }
                tm.seconds += seconds_since(t1);
                tm.lps += res.lps;
                tm.screened += res.screened;
                tm.near += res.near;
                ++tm.done;
                compare(regions[i], ref[i], res, *ref_lp, static_cast<int>(i), args.details, ag);
            }
        };
        Timed classic, clark, screened;
        Agreement ag_classic, ag_clark, ag_screened;
        run(0, classic, ag_classic);
        run(1, clark, ag_clark);
        run(2, screened, ag_screened);
        std::printf(
            "   %-20s %8.1f %7.0e |%8.2f %4.0f %4d %-17s|%8.2f %4.0f %4d %-17s|%8.2f %4.0f %4.0f %4.2f %4d %-17s%s\n",
            f.name.c_str(), cheb_us, dr, classic.per_region_ms(), classic.lps_per_region(), classic.done,
            agreement_cell(ag_classic).c_str(), clark.per_region_ms(), clark.lps_per_region(), clark.done,
            agreement_cell(ag_clark).c_str(), screened.per_region_ms(), screened.lps_per_region(),
            screened.done ? static_cast<double>(screened.screened) / screened.done : NAN,
            screened.done ? static_cast<double>(screened.near) / screened.done : NAN, screened.done,
            agreement_cell(ag_screened).c_str(),
            sign_mismatch ? (" radius>0 wrong: " + std::to_string(sign_mismatch)).c_str() : "");
        for (const auto& [why, count] : lp->failures)
            std::printf("   %20s LPs not optimal: %ld x %s\n", "", count, why.c_str());
        std::fflush(stdout);
        for (const auto& n : ag_classic.notes) notes.push_back(f.name + " classic:  " + n);
        for (const auto& n : ag_clark.notes) notes.push_back(f.name + " clarkson: " + n);
        for (const auto& n : ag_screened.notes) notes.push_back(f.name + " clk+box:  " + n);
    }

    // cddlib's own redundancy removal (its LPs, its interior point) and its double
    // description, same comparison.
    if (cdd_available()) {
        const std::pair<CddMethod, const char*> methods[] = {{CddMethod::RedundantRows, "RedundantRows"},
                                                             {CddMethod::Shooting, "RedundantRowsViaShooting"},
                                                             {CddMethod::DoubleDescription, "DDMatrix2Poly+incidence"}};
        for (const char* flavour : {"cdd-float", "cdd-gmp"}) {
            if (!args.solvers.empty() &&
                std::find(args.solvers.begin(), args.solvers.end(), flavour) == args.solvers.end())
                continue;
            for (const auto& [method, label] : methods) {
                const std::string name = std::string(flavour) + " " + label;
                Timed tm;
                Agreement ag;
                const auto start = Clock::now();
                for (size_t i = 0; i < regions.size() && seconds_since(start) < args.budget; ++i) {
                    if (!ref[i].cheb.positive) continue;
                    const auto t1 = Clock::now();
                    FacetResult res;
                    res.facets = cdd_native_facets(regions[i].A, regions[i].b, std::string(flavour) == "cdd-gmp",
                                                   method, res.ok);
                    tm.seconds += seconds_since(t1);
                    ++tm.done;
                    compare(regions[i], ref[i], res, *ref_lp, static_cast<int>(i), args.details, ag);
                }
                std::printf("   %-42s %9.2f ms/region, %3d regions, disagree %s\n", name.c_str(), tm.per_region_ms(),
                            tm.done, agreement_cell(ag).c_str());
                std::fflush(stdout);
                for (const auto& n : ag.notes) notes.push_back(name + ": " + n);
            }
        }
    }
    if (!notes.empty()) {
        std::printf("\n   disagreements with the exact reference (first %d per solver and method):\n", args.details);
        for (const auto& n : notes) std::printf("   %s\n", n.c_str());
    }
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Args args = parse(argc, argv);
        const std::vector<SolverFactory> solvers = available_solvers();
        std::printf(
            "bench_lp: per-region LPs of the crane mpQP. Columns: cheb us = microseconds per Chebyshev LP;\n"
            "dr max = largest |radius - exact radius|; classic / clarkson = ms per region for full redundancy\n"
            "removal (Clarkson includes its Chebyshev LP); clk+box = Clarkson after discarding the rows that the\n"
            "region's bounding box (8 LPs) satisfies, scr = rows so discarded, near = LP decisions per region\n"
            "within 1e-6 of the threshold (what an exact re-check would cost); LPs = LPs per region; done =\n"
            "regions run within the %.0f s budget; disagree = regions whose facet set differs from the exact\n"
            "reference modulo identical rows (missing / extra facets in total). Floating solvers decide with\n"
            "tolerance 1e-9.\n",
            args.budget);
        for (int c : args.horizons) run_horizon(c, args, solvers);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_lp: %s\n", e.what());
        return 1;
    }
    return 0;
}
