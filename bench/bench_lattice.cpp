// Measurement (issue 35): the first-move law of a generated controller as a
// lattice (max-min) of its laws (lookup/lattice.hpp) against the point-location tree the
// pipeline builds, in table bytes (float tables) and worst-case operations per call.
//
//   bench_lattice FILE [--threads N] [--samples N] [--no-reduce] [--time-limit S] [--build-thin R]
//                 [--split-depth D] [--lotbst B1,B2,...]   (LOTBST leaf budgets in operations, default 400,200,100; 0: none)
//
// Exactness is judged at every law region's centre and facet centres and at random samples
// (lookup/lattice.hpp check_lattice) within 1e-6 u_scale; points of regions thinner than
// Tolerances::keep_radius (1e-8) are reported apart and judged against the exact QP
// (reference_qp), since the merged partition overlaps there. --build-thin R leaves regions of
// radius <= R out of the construction (default keep_radius, 1e-8; 0: all regions).
//
// FILE is a crane file (or a generic mpQP file) generated as written (as generate --exact),
// with symmetry where the problem is odd; use a _formulation.json that generate wrote to
// measure a reduced formulation.
#include "core/error.hpp"
#include "engine/coverage_certificate.hpp"
#include "lookup/lattice.hpp"
#include "pipeline/pipeline.hpp"
#include "reference/reference_qp.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

using namespace empcc;

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_lattice FILE [--threads N] [--samples N] [--no-reduce] [--time-limit S] [--build-thin R]\n");
        return 1;
    }
    const std::string file = argv[1];
    int threads = 1;
    std::size_t samples = 20000;
    bool reduce = true;
    std::vector<std::size_t> lotbst_budgets = {400, 200, 100};
    int split_depth = LatticeOptions{}.max_split_depth;
    double time_limit = 600, build_thin = Tolerances{}.keep_radius;
    for (int i = 2; i < argc; ++i) {
        const std::string o = argv[i];
        if (o == "--no-reduce") {
            reduce = false;
        } else if (i + 1 < argc && o == "--threads") {
            threads = std::atoi(argv[++i]);
        } else if (i + 1 < argc && o == "--samples") {
            samples = static_cast<std::size_t>(std::atol(argv[++i]));
        } else if (i + 1 < argc && o == "--lotbst") {
            lotbst_budgets.clear();
            for (std::string v = argv[++i]; !v.empty();) {
                const std::size_t c = v.find(',');
                if (v.substr(0, c) != "0") lotbst_budgets.push_back(static_cast<std::size_t>(std::stoul(v.substr(0, c))));
                v = c == std::string::npos ? "" : v.substr(c + 1);
            }
        } else if (i + 1 < argc && o == "--split-depth") {
            split_depth = std::atoi(argv[++i]);
        } else if (i + 1 < argc && o == "--build-thin") {
            build_thin = std::atof(argv[++i]);
        } else if (i + 1 < argc && o == "--time-limit") {
            time_limit = std::atof(argv[++i]);
        } else {
            std::fprintf(stderr, "bench_lattice: unknown option %s\n", o.c_str());
            return 1;
        }
    }
    const LoadedProblem problem = load_problem(file);
    GenerateOptions go;
    go.partition.threads = threads;
    go.partition.time_limit = time_limit;
    const auto t0 = std::chrono::steady_clock::now();
    const GenerateResult g = generate_controller(problem, go);
    const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Halfspaces K = feasible_set_facets(problem.mpqp, g.partition, threads);
    const std::size_t k_rows = static_cast<std::size_t>(K.G.rows());

    LatticeOptions lo;
    lo.threads = threads;
    lo.reduce_literals = reduce;
    lo.reduce_terms = reduce;
    lo.thin_radius = build_thin;
    const double u_scale = std::max(std::abs(g.info.u_min), std::abs(g.info.u_max));
    const double tol = 1e-6 * u_scale;
    lo.cert_tol = tol;
    lo.max_split_depth = split_depth;
    LatticeStats ls;
    const LatticePWA lat = build_lattice(g.merged, lo, &ls);
    const auto c0 = std::chrono::steady_clock::now();
    const double thin = go.partition.tol.keep_radius;
    const LatticeCheck chk = check_lattice(lat, g.merged, tol, samples, seeds::lattice_check, thin);
    // the thin regions' failing points against the exact QP: lattice and region law
    double thin_lat_qp = 0, thin_law_qp = 0;
    std::size_t thin_qp = 0, thin_qp_fail = 0;
    for (const auto& [x, region] : chk.thin_failed) {
        const QpOutcome q = reference_oracle().solve(problem.mpqp, x);
        if (!q.optimal()) continue;
        const double u = q.solution.U(0);
        const double el = std::abs(lat.eval(g.merged.laws, x) - u);
        ++thin_qp;
        thin_qp_fail += !(el <= tol);
        thin_lat_qp = std::max(thin_lat_qp, el);
        thin_law_qp = std::max(thin_law_qp,
                               std::abs(g.merged.laws[static_cast<std::size_t>(g.merged.regions[static_cast<std::size_t>(region)].law)].at(x) - u));
    }
    const double chk_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    const LatticeBytes lb = lattice_bytes(lat, k_rows);
    const std::size_t d = static_cast<std::size_t>(problem.mpqp.theta_box.lo.size());
    const WorstCase lw = lattice_worst_case(k_rows, lat.laws_used(), lat.terms.size(), lat.entries(), d),
                    tw0 = tree_worst_case(static_cast<std::size_t>(g.tree.depth), d);
    const OpCount lops{lw.laws + lw.plane_tests, lw.comparisons + lw.plane_tests},
        tops{tw0.laws + tw0.plane_tests, tw0.plane_tests};

    std::size_t merged_regions = 0;
    for (const LawRegion& r : g.merged.regions) merged_regions += r.law != g.merged.no_law();

    std::printf("file                 %s\n", file.c_str());
    std::printf("generate             %.1f s (solve %.1f s), mirror axis %d, real float\n", gen_s, g.solve_seconds,
                g.info.mirror_axis);
    std::printf("regions              %zu critical regions, %zu first-move regions (%zu infeasible pieces)\n",
                g.partition.regions.size(), g.first_move.regions.size(), g.infeasible_pieces);
    std::printf("merged regions       %zu with a law\n", merged_regions);
    std::printf("laws                 %zu\n", g.merged.laws.size());
    std::printf("feasible-set rows    %zu\n", k_rows);
    std::printf("tree                 %zu nodes, %zu planes, depth %d\n", g.tree.nodes.size(), g.tree.planes.size(),
                g.tree.depth);
    std::printf("tree table bytes     %zu (planes %zu, nodes %zu, laws %zu, other %zu; %zu-byte indices)\n",
                g.bytes.tables(), g.bytes.planes, g.bytes.nodes, g.bytes.laws, g.bytes.other, g.bytes.index_bytes);
    std::printf("lattice build        %.1f s: %zu pairs, %zu LPs; full lattice %zu terms, %zu entries; "
                "%zu hitting fallbacks (%zu not certified by LP, worst gap %.3g), %zu region splits (%zu pieces "
                "unsplittable, %zu at the depth limit, %zu thin pieces)\n",
                ls.seconds, ls.pairs, ls.lps, ls.full_terms, ls.full_entries, ls.hit_fallbacks, ls.uncertified,
                ls.worst_gap, ls.splits, ls.unsplittable, ls.split_depth_reached, ls.thin_pieces);
    std::printf("lattice terms        %zu\n", lat.terms.size());
    std::printf("lattice entries      %zu (longest term %zu)\n", lat.entries(), [&] {
        std::size_t m = 0;
        for (const auto& t : lat.terms) m = std::max(m, t.size());
        return m;
    }());
    std::printf("lattice bytes        %zu (laws %zu, index %zu, offsets %zu, feasibility %zu, box %zu)\n", lb.total(),
                lb.laws, lb.index, lb.offsets, lb.feasibility, lb.box);
    std::printf("worst-case ops tree  %zu affine (%zu MAC each) + %zu comparisons\n", tops.affine, d, tops.comparisons);
    std::printf("worst-case ops latt. %zu affine (%zu MAC each) + %zu comparisons\n", lops.affine, d,
                lops.comparisons);
    std::printf("exactness            %s: %zu points (centres, facet centres, %zu box samples drawn), %zu above "
                "%.3g (1e-6 u_scale), max |error| %.3g (%.3g u_scale), %.1f s\n",
                chk.failures == 0 ? "passed" : "FAILED", chk.points, samples, chk.failures, tol, chk.max_error,
                chk.max_error / u_scale, chk_s);
    std::printf("thin regions         %zu points in regions of radius <= %.0e, %zu differ from their law by > %.3g "
                "(max %.3g); at %zu of them the exact QP: lattice off by max %.3g (%zu above tol), region law off by "
                "max %.3g\n",
                chk.thin_points, thin, chk.thin_failures, tol, chk.thin_max_error, thin_qp, thin_lat_qp, thin_qp_fail,
                thin_law_qp);
    // The lattice as float tables would evaluate it: each law as K0 (theta - centre) + u0(centre)
    // in float, theta rounded to float, no fused multiply-add; judged with verify's float
    // tolerance, 1e-3 u_scale.
    {
        struct FLaw {
            std::vector<float> K, c;
            float u = 0;
        };
        std::vector<FLaw> fl;
        for (const FirstMoveLaw& l : g.merged.laws) {
            FLaw f;
            for (Eigen::Index k = 0; k < l.K0.size(); ++k) {
                f.K.push_back(static_cast<float>(l.K0(k)));
                f.c.push_back(static_cast<float>(l.center(k)));
            }
            f.u = static_cast<float>(l.at(l.center));
            fl.push_back(f);
        }
        auto feval = [&](const Eigen::VectorXd& x) {
            std::vector<float> v(fl.size());
            for (std::size_t j = 0; j < fl.size(); ++j) {
                volatile float acc = fl[j].u;
                for (std::size_t k = 0; k < fl[j].K.size(); ++k) {
                    const volatile float dx = static_cast<float>(x(static_cast<Eigen::Index>(k))) - fl[j].c[k];
                    const volatile float prod = fl[j].K[k] * dx;
                    acc = acc + prod;
                }
                v[j] = acc;
            }
            float best = -std::numeric_limits<float>::infinity();
            for (const auto& t : lat.terms) {
                float m = std::numeric_limits<float>::infinity();
                for (int j : t) m = std::min(m, v[static_cast<std::size_t>(j)]);
                best = std::max(best, m);
            }
            return static_cast<double>(best);
        };
        const LatticeCheck fc = check_pwa(feval, g.merged, 1e-3 * u_scale, samples, seeds::lattice_check, thin);
        std::printf("float evaluation     %s: %zu points, %zu above %.3g (1e-3 u_scale), max |error| %.3g (%.3g u_scale)\n",
                    fc.failures == 0 ? "passed" : "FAILED", fc.points, fc.failures, 1e-3 * u_scale, fc.max_error,
                    fc.max_error / u_scale);
    }
    // The conjunctive form min_k max_{j in I_k} l_j: the disjunctive lattice of -u0, negated.
    {
        FirstMovePartition neg = g.merged;
        for (FirstMoveLaw& l : neg.laws) {
            l.K0 = -l.K0;
            l.k0 = -l.k0;
        }
        LatticeStats ns;
        const LatticePWA nl = build_lattice(neg, lo, &ns);
        const LatticeCheck nc = check_lattice(nl, neg, tol, samples, seeds::lattice_check, thin);
        const LatticeBytes nb = lattice_bytes(nl, k_rows);
        const OpCount no = lattice_ops(nl);
        std::printf("conjunctive (min-max) %zu terms, %zu entries, %zu bytes; worst %zu affine + %zu comparisons; "
                    "%zu fallbacks (%zu uncertified), %zu splits (%zu thin pieces); exactness %s (%zu above tol, max "
                    "|error| %.3g)\n",
                    nl.terms.size(), nl.entries(), nb.total(), no.affine, no.comparisons, ns.hit_fallbacks,
                    ns.uncertified, ns.splits, ns.thin_pieces, nc.failures == 0 ? "passed" : "FAILED", nc.failures, nc.max_error);
    }
    // LOTBST: the orthogonal tree with lattices in its leaves, at a few leaf budgets
    bool lot_ok = true;
    for (std::size_t budget : lotbst_budgets) {
        LotbstOptions to;
        to.max_leaf_ops = budget;
        to.lattice = lo;
        LotbstStats ts;
        const Lotbst lt = build_lotbst(g.merged, to, &ts);
        const LotbstBytes tb = lotbst_bytes(lt, g.merged.laws.size(), static_cast<int>(d), k_rows);
        const OpCount tw = lotbst_worst_ops(lt, k_rows);
        const LatticeCheck tc =
            check_pwa([&](const Eigen::VectorXd& x) { return lt.eval(g.merged.laws, x); }, g.merged, tol, samples, seeds::lattice_check,
                      thin);
        lot_ok = lot_ok && tc.failures == 0 && ts.uncertified == 0;
        std::printf("lotbst <=%-4zu ops    %.1f s, %zu LPs: %zu nodes, %zu leaves (%zu empty, %zu over budget), depth %d; "
                    "%zu law refs, %zu terms, %zu entries; %zu fallbacks (%zu uncertified, worst gap %.3g)\n",
                    budget, ts.seconds, ts.lps, ts.nodes, ts.leaves, ts.empty_leaves, ts.over_budget_leaves, ts.depth,
                    ts.law_refs, ts.terms, ts.entries, ts.hit_fallbacks, ts.uncertified, ts.worst_gap);
        std::printf("                     bytes %zu (laws %zu, nodes %zu, leaves %zu, law maps %zu, offsets %zu, index %zu, "
                    "feasibility %zu, box %zu); worst case <= %zu affine + %zu comparisons; exactness %s (%zu "
                    "points, %zu above tol, max |error| %.3g)\n",
                    tb.total(), tb.laws, tb.nodes, tb.leaves, tb.law_maps, tb.offsets, tb.index, tb.feasibility, tb.box,
                    tw.affine, tw.comparisons, tc.failures == 0 ? "passed" : "FAILED", tc.points, tc.failures,
                    tc.max_error);
    }
    if (chk.failures != 0 && chk.worst_region >= 0) {
        const Eigen::VectorXd& x = chk.worst_theta;
        const LawRegion& wr = g.merged.regions[static_cast<std::size_t>(chk.worst_region)];
        std::printf("worst point          region %d (law %d, radius %.3g), theta", chk.worst_region, wr.law, wr.radius);
        for (Eigen::Index k = 0; k < x.size(); ++k) std::printf(" %.9g", x(k));
        std::printf(": lattice %.9g, law %.9g\n", lat.eval(g.merged.laws, x),
                    g.merged.laws[static_cast<std::size_t>(wr.law)].at(x));
        for (std::size_t i = 0; i < g.merged.regions.size(); ++i) {
            const LawRegion& r = g.merged.regions[i];
            const double out = (r.G * x - r.w).maxCoeff();
            if (out > 1e-6 || r.law == g.merged.no_law()) continue;
            std::printf("  region %zu law %d radius %.3g: outside by %.3g, law there %.9g\n", i, r.law, r.radius, out,
                        g.merged.laws[static_cast<std::size_t>(r.law)].at(x));
        }
    }
    return chk.failures == 0 && thin_qp_fail == 0 && lot_ok ? 0 : 3;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_lattice: %s\n", e.what());
    return 3;
}
