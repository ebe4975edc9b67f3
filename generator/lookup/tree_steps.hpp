// Internal to lookup/tree*.cpp: the steps of the tree's construction. A cell is the
// parameter box cut by the planes on its path; its members are the regions with a part there
// thick enough to keep (each with a ball inside that part), its thin parts those with a
// thinner one. CellGeometry answers questions about a region's part in a cell, SplitChooser
// picks the plane that splits a cell and assigns the members to its sides, LeafRules decides
// whether one law serves a cell. tree.cpp puts them together (Builder).
#pragma once
#include "lookup/tree.hpp"
#include "numerics/hyperplane.hpp"
#include "numerics/lp.hpp"

#include <map>
#include <optional>
#include <vector>

namespace empcc::tree_steps {

using Path = std::vector<Hyperplane>;

// A region meeting the current cell, with a ball inside its part there.
struct Member {
    int region;
    Eigen::VectorXd inside;  // centre
    double radius = 0;
    bool thin = false;  // a thin part promoted to a member (see LeafRules::unserved)
};
using Members = std::vector<Member>;
// Regions whose part in the cell is thinner than keep_radius (no ball: their parts only
// matter where the law serving a leaf is not theirs, see LeafRules::unserved). Sorted.
using Thin = std::vector<int>;

void sort_by_region(Members& R);

// Tree planes stored once: a plane within tol.plane_share of a stored one (the same
// orientation) gets its index, others are appended.
class PlaneStore {
  public:
    explicit PlaneStore(const Tolerances& tol) : ids_(tol.plane_key, tol.plane_share) {}
    int index(std::vector<Hyperplane>& planes, const Hyperplane& h);

  private:
    hyperplane::Index<int> ids_;
};

// The partition's regions as the tree sees them: points whose hull holds each, which facets
// are law boundaries, and LPs over a region's part in a cell.
class CellGeometry {
  public:
    CellGeometry(const FirstMovePartition& p, const TreeOptions& opt);

    const FirstMovePartition& partition() const { return p_; }
    const LawRegion& region(int r) const { return p_.regions[static_cast<std::size_t>(r)]; }
    int law_of(int r) const { return region(r).law; }
    int law_of(const Member& m) const { return law_of(m.region); }
    const FirstMoveLaw& law(int l) const { return p_.laws[static_cast<std::size_t>(l)]; }
    int no_law() const { return p_.no_law(); }
    // Points whose convex hull contains region r (columns; none if nothing of it is in the box).
    const Eigen::MatrixXd& hull(int r) const { return hulls_[static_cast<std::size_t>(r)]; }
    // Facet i of region r separates it from another law or from nothing (see mark_law_boundaries).
    bool law_boundary(int r, Eigen::Index i) const {
        return law_boundary_[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)];
    }
    // The members of the whole box: every region with hull points, with its Chebyshev ball.
    Members all_members() const;

    // law l minus the law of region r, as an affine function.
    FirstMoveLaw difference(const FirstMoveLaw& l, int r) const;
    // max c (theta - origin) over region r n {path} (GLPK's "empty" trusted if trust_empty).
    lp::Result maximize_in_cell(int r, const Path& path, const Eigen::VectorXd& c, const Eigen::VectorXd& origin,
                                bool trust_empty = false) const;
    // Inradius of region r n {path} (n {h} if given) and its centre; -1 if empty.
    double thickness(int r, const Path& path, const std::optional<Hyperplane>& h, Eigen::VectorXd& centre) const;

  private:
    Eigen::MatrixXd hull_points(const LawRegion& r) const;
    Eigen::MatrixXd bounding_box_corners(const LawRegion& r) const;
    bool outside_box(const LawRegion& r) const;
    void mark_law_boundaries();

    const FirstMovePartition& p_;
    const Tolerances& tol_;
    lp::Bounds bounds_;  // the parameter box: the runtime clamps theta into it, so cells end there
    std::vector<Eigen::MatrixXd> hulls_;  // per region, see hull_points
    std::vector<std::vector<char>> law_boundary_;  // per region and facet, see mark_law_boundaries
};

// A candidate split plane and the members on each side of it.
struct Split {
    Hyperplane h;
    std::size_t worst = 0, straddling = 0;  // estimated score (see SplitChooser::score)
    Members left, right, both;  // by hull points (then left, right as assigned)
    Thin thin_left, thin_right;  // straddlers' parts thinner than keep_radius
};

class SplitChooser {
  public:
    SplitChooser(const CellGeometry& g, const TreeOptions& opt) : g_(g), opt_(opt) {}

    // The best plane that, with straddlers assigned, leaves members on both sides and fewer
    // than all on at least one; false if there is none.
    bool choose(const Path& path, const Members& R, Split& best) const;
    // The thin parts T of the cell on each side of s's plane, added to the straddlers' ones.
    void split_thin(const Thin& T, Split& s) const;

  private:
    std::vector<Split> candidates(const Path& path, const Members& R, std::size_t count,
                                  bool law_boundaries_only) const;
    bool cuts_the_cell(const Hyperplane& h, const Members& R) const;
    bool pick_exact(const Path& path, const Members& R, std::vector<Split>& cands, Split& best) const;
    void classify(const Members& R, Split& s) const;
    std::size_t score(std::size_t left, std::size_t right) const;
    std::size_t distinct_laws(const Members& side, const Members* more = nullptr) const;
    double keep_above(const Member& m) const;
    bool assign(const Path& path, const Members& R, Split& s) const;
    void assign_straddler(const Path& path, const Member& m, const Hyperplane& h, Members& side, Thin& thin) const;
    bool cap_ball(const Member& m, const Hyperplane& h, Member& part) const;

    const CellGeometry& g_;
    const TreeOptions& opt_;
};

// Why a cell is a leaf of one law.
enum class Leaf { one_law, clipped, agreeing };

class LeafRules {
  public:
    LeafRules(const CellGeometry& g, const TreeOptions& opt);

    // The law a leaf would serve the cell with (-1: the cell must be split), and why (for
    // agreeing laws, gap: their largest difference).
    int leaf_law(const Path& path, const Members& R, Leaf& kind, double& gap) const;
    // The thin parts of T that law l does not serve, as members (removed from T).
    Members unserved(int l, const Path& path, Thin& T) const;
    // The leaf code of a cell no plane splits.
    int forced_leaf(const Path& path, const Members& R) const;

  private:
    double bound_of(int sat) const { return sat > 0 ? opt_.u_max : opt_.u_min; }
    int saturation(int l) const;
    bool beyond_at_hull(const FirstMoveLaw& L, int r, int sat) const;
    bool beyond_in_cell(const FirstMoveLaw& L, int t, const Path& path, const Eigen::VectorXd& origin, int sat) const;
    int free_law_of(const Members& R) const;
    int clipped_law(const Path& path, const Members& R) const;
    int agreeing_law(const Path& path, const Members& R, double& gap) const;
    bool serves_all(int l, const Path& path, const Members& R, double& gap) const;
    bool serves_member(const FirstMoveLaw& L, const Path& path, const Member& m, double& worst) const;
    bool serves_part(int l, int t, const Path& path) const;
    bool serves_at_hull(const FirstMoveLaw& A, const FirstMoveLaw& B, int t) const;
    bool serves_by_lp(const FirstMoveLaw& A, const FirstMoveLaw& B, int t, const Path& path) const;

    const CellGeometry& g_;
    const TreeOptions& opt_;
    double law_tol_;
    Eigen::VectorXd zero_;  // the origin of theta
};

}  // namespace empcc::tree_steps
