// Octree self-gravity: see tree_gravity.hpp for the method (docs/physics.md §4).
#include "gravity/tree_gravity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace arena::gravity {

namespace {

constexpr int kMortonBits = 21;  // bits per axis; 63-bit keys

// Spreads the low 21 bits of v so that bit k moves to bit 3k.
constexpr std::uint64_t spread_bits(std::uint64_t v) {
  std::uint64_t x = v & 0x1fffffULL;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

// Octant digit of a key at tree level `level` (0 = the root's children).
inline unsigned digit(std::uint64_t key, int level) {
  return static_cast<unsigned>((key >> (3 * (kMortonBits - 1 - level))) & 7U);
}

inline double sq(double v) { return v * v; }

// Squared distance from a point to an axis-aligned box (0 inside).
inline double point_box_dist2(double x, double y, double z, const double* lo, const double* hi) {
  const double dx = std::max({lo[0] - x, 0.0, x - hi[0]});
  const double dy = std::max({lo[1] - y, 0.0, y - hi[1]});
  const double dz = std::max({lo[2] - z, 0.0, z - hi[2]});
  return dx * dx + dy * dy + dz * dz;
}

// Squared distance between two axis-aligned boxes (0 if they overlap).
inline double box_box_dist2(const double* alo, const double* ahi, const double* blo, const double* bhi) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) d2 += sq(std::max({alo[k] - bhi[k], 0.0, blo[k] - ahi[k]}));
  return d2;
}

// Targets are evaluated in blocks of kLanes (padded), vectorised over the block, with the
// accumulators held in registers while the interaction list streams past. Every lane runs the same
// instructions, so a target's result does not depend on its lane or on the other targets.
constexpr std::size_t kLanes = 8;

// Doubles per node in the multipole array read by the evaluation (TreeGravity::mpole_).
constexpr std::size_t kMultipoleStride = 10;

}  // namespace

// Per-thread interaction lists of one group walk: accepted nodes by index (their moments are read
// from the tree's multipole array), particles by ranges of the sorted arrays (adjacent leaves
// merged), so the walk writes one entry per node or leaf instead of copying its data.
struct TreeGravity::Scratch {
  std::vector<std::uint32_t> nodes;
  // ranges [b, e) that may lie within H_g of a target (softened, self-pair masked)
  std::vector<std::uint32_t> near_b, near_e;
  // ranges at least H_g from every target (Newtonian)
  std::vector<std::uint32_t> far_b, far_e;

  void clear() {
    for (auto* v : {&nodes, &near_b, &near_e, &far_b, &far_e}) v->clear();
  }
  static void add_range(std::vector<std::uint32_t>& vb, std::vector<std::uint32_t>& ve, std::uint32_t b,
                        std::uint32_t e) {
    if (!ve.empty() && ve.back() == b)
      ve.back() = e;
    else {
      vb.push_back(b);
      ve.push_back(e);
    }
  }
  static std::size_t count(const std::vector<std::uint32_t>& vb, const std::vector<std::uint32_t>& ve) {
    std::size_t c = 0;
    for (std::size_t k = 0; k < vb.size(); ++k) c += ve[k] - vb[k];
    return c;
  }
};

// Sorted particle data and multipoles that the evaluation reads.
struct SourceArrays {
  const double *sx, *sy, *sz, *sm;
  const double* mpole;  // per node: cx, cy, cz, m, qxx, qxy, qxz, qyy, qyz, qzz
};

namespace {

// Sums the interaction lists onto kLanes targets (PHYSICS §4 pair formulas for the particles;
// Newtonian monopole + quadrupole for the nodes). Accumulators exclude G.
void evaluate_block(const TreeGravity::Scratch& s, const SourceArrays& src, const double* __restrict tx,
                    const double* __restrict ty, const double* __restrict tz, const double* __restrict tid,
                    double* __restrict oax, double* __restrict oay, double* __restrict oaz, double* __restrict oph,
                    double H2, double H_inv, double H_inv3) {
  alignas(64) double ax[kLanes] = {}, ay[kLanes] = {}, az[kLanes] = {}, ph[kLanes] = {};
  alignas(64) double x[kLanes], y[kLanes], z[kLanes], id[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l) {
    x[l] = tx[l];
    y[l] = ty[l];
    z[l] = tz[l];
    id[l] = tid[l];
  }
  const std::size_t nm = s.nodes.size();
  const std::uint32_t* __restrict nodes = s.nodes.data();
  for (std::size_t j = 0; j < nm; ++j) {
    const double* __restrict mq = src.mpole + kMultipoleStride * nodes[j];
    const double cx = mq[0], cy = mq[1], cz = mq[2], m = mq[3];
    const double qxx = mq[4], qxy = mq[5], qxz = mq[6], qyy = mq[7], qyz = mq[8], qzz = mq[9];
#pragma omp simd
    for (std::size_t l = 0; l < kLanes; ++l) {
      const double rx = x[l] - cx, ry = y[l] - cy, rz = z[l] - cz;
      const double di = 1.0 / std::sqrt(rx * rx + ry * ry + rz * rz);
      const double di2 = di * di;
      const double di3 = di * di2;
      const double di5 = di3 * di2;
      const double qrx = qxx * rx + qxy * ry + qxz * rz;
      const double qry = qxy * rx + qyy * ry + qyz * rz;
      const double qrz = qxz * rx + qyz * ry + qzz * rz;
      const double rqr = rx * qrx + ry * qry + rz * qrz;
      // phi = -(M/d + (1/2) R.Q.R / d^5);  a = -M R/d^3 + Q R/d^5 - (5/2)(R.Q.R) R/d^7
      ph[l] -= m * di + 0.5 * rqr * di5;
      const double c = m * di3 + 2.5 * rqr * di5 * di2;
      ax[l] += di5 * qrx - c * rx;
      ay[l] += di5 * qry - c * ry;
      az[l] += di5 * qrz - c * rz;
    }
  }
  const double* __restrict sx = src.sx;
  const double* __restrict sy = src.sy;
  const double* __restrict sz = src.sz;
  const double* __restrict sm = src.sm;
  for (std::size_t k = 0; k < s.near_b.size(); ++k)
    for (std::uint32_t j = s.near_b[k]; j < s.near_e[k]; ++j) {
      const double xj = sx[j], yj = sy[j], zj = sz[j], mj = sm[j], ij = static_cast<double>(j);
      // The self-pair (same sorted index) gets r2 = 1 and zero mass so that it stays finite and
      // contributes nothing; an exactly coincident pair (with H_g > 0) has u = 0 and dx = 0.
#pragma omp simd
      for (std::size_t l = 0; l < kLanes; ++l) {
        const double dx = x[l] - xj, dy = y[l] - yj, dz = z[l] - zj;
        const bool self = id[l] == ij;
        const double mm = self ? 0.0 : mj;
        const double r2 = self ? 1.0 : dx * dx + dy * dy + dz * dz;
        const double r = std::sqrt(r2);
        const double ir = 1.0 / r;
        const double u = r * H_inv;
        const bool inside = r2 < H2;
        const double phi = inside ? H_inv * kernel_potential(u) : -ir;
        const double f = inside ? H_inv3 * kernel_force(u) : ir * ir * ir;
        const double mf = mm * f;
        ph[l] += mm * phi;
        ax[l] -= mf * dx;
        ay[l] -= mf * dy;
        az[l] -= mf * dz;
      }
    }
  // Particles beyond the softening support of every target: the r >= H_g branch of the pair formula
  // alone (a third of the arithmetic of the softened loop above).
  for (std::size_t k = 0; k < s.far_b.size(); ++k)
    for (std::uint32_t j = s.far_b[k]; j < s.far_e[k]; ++j) {
      const double xj = sx[j], yj = sy[j], zj = sz[j], mj = sm[j];
#pragma omp simd
      for (std::size_t l = 0; l < kLanes; ++l) {
        const double dx = x[l] - xj, dy = y[l] - yj, dz = z[l] - zj;
        const double ir = 1.0 / std::sqrt(dx * dx + dy * dy + dz * dz);
        const double mf = mj * (ir * ir * ir);
        ph[l] -= mj * ir;
        ax[l] -= mf * dx;
        ay[l] -= mf * dy;
        az[l] -= mf * dz;
      }
    }
  for (std::size_t l = 0; l < kLanes; ++l) {
    oax[l] = ax[l];
    oay[l] = ay[l];
    oaz[l] = az[l];
    oph[l] = ph[l];
  }
}

}  // namespace

TreeGravity::TreeGravity(GravityParams params) : params_(params), kernel_(params.plummer_softening) {
  if (!(params_.theta >= 0.0 && params_.theta < 1.0))
    throw std::invalid_argument("TreeGravity: theta must be in [0, 1)");
  if (!(params_.theta_max >= 0.0 && params_.theta_max < 1.0))
    throw std::invalid_argument("TreeGravity: theta_max must be in [0, 1)");
  if (!(params_.alpha >= 0.0) || !std::isfinite(params_.alpha))
    throw std::invalid_argument("TreeGravity: alpha must be finite and >= 0");
  if (params_.plummer_softening < 0.0) throw std::invalid_argument("TreeGravity: plummer_softening must be >= 0");
  if (params_.leaf_size < 1 || params_.group_size < 1 || params_.min_multipole_count < 1)
    throw std::invalid_argument("TreeGravity: leaf_size, group_size, min_multipole_count >= 1");
}

void TreeGravity::build(std::span<const Vec3> pos, std::span<const double> mass) {
  if (mass.size() != pos.size()) throw std::invalid_argument("TreeGravity::build: pos and mass sizes differ");
  if (pos.size() >= std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("TreeGravity::build: too many particles");
  n_ = pos.size();
  keys_.clear();
  perm_.clear();
  rank_.clear();
  nodes_.clear();
  groups_.clear();
  group_of_.clear();
  max_group_count_ = 0;
  radius_sum_ = build_radius_sum_ = 0;
  if (n_ == 0) {
    load_sorted(pos, mass);
    return;
  }

  double lo[3] = {pos[0].x, pos[0].y, pos[0].z}, hi[3] = {lo[0], lo[1], lo[2]};
  for (const Vec3& p : pos) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument("TreeGravity::build: non-finite position");
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  double side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (!(side > 0)) side = 1.0;
  const double cells = static_cast<double>(1ULL << kMortonBits);
  const double scale = cells / (side * (1.0 + 1e-12));
  const std::uint64_t cmax = (1ULL << kMortonBits) - 1;

  std::vector<std::pair<std::uint64_t, std::uint32_t>> kv(n_);
  const std::int64_t n = static_cast<std::int64_t>(n_);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const Vec3& p = pos[static_cast<std::size_t>(i)];
    std::uint64_t c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::min(static_cast<std::uint64_t>((p[k] - lo[k]) * scale), cmax);
    kv[static_cast<std::size_t>(i)] = {(spread_bits(c[0]) << 2) | (spread_bits(c[1]) << 1) | spread_bits(c[2]),
                                       static_cast<std::uint32_t>(i)};
  }
  std::sort(kv.begin(), kv.end());  // ties broken by index: deterministic

  keys_.resize(n_);
  perm_.resize(n_);
  rank_.resize(n_);
  for (std::size_t k = 0; k < n_; ++k) {
    keys_[k] = kv[k].first;
    perm_[k] = kv[k].second;
    rank_[kv[k].second] = static_cast<std::uint32_t>(k);
  }

  nodes_.reserve(2 * n_ / static_cast<std::size_t>(params_.leaf_size) + 16);
  group_of_.resize(n_);
  build_node(0, static_cast<std::uint32_t>(n_), 0, false);
  nodes_.shrink_to_fit();

  load_sorted(pos, mass);
  compute_moments();
  build_radius_sum_ = radius_sum_;
}

std::uint32_t TreeGravity::build_node(std::uint32_t begin, std::uint32_t end, int level, bool in_group) {
  const std::uint32_t count = end - begin;
  bool leaf = count <= static_cast<std::uint32_t>(params_.leaf_size);
  if (!leaf) {
    // Skip levels where every particle falls in the same octant (no single-child nodes).
    while (level < kMortonBits && digit(keys_[begin], level) == digit(keys_[end - 1], level)) ++level;
    if (level >= kMortonBits) leaf = true;  // identical keys: cannot split further
  }
  const auto idx = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back(Node{});
  nodes_[idx].begin = begin;
  nodes_[idx].end = end;
  nodes_[idx].leaf = leaf ? 1U : 0U;

  const auto gsize = static_cast<std::uint32_t>(params_.group_size);
  // A node too large to be grouped with its siblings is its own group if it cannot be split
  // (identical keys) or if it is the root and small.
  const bool own_group = !in_group && (leaf || count <= gsize);
  if (!leaf) {
    // Children of <= group_size particles are merged with their following siblings while the run
    // holds <= group_size; larger children are split further.
    const bool children_in_group = in_group || own_group;
    std::uint32_t run_first = 0, run_begin = begin, run_count = 0;
    std::uint32_t cb = begin;
    while (cb < end) {
      const unsigned d = digit(keys_[cb], level);
      std::uint32_t ce = cb + 1;
      while (ce < end && digit(keys_[ce], level) == d) ++ce;
      const std::uint32_t cc = ce - cb;
      if (children_in_group || cc > gsize) {
        if (run_count > 0) close_group(run_first, run_begin, cb);
        run_count = 0;
        build_node(cb, ce, level + 1, children_in_group);
      } else {
        if (run_count + cc > gsize) {
          close_group(run_first, run_begin, cb);
          run_count = 0;
        }
        if (run_count == 0) {
          run_first = static_cast<std::uint32_t>(nodes_.size());
          run_begin = cb;
        }
        run_count += cc;
        build_node(cb, ce, level + 1, true);
      }
      cb = ce;
    }
    if (run_count > 0) close_group(run_first, run_begin, end);
  }
  if (own_group) close_group(idx, begin, end);
  nodes_[idx].next = static_cast<std::uint32_t>(nodes_.size());
  return idx;
}

// Appends the group of the subtrees from node `first` up to the last node built (particles
// [begin, end)); its box is set by compute_moments().
void TreeGravity::close_group(std::uint32_t first, std::uint32_t begin, std::uint32_t end) {
  const auto gid = static_cast<std::uint32_t>(groups_.size());
  groups_.push_back(Group{first, static_cast<std::uint32_t>(nodes_.size()), begin, end, {}, {}});
  std::fill(group_of_.begin() + begin, group_of_.begin() + end, gid);
  max_group_count_ = std::max<std::size_t>(max_group_count_, end - begin);
}

void TreeGravity::load_sorted(std::span<const Vec3> pos, std::span<const double> mass) {
  sx_.resize(n_);
  sy_.resize(n_);
  sz_.resize(n_);
  sm_.resize(n_);
  const std::int64_t n = static_cast<std::int64_t>(n_);
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < n; ++k) {
    const std::uint32_t i = perm_[static_cast<std::size_t>(k)];
    sx_[static_cast<std::size_t>(k)] = pos[i].x;
    sy_[static_cast<std::size_t>(k)] = pos[i].y;
    sz_[static_cast<std::size_t>(k)] = pos[i].z;
    sm_[static_cast<std::size_t>(k)] = mass[i];
  }
}

void TreeGravity::refit(std::span<const Vec3> pos, std::span<const double> mass) {
  if (pos.size() != n_ || mass.size() != n_)
    throw std::invalid_argument("TreeGravity::refit: size differs from the last build (" + std::to_string(n_) + ")");
  for (const Vec3& p : pos)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument("TreeGravity::refit: non-finite position");
  load_sorted(pos, mass);
  compute_moments();
}

// Bounding boxes, masses, centres of mass and quadrupoles, children before parents (nodes are in
// depth-first order, so a reverse sweep sees every child before its parent). Serial: 0.5 ms for the
// 32^3 sphere, against ~20 ms for its forces (a parallel sweep over the groups' subtrees gained nothing).
void TreeGravity::compute_moments() {
  radius_sum_ = 0;
  mpole_.resize(kMultipoleStride * nodes_.size());
  for (std::size_t ii = nodes_.size(); ii-- > 0;) {
    Node& nd = nodes_[ii];
    double M = 0, mx = 0, my = 0, mz = 0;
    double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity()};
    double hi[3] = {-lo[0], -lo[1], -lo[2]};
    double qxx = 0, qxy = 0, qxz = 0, qyy = 0, qyz = 0, qzz = 0;
    if (nd.leaf) {
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
        const double m = sm_[j];
        M += m;
        mx += m * sx_[j];
        my += m * sy_[j];
        mz += m * sz_[j];
        lo[0] = std::min(lo[0], sx_[j]);
        hi[0] = std::max(hi[0], sx_[j]);
        lo[1] = std::min(lo[1], sy_[j]);
        hi[1] = std::max(hi[1], sy_[j]);
        lo[2] = std::min(lo[2], sz_[j]);
        hi[2] = std::max(hi[2], sz_[j]);
      }
    } else {
      for (std::uint32_t c = static_cast<std::uint32_t>(ii) + 1; c < nd.next; c = nodes_[c].next) {
        const Node& ch = nodes_[c];
        M += ch.m;
        mx += ch.m * ch.cx;
        my += ch.m * ch.cy;
        mz += ch.m * ch.cz;
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], ch.lo[k]);
          hi[k] = std::max(hi[k], ch.hi[k]);
        }
      }
    }
    double cx, cy, cz;
    if (M > 0) {
      cx = mx / M;
      cy = my / M;
      cz = mz / M;
      // Keep the centre inside the box despite rounding.
      cx = std::clamp(cx, lo[0], hi[0]);
      cy = std::clamp(cy, lo[1], hi[1]);
      cz = std::clamp(cz, lo[2], hi[2]);
    } else {
      cx = 0.5 * (lo[0] + hi[0]);
      cy = 0.5 * (lo[1] + hi[1]);
      cz = 0.5 * (lo[2] + hi[2]);
    }
    // Traceless quadrupole about the centre of mass: sum m (3 d d - d^2 I), shifted up from the
    // children with the parallel-axis theorem.
    auto add_point = [&](double m, double dx, double dy, double dz) {
      const double d2 = dx * dx + dy * dy + dz * dz;
      qxx += m * (3 * dx * dx - d2);
      qyy += m * (3 * dy * dy - d2);
      qzz += m * (3 * dz * dz - d2);
      qxy += m * 3 * dx * dy;
      qxz += m * 3 * dx * dz;
      qyz += m * 3 * dy * dz;
    };
    if (nd.leaf) {
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) add_point(sm_[j], sx_[j] - cx, sy_[j] - cy, sz_[j] - cz);
    } else {
      for (std::uint32_t c = static_cast<std::uint32_t>(ii) + 1; c < nd.next; c = nodes_[c].next) {
        const Node& ch = nodes_[c];
        qxx += ch.qxx;
        qxy += ch.qxy;
        qxz += ch.qxz;
        qyy += ch.qyy;
        qyz += ch.qyz;
        qzz += ch.qzz;
        add_point(ch.m, ch.cx - cx, ch.cy - cy, ch.cz - cz);
      }
    }
    nd.cx = cx;
    nd.cy = cy;
    nd.cz = cz;
    nd.m = M;
    nd.qxx = qxx;
    nd.qxy = qxy;
    nd.qxz = qxz;
    nd.qyy = qyy;
    nd.qyz = qyz;
    nd.qzz = qzz;
    for (int k = 0; k < 3; ++k) {
      nd.lo[k] = lo[k];
      nd.hi[k] = hi[k];
    }
    double* mq = mpole_.data() + kMultipoleStride * ii;
    for (const double v : {cx, cy, cz, M, qxx, qxy, qxz, qyy, qyz, qzz}) *mq++ = v;
    nd.bmax2 = std::max(sq(cx - lo[0]), sq(hi[0] - cx)) + std::max(sq(cy - lo[1]), sq(hi[1] - cy)) +
               std::max(sq(cz - lo[2]), sq(hi[2] - cz));
    const double bmax = std::sqrt(nd.bmax2);
    nd.mb3 = M * bmax * nd.bmax2;
    radius_sum_ += bmax;
  }
  for (Group& g : groups_) {
    for (int k = 0; k < 3; ++k) {
      g.lo[k] = std::numeric_limits<double>::infinity();
      g.hi[k] = -std::numeric_limits<double>::infinity();
    }
    for (std::uint32_t c = g.first; c < g.end_node; c = nodes_[c].next)
      for (int k = 0; k < 3; ++k) {
        g.lo[k] = std::min(g.lo[k], nodes_[c].lo[k]);
        g.hi[k] = std::max(g.hi[k], nodes_[c].hi[k]);
      }
  }
}

void TreeGravity::walk_group(const Group& g, double a_min, const std::uint32_t* tgt, std::size_t nt,
                             std::span<Vec3> acc, std::span<double> pot, GravityCounters& cnt, Scratch& s) const {
  const double H2 = kernel_.H * kernel_.H;
  const auto min_mp = static_cast<std::uint32_t>(params_.min_multipole_count);
  // Relative criterion if every particle of the group has a previous acceleration (a_min > 0):
  //   G M b_max^3 / r^5 <= alpha a_min  and  b_max < theta_max r   (squared: no square roots);
  // otherwise the geometric criterion b_max < theta r. r = dist(com, group box).
  const bool relative = a_min > 0;
  const double theta2 = relative ? params_.theta_max * params_.theta_max : params_.theta * params_.theta;
  const double tol2 = relative ? sq(params_.alpha * a_min / params_.G) : 0.0;  // (alpha a_min/G)^2

  // A leaf at least H_g from the group's box (and disjoint from it, for H_g = 0) holds no target
  // and no pair within the softening support: its particles go to the Newtonian list.
  const auto far_from_group = [H2](double d2) { return d2 >= H2 && d2 > 0; };

  // Walk: build the interaction lists of this group.
  s.clear();
  const auto nn = static_cast<std::uint32_t>(nodes_.size());
  std::uint32_t i = 0;
  while (i < nn) {
    const Node& nd = nodes_[i];
    bool accept = false;
    if (nd.end - nd.begin >= min_mp) {
      const double r2 = point_box_dist2(nd.cx, nd.cy, nd.cz, g.lo, g.hi);
      if (r2 * theta2 > nd.bmax2 && (!relative || nd.mb3 * nd.mb3 <= tol2 * sq(r2 * r2) * r2))
        accept = box_box_dist2(nd.lo, nd.hi, g.lo, g.hi) >= H2;  // softening guard
    }
    if (accept) {
      s.nodes.push_back(i);
      i = nd.next;
    } else if (nd.leaf && far_from_group(box_box_dist2(nd.lo, nd.hi, g.lo, g.hi))) {
      Scratch::add_range(s.far_b, s.far_e, nd.begin, nd.end);
      i = nd.next;
    } else if (nd.leaf) {
      Scratch::add_range(s.near_b, s.near_e, nd.begin, nd.end);
      i = nd.next;
    } else {
      ++i;
    }
  }

  // Evaluate, kLanes targets at a time (the last block padded with copies of the last target,
  // whose results are discarded).
  const double G = params_.G;
  const SourceArrays src{sx_.data(), sy_.data(), sz_.data(), sm_.data(), mpole_.data()};
  for (std::size_t kb = 0; kb < nt; kb += kLanes) {
    alignas(64) double tx[kLanes], ty[kLanes], tz[kLanes], tid[kLanes];
    alignas(64) double ax[kLanes], ay[kLanes], az[kLanes], ph[kLanes];
    const std::size_t nl = std::min(kLanes, nt - kb);
    for (std::size_t l = 0; l < kLanes; ++l) {
      const std::uint32_t r = tgt[kb + std::min(l, nl - 1)];
      tx[l] = sx_[r];
      ty[l] = sy_[r];
      tz[l] = sz_[r];
      tid[l] = static_cast<double>(r);
    }
    evaluate_block(s, src, tx, ty, tz, tid, ax, ay, az, ph, H2, kernel_.H_inv, kernel_.H_inv3);
    for (std::size_t l = 0; l < nl; ++l) {
      const std::uint32_t orig = perm_[tgt[kb + l]];
      acc[orig] = Vec3{G * ax[l], G * ay[l], G * az[l]};
      pot[orig] = G * ph[l];
    }
  }
  cnt.particle_particle += nt * (Scratch::count(s.near_b, s.near_e) + Scratch::count(s.far_b, s.far_e));
  cnt.particle_multipole += nt * s.nodes.size();
}

void TreeGravity::compute(std::span<const std::size_t> targets, std::span<Vec3> acc, std::span<double> pot,
                          std::span<const double> previous_acceleration) const {
  if (acc.size() < n_ || pot.size() < n_)
    throw std::invalid_argument("TreeGravity::compute: acc/pot smaller than the particle count");
  if (!previous_acceleration.empty() && previous_acceleration.size() < n_)
    throw std::invalid_argument("TreeGravity::compute: previous_acceleration smaller than the particle count");
  counters_ = GravityCounters{};
  for (std::size_t i : targets)
    if (i >= n_) throw std::out_of_range("TreeGravity::compute: target index out of range");
  if (n_ == 0 || targets.empty()) return;

  // Bucket the targets by group (sorted by tree position, duplicates removed).
  const std::size_t ng = groups_.size();
  group_fill_.assign(ng + 1, 0);
  for (std::size_t i : targets) ++group_fill_[group_of_[rank_[i]] + 1];
  group_start_.resize(ng + 1);
  group_start_[0] = 0;
  for (std::size_t g = 0; g < ng; ++g) group_start_[g + 1] = group_start_[g] + group_fill_[g + 1];
  target_list_.resize(targets.size());
  std::copy(group_start_.begin(), group_start_.begin() + static_cast<std::ptrdiff_t>(ng), group_fill_.begin());
  for (std::size_t i : targets) {
    const std::uint32_t r = rank_[i];
    target_list_[group_fill_[group_of_[r]]++] = r;
  }
  active_groups_.clear();
  for (std::size_t g = 0; g < ng; ++g) {
    auto b = target_list_.begin() + group_start_[g];
    auto e = target_list_.begin() + group_start_[g + 1];
    if (b == e) continue;
    std::sort(b, e);
    group_fill_[g] = static_cast<std::uint32_t>(std::unique(b, e) - b);  // distinct count
    active_groups_.push_back(static_cast<std::uint32_t>(g));
  }

  // Per active group: the smallest previous acceleration over all of its particles (not only the
  // active ones, so that the opening decisions do not depend on the active set); 0 if any is
  // missing (<= 0 or not finite), which selects the geometric criterion for that group.
  group_amin_.assign(active_groups_.size(), 0.0);
  if (!previous_acceleration.empty() && params_.alpha > 0) {
    for (std::size_t a = 0; a < active_groups_.size(); ++a) {
      const Group& gn = groups_[active_groups_[a]];
      double amin = std::numeric_limits<double>::infinity();
      for (std::uint32_t j = gn.begin; j < gn.end; ++j) {
        const double v = previous_acceleration[perm_[j]];
        if (!(v > 0) || !std::isfinite(v)) {
          amin = 0;
          break;
        }
        amin = std::min(amin, v);
      }
      group_amin_[a] = amin;
    }
  }

  std::size_t pp = 0, pm = 0, nt_total = 0;
  const std::int64_t na = static_cast<std::int64_t>(active_groups_.size());
#pragma omp parallel reduction(+ : pp, pm, nt_total)
  {
    Scratch scratch;
    GravityCounters local;
#pragma omp for schedule(dynamic, 4)
    for (std::int64_t a = 0; a < na; ++a) {
      const std::uint32_t g = active_groups_[static_cast<std::size_t>(a)];
      const std::size_t nt = group_fill_[g];
      walk_group(groups_[g], group_amin_[static_cast<std::size_t>(a)], target_list_.data() + group_start_[g], nt, acc,
                 pot, local, scratch);
      nt_total += nt;
    }
    pp += local.particle_particle;
    pm += local.particle_multipole;
  }
  counters_.particle_particle = pp;
  counters_.particle_multipole = pm;
  counters_.targets = nt_total;
  counters_.groups_walked = active_groups_.size();
}

void TreeGravity::compute_all(std::span<Vec3> acc, std::span<double> pot,
                              std::span<const double> previous_acceleration) const {
  std::vector<std::size_t> all(n_);
  for (std::size_t i = 0; i < n_; ++i) all[i] = i;
  compute(all, acc, pot, previous_acceleration);
}

std::size_t direct_summation(std::span<const Vec3> pos, std::span<const double> mass,
                             std::span<const std::size_t> targets, const GravityParams& params, std::span<Vec3> acc,
                             std::span<double> pot) {
  const std::size_t n = pos.size();
  if (mass.size() != n) throw std::invalid_argument("direct_summation: pos and mass sizes differ");
  if (acc.size() < n || pot.size() < n)
    throw std::invalid_argument("direct_summation: acc/pot smaller than the particle count");
  for (std::size_t i : targets)
    if (i >= n) throw std::out_of_range("direct_summation: target index out of range");
  const SofteningKernel kern(params.plummer_softening);
  const std::int64_t nt = static_cast<std::int64_t>(targets.size());
#pragma omp parallel for schedule(dynamic, 16)
  for (std::int64_t k = 0; k < nt; ++k) {
    const std::size_t i = targets[static_cast<std::size_t>(k)];
    const Vec3 xi = pos[i];
    Vec3 a{};
    double phi = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vec3 dx = xi - pos[j];
      const double r = norm(dx);
      phi += kern.potential(r, mass[j]);
      a -= dx * kern.force_factor(r, mass[j]);
    }
    acc[i] = a * params.G;
    pot[i] = phi * params.G;
  }
  return targets.size() * (n > 0 ? n - 1 : 0);
}

double potential_energy(std::span<const double> mass, std::span<const double> pot) {
  if (mass.size() != pot.size()) throw std::invalid_argument("potential_energy: mass and pot sizes differ");
  double w = 0;
  for (std::size_t i = 0; i < mass.size(); ++i) w += mass[i] * pot[i];
  return 0.5 * w;
}

double gravity_timestep(const Vec3& a_total, double eta_g, double plummer_eps) {
  const double a = norm(a_total);
  if (!(a > 0)) return std::numeric_limits<double>::infinity();
  return std::sqrt(2.0 * eta_g * plummer_eps / a);
}

}  // namespace arena::gravity
