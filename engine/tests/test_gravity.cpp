// Tests of the self-gravity solver (docs/physics.md §4, §5.4).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "gravity/softening.hpp"
#include "gravity/tree_gravity.hpp"

namespace {

using arena::Vec3;
using namespace arena::gravity;

struct Particles {
  std::vector<Vec3> pos;
  std::vector<double> mass;
};

// Uniform random numbers in [0, 1) from a fixed generator (portable: no std distributions).
struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double operator()() { return static_cast<double>(gen() >> 11) * 0x1.0p-53; }
};

Vec3 random_direction(Rng& u) {
  const double ct = 2 * u() - 1, phi = 2 * std::numbers::pi * u();
  const double st = std::sqrt(std::max(0.0, 1 - ct * ct));
  return {st * std::cos(phi), st * std::sin(phi), ct};
}

Particles uniform_cube(std::size_t n, std::uint64_t seed) {
  Rng u(seed);
  Particles p;
  for (std::size_t i = 0; i < n; ++i) p.pos.push_back({u(), u(), u()});
  p.mass.assign(n, 1.0 / static_cast<double>(n));
  return p;
}

Particles uniform_sphere(std::size_t n, std::uint64_t seed) {
  Rng u(seed);
  Particles p;
  for (std::size_t i = 0; i < n; ++i) p.pos.push_back(random_direction(u) * std::cbrt(u()));
  p.mass.assign(n, 1.0 / static_cast<double>(n));
  return p;
}

// Plummer sphere, scale radius 1, truncated at r = 20.
Particles plummer(std::size_t n, std::uint64_t seed) {
  Rng u(seed);
  Particles p;
  while (p.pos.size() < n) {
    const double x = std::max(u(), 1e-12);
    const double r = 1.0 / std::sqrt(std::pow(x, -2.0 / 3.0) - 1.0);
    const Vec3 d = random_direction(u);
    if (r < 20) p.pos.push_back(d * r);
  }
  p.mass.assign(n, 1.0 / static_cast<double>(n));
  return p;
}

// PHYSICS §5.4: rho = 1/(2 pi r), r = sqrt(U1), M = R = 1, centre (50, 50, 50).
Particles evrard(std::size_t n, std::uint64_t seed) {
  Rng u(seed);
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::sqrt(u());
    p.pos.push_back(Vec3{50, 50, 50} + random_direction(u) * r);
  }
  p.mass.assign(n, 1.0 / static_cast<double>(n));
  return p;
}

std::vector<std::size_t> all_indices(std::size_t n) {
  std::vector<std::size_t> v(n);
  std::iota(v.begin(), v.end(), 0);
  return v;
}

std::vector<std::size_t> random_subset(std::size_t n, std::size_t k, std::uint64_t seed) {
  std::vector<std::size_t> v = all_indices(n);
  std::mt19937_64 gen(seed);
  for (std::size_t i = 0; i < k; ++i) std::swap(v[i], v[i + gen() % (n - i)]);
  v.resize(k);
  return v;
}

struct Forces {
  std::vector<Vec3> acc;
  std::vector<double> pot;
};

Forces tree_forces(const Particles& p, const GravityParams& par, const std::vector<std::size_t>& targets) {
  TreeGravity tree(par);
  tree.build(p.pos, p.mass);
  Forces f{std::vector<Vec3>(p.pos.size()), std::vector<double>(p.pos.size())};
  tree.compute(targets, f.acc, f.pot);
  return f;
}

// Tree forces with the relative opening criterion, given each particle's previous |a|.
Forces tree_forces_relative(const Particles& p, const GravityParams& par, const std::vector<std::size_t>& targets,
                            const std::vector<double>& a_old, std::size_t* interactions = nullptr) {
  TreeGravity tree(par);
  tree.build(p.pos, p.mass);
  Forces f{std::vector<Vec3>(p.pos.size()), std::vector<double>(p.pos.size())};
  tree.compute(targets, f.acc, f.pot, a_old);
  if (interactions) *interactions = tree.interactions();
  return f;
}

std::vector<double> magnitudes(const std::vector<Vec3>& a) {
  std::vector<double> m(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) m[i] = arena::norm(a[i]);
  return m;
}

Forces direct_forces(const Particles& p, const GravityParams& par, const std::vector<std::size_t>& targets) {
  Forces f{std::vector<Vec3>(p.pos.size()), std::vector<double>(p.pos.size())};
  direct_summation(p.pos, p.mass, targets, par, f.acc, f.pot);
  return f;
}

double rms_relative_error(const Forces& a, const Forces& ref, const std::vector<std::size_t>& t) {
  double s = 0;
  for (std::size_t i : t) s += arena::norm2(a.acc[i] - ref.acc[i]) / arena::norm2(ref.acc[i]);
  return std::sqrt(s / static_cast<double>(t.size()));
}

// ---------------------------------------------------------------------------------------------
// Softening kernel (PHYSICS §4)

TEST(GravitySoftening, ContinuousAtSupportAndNewtonianBeyond) {
  const double eps = 0.001, Gm = 2.5;
  const SofteningKernel k(eps);
  const double H = k.H;
  EXPECT_DOUBLE_EQ(H, 3 * eps);
  EXPECT_DOUBLE_EQ(kernel_potential(1.0), -1.0);
  EXPECT_DOUBLE_EQ(kernel_force(1.0), 1.0);
  const double below = H * (1 - 1e-12), above = H * (1 + 1e-12);
  EXPECT_NEAR(k.potential(below, Gm), -Gm / H, 1e-8 * Gm / H);
  EXPECT_NEAR(k.potential(above, Gm), -Gm / H, 1e-8 * Gm / H);
  EXPECT_NEAR(k.force_factor(below, Gm), Gm / (H * H * H), 1e-8 * Gm / (H * H * H));
  for (double r : {H, 1.5 * H, 10 * H, 1.0, 37.0}) {
    EXPECT_DOUBLE_EQ(k.potential(r, Gm), -Gm / r);
    EXPECT_DOUBLE_EQ(k.force_factor(r, Gm), Gm / (r * r * r));
  }
  // Central potential -G m / eps; zero force at the centre; force weaker than Newtonian inside.
  EXPECT_NEAR(k.potential(0.0, Gm), -Gm / eps, 1e-12 * Gm / eps);
  EXPECT_DOUBLE_EQ(norm(k.acceleration(Vec3{}, Gm)), 0.0);
  for (double u = 0.05; u < 1; u += 0.05) {
    const double r = u * H;
    EXPECT_LT(k.force_factor(r, Gm) * r, Gm / (r * r));
    EXPECT_GT(k.potential(r, Gm), -Gm / r);
  }
  // Free functions agree with the kernel object.
  EXPECT_DOUBLE_EQ(softened_potential(0.4 * H, Gm, eps), k.potential(0.4 * H, Gm));
  const Vec3 dx{0.3 * H, -0.2 * H, 0.5 * H};
  const Vec3 a = softened_acceleration(dx, Gm, eps);
  EXPECT_DOUBLE_EQ(a.x, -k.force_factor(norm(dx), Gm) * dx.x);
}

TEST(GravitySoftening, ForceIsMinusGradientOfPotential) {
  const double eps = 0.01, Gm = 1.0;
  const SofteningKernel k(eps);
  for (double u = 0.02; u < 2.0; u += 0.0731) {
    const double r = u * k.H, h = 1e-6 * k.H;
    const double dphi = (k.potential(r + h, Gm) - k.potential(r - h, Gm)) / (2 * h);
    // radial acceleration -dphi/dr = -force_factor * r
    EXPECT_NEAR(-dphi, -k.force_factor(r, Gm) * r, 1e-6 * std::abs(k.force_factor(r, Gm) * r)) << "u=" << u;
  }
  // Smooth across H_g: first derivative of the force also continuous (C2 kernel).
  const double H = k.H, h = 1e-7 * H;
  const double fin = k.force_factor(H - h, Gm) * (H - h), fout = k.force_factor(H + h, Gm) * (H + h);
  EXPECT_NEAR(fin, fout, 1e-5 * fout);
}

TEST(GravityTimestep, Formula) {
  EXPECT_DOUBLE_EQ(gravity_timestep(Vec3{3, 4, 0}, 0.025, 0.001), std::sqrt(2 * 0.025 * 0.001 / 5));
  EXPECT_DOUBLE_EQ(gravity_timestep(Vec3{0, 0, 2}), std::sqrt(2 * 0.025 * 0.001 / 2));
  EXPECT_TRUE(std::isinf(gravity_timestep(Vec3{})));
}

// ---------------------------------------------------------------------------------------------
// Tree against direct summation

TEST(TreeGravity, TwoBodiesExact) {
  Particles p{{{0, 0, 0}, {2, 0, 0}}, {1.0, 3.0}};
  GravityParams par;
  par.G = 2.0;
  Forces f = tree_forces(p, par, {0, 1});
  EXPECT_NEAR(f.acc[0].x, 2.0 * 3.0 / 4.0, 1e-14);
  EXPECT_NEAR(f.acc[1].x, -2.0 * 1.0 / 4.0, 1e-14);
  EXPECT_NEAR(f.pot[0], -2.0 * 3.0 / 2.0, 1e-14);
  EXPECT_NEAR(f.pot[1], -2.0 * 1.0 / 2.0, 1e-14);
  EXPECT_DOUBLE_EQ(f.acc[0].y, 0.0);
}

TEST(TreeGravity, EmptyAndSingle) {
  TreeGravity tree{GravityParams{}};
  tree.build({}, {});
  std::vector<Vec3> acc;
  std::vector<double> pot;
  tree.compute({}, acc, pot);
  EXPECT_EQ(tree.interactions(), 0u);
  Particles p{{{1, 2, 3}}, {1.0}};
  tree.build(p.pos, p.mass);
  acc.assign(1, Vec3{9, 9, 9});
  pot.assign(1, 9);
  std::vector<std::size_t> t{0};
  tree.compute(t, acc, pot);
  EXPECT_DOUBLE_EQ(norm(acc[0]), 0.0);
  EXPECT_DOUBLE_EQ(pot[0], 0.0);  // no self-potential
}

TEST(TreeGravity, QuadrupoleTruncationErrorScalesAsThetaCubed) {
  // A small cluster seen from afar: the error of the monopole + quadrupole expansion falls as
  // (size / distance)^3 relative to the force.
  Rng u(3);
  Particles p;
  for (int i = 0; i < 40; ++i) p.pos.push_back(Vec3{u(), u(), u()} * 0.1);
  p.mass.assign(40, 0.025);
  for (double d : {1.0, 2.0, 4.0}) p.pos.push_back(Vec3{d, 0.3 * d, -0.2 * d});
  p.mass.push_back(0);
  p.mass.push_back(0);
  p.mass.push_back(0);
  GravityParams par;
  par.theta = 0.9;
  par.leaf_size = 40;  // the cluster is one leaf; accepted whenever the criterion allows
  par.group_size = 1;
  std::vector<std::size_t> t{40, 41, 42};
  Forces tree = tree_forces(p, par, t), ref = direct_forces(p, par, t);
  double err[3];
  for (int k = 0; k < 3; ++k) err[k] = norm(tree.acc[t[k]] - ref.acc[t[k]]) / norm(ref.acc[t[k]]);
  EXPECT_GT(err[0], 1e-7);  // the expansion was used
  EXPECT_NEAR(std::log2(err[0] / err[1]), 3.0, 0.6);
  EXPECT_NEAR(std::log2(err[1] / err[2]), 3.0, 0.6);
  EXPECT_LT(err[0], 1e-3);
}

TEST(TreeGravity, UniformCubeAccuracy) {
  const Particles p = uniform_cube(4000, 11);
  const auto t = all_indices(p.pos.size());
  const GravityParams par;
  const Forces ref = direct_forces(p, par, t);
  const double e = rms_relative_error(tree_forces(p, par, t), ref, t);
  EXPECT_LT(e, 1e-3);
  // Potentials too (relative to the local potential).
  const Forces tr = tree_forces(p, par, t);
  double s = 0;
  for (std::size_t i : t) s += std::pow((tr.pot[i] - ref.pot[i]) / ref.pot[i], 2);
  EXPECT_LT(std::sqrt(s / t.size()), 1e-4);
}

TEST(TreeGravity, PlummerAccuracyImprovesWithTheta) {
  const Particles p = plummer(4000, 5);
  const auto t = all_indices(p.pos.size());
  GravityParams par;
  const Forces ref = direct_forces(p, par, t);
  EXPECT_LT(rms_relative_error(tree_forces(p, par, t), ref, t), 1e-3);
  double prev = 1e300;
  for (double theta : {0.9, 0.7, 0.5, 0.3, 0.15}) {
    par.theta = theta;
    const double e = rms_relative_error(tree_forces(p, par, t), ref, t);
    EXPECT_LT(e, 0.8 * prev) << "theta=" << theta;
    prev = e;
  }
  EXPECT_LT(prev, 1e-4);
  par.theta = 0;  // never open: direct summation
  EXPECT_LT(rms_relative_error(tree_forces(p, par, t), ref, t), 1e-12);
}

// Two tight clusters 2 eps apart, inside the softening support H_g = 3 eps.
Particles two_tight_clusters(double eps) {
  Rng u(8);
  Particles p;
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < 30; ++i) p.pos.push_back(Vec3{2 * eps * c, 0, 0} + Vec3{u(), u(), u()} * (0.02 * eps));
  p.mass.assign(p.pos.size(), 1.0 / 60);
  return p;
}

TEST(TreeGravity, NeverApproximatesWithinSoftening) {
  // Two tight clusters 2 eps apart (inside H_g = 3 eps): the opening angle alone would accept
  // them as multipoles, but their pairs are softened, so the tree must sum them directly.
  const double eps = 0.01;
  const Particles p = two_tight_clusters(eps);
  GravityParams par;
  par.plummer_softening = eps;
  par.theta = 0.9;
  par.leaf_size = 4;
  par.group_size = 4;
  const auto t = all_indices(p.pos.size());
  const Forces tree = tree_forces(p, par, t), ref = direct_forces(p, par, t);
  EXPECT_LT(rms_relative_error(tree, ref, t), 1e-12);
  for (std::size_t i : t) EXPECT_NEAR(tree.pot[i], ref.pot[i], 1e-12 * std::abs(ref.pot[i]));
}

TEST(TreeGravity, LargeSofteningMatchesDirect) {
  // Softening comparable to the interparticle spacing: many softened pairs.
  const Particles p = uniform_cube(3000, 21);
  GravityParams par;
  par.plummer_softening = 0.02;
  const auto t = all_indices(p.pos.size());
  EXPECT_LT(rms_relative_error(tree_forces(p, par, t), direct_forces(p, par, t), t), 1e-3);
}

TEST(TreeGravity, MomentumConservation) {
  const Particles p = plummer(4000, 9);
  const auto t = all_indices(p.pos.size());
  const Forces f = tree_forces(p, GravityParams{}, t);
  Vec3 sum{};
  double sum_abs = 0;
  for (std::size_t i : t) {
    sum += f.acc[i] * p.mass[i];
    sum_abs += norm(f.acc[i]) * p.mass[i];
  }
  EXPECT_LT(norm(sum) / sum_abs, 1e-4);
}

TEST(TreeGravity, UniformSpherePotentialEnergy) {
  // W = -3 G M^2 / (5 R); for N random points E[W] = -(1 - 1/N) 3/5, sampling sigma ~ 0.22/sqrt(N).
  const std::size_t n = 6000;
  const Particles p = uniform_sphere(n, 13);
  const auto t = all_indices(n);
  const Forces f = tree_forces(p, GravityParams{}, t);
  const double w = potential_energy(p.mass, f.pot);
  const double expected = -0.6 * (1.0 - 1.0 / n);
  EXPECT_NEAR(w, expected, 5 * 0.22 / std::sqrt(double(n)) * 0.6);
  const Forces d = direct_forces(p, GravityParams{}, t);
  EXPECT_NEAR(w, potential_energy(p.mass, d.pot), 1e-4 * std::abs(w));
}

TEST(TreeGravity, EvrardSphere32Cubed) {
  const Particles p = evrard(32768, 2019);
  const auto t = random_subset(p.pos.size(), 500, 77);
  const GravityParams par;
  EXPECT_DOUBLE_EQ(par.plummer_softening, 0.001);
  const double e = rms_relative_error(tree_forces(p, par, t), direct_forces(p, par, t), t);
  EXPECT_LE(e, 1e-3);
  RecordProperty("rms_relative_error", std::to_string(e));
}

TEST(TreeGravity, ThreadCountIndependentAndActiveSubsetConsistent) {
  const Particles p = plummer(5000, 17);
  const auto all = all_indices(p.pos.size());
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const Forces f1 = tree_forces(p, GravityParams{}, all);
  omp_set_num_threads(2);
  const Forces f2 = tree_forces(p, GravityParams{}, all);
  omp_set_num_threads(saved);
  EXPECT_EQ(std::memcmp(f1.acc.data(), f2.acc.data(), f1.acc.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(f1.pot.data(), f2.pot.data(), f1.pot.size() * sizeof(double)), 0);

  // Only the listed targets are written, and their values equal those of a full evaluation.
  TreeGravity tree{GravityParams{}};
  tree.build(p.pos, p.mass);
  const auto some = random_subset(p.pos.size(), 37, 4);
  std::vector<Vec3> acc(p.pos.size(), Vec3{-7, -7, -7});
  std::vector<double> pot(p.pos.size(), -7);
  tree.compute(some, acc, pot);
  std::vector<bool> listed(p.pos.size(), false);
  for (std::size_t i : some) listed[i] = true;
  for (std::size_t i = 0; i < p.pos.size(); ++i) {
    if (listed[i]) {
      EXPECT_EQ(acc[i].x, f1.acc[i].x);
      EXPECT_EQ(acc[i].y, f1.acc[i].y);
      EXPECT_EQ(acc[i].z, f1.acc[i].z);
      EXPECT_EQ(pot[i], f1.pot[i]);
    } else {
      EXPECT_EQ(pot[i], -7.0);
      EXPECT_EQ(acc[i].x, -7.0);
    }
  }
  EXPECT_EQ(tree.counters().targets, some.size());
  EXPECT_GT(tree.interactions(), 0u);
}

TEST(TreeGravity, RefitAfterMotionStaysAccurate) {
  Particles p = plummer(4000, 23);
  TreeGravity tree{GravityParams{}};
  tree.build(p.pos, p.mass);
  EXPECT_DOUBLE_EQ(tree.looseness(), 1.0);
  // Move every particle by a random step of ~10% of the mean spacing of the core and change a
  // mass: refit, then compare with direct summation and with a fresh build.
  Rng u(99);
  for (auto& x : p.pos) x += Vec3{u() - 0.5, u() - 0.5, u() - 0.5} * 0.05;
  p.mass[5] *= 3;
  tree.refit(p.pos, p.mass);
  EXPECT_GT(tree.looseness(), 1.0);
  const auto t = all_indices(p.pos.size());
  Forces fr{std::vector<Vec3>(t.size()), std::vector<double>(t.size())};
  tree.compute(t, fr.acc, fr.pot);
  const Forces ref = direct_forces(p, GravityParams{}, t);
  EXPECT_LT(rms_relative_error(fr, ref, t), 1e-3);
  EXPECT_LT(rms_relative_error(tree_forces(p, GravityParams{}, t), ref, t), 1e-3);
  // Refit with unchanged positions reproduces the build exactly.
  TreeGravity a{GravityParams{}}, b{GravityParams{}};
  a.build(p.pos, p.mass);
  b.build(p.pos, p.mass);
  b.refit(p.pos, p.mass);
  Forces fa{std::vector<Vec3>(t.size()), std::vector<double>(t.size())}, fb = fa;
  a.compute(t, fa.acc, fa.pot);
  b.compute(t, fb.acc, fb.pot);
  EXPECT_EQ(std::memcmp(fa.acc.data(), fb.acc.data(), fa.acc.size() * sizeof(Vec3)), 0);
  EXPECT_THROW(tree.refit(std::vector<Vec3>(3), std::vector<double>(3)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Relative opening criterion (previous accelerations)

// At the default settings: RMS relative error < 1e-3 with a_old from an exact direct-summation
// pass and from a first (geometric) tree pass, which is what the engine does.
// max_cost: interactions allowed relative to the geometric default (1: strictly cheaper).
void check_relative_accuracy(const Particles& p, const std::vector<std::size_t>& t, const Forces& ref_all,
                             const Forces& ref, double max_cost = 1.0) {
  const GravityParams par;
  const auto all = all_indices(p.pos.size());
  const Forces first = tree_forces(p, par, all);  // geometric: no previous accelerations
  std::size_t n_geo = 0, n_rel = 0;
  {
    TreeGravity tree(par);
    tree.build(p.pos, p.mass);
    Forces f{std::vector<Vec3>(p.pos.size()), std::vector<double>(p.pos.size())};
    tree.compute(all, f.acc, f.pot);
    n_geo = tree.interactions();
  }
  const Forces from_tree = tree_forces_relative(p, par, all, magnitudes(first.acc), &n_rel);
  const Forces from_exact = tree_forces_relative(p, par, all, magnitudes(ref_all.acc));
  const double e_tree = rms_relative_error(from_tree, ref, t);
  const double e_exact = rms_relative_error(from_exact, ref, t);
  EXPECT_LT(e_tree, 1e-3);
  EXPECT_LT(e_exact, 1e-3);
  EXPECT_LT(double(n_rel), max_cost * double(n_geo));  // and no dearer than the geometric default
  ::testing::Test::RecordProperty("rms_relative_error_tree_aold", std::to_string(e_tree));
  ::testing::Test::RecordProperty("rms_relative_error_exact_aold", std::to_string(e_exact));
  ::testing::Test::RecordProperty("interactions_relative_over_geometric",
                                  std::to_string(double(n_rel) / double(n_geo)));
}

TEST(TreeGravityRelative, UniformCubeAccuracy) {
  const Particles p = uniform_cube(4000, 11);
  const auto t = all_indices(p.pos.size());
  const Forces ref = direct_forces(p, GravityParams{}, t);
  // In a uniform cube |a_old| varies little, so the relative criterion at its default tolerance
  // costs what the geometric one does (1.007x with the merged groups) for a smaller error.
  check_relative_accuracy(p, t, ref, ref, 1.02);
}

TEST(TreeGravityRelative, PlummerAccuracy) {
  const Particles p = plummer(4000, 5);
  const auto t = all_indices(p.pos.size());
  const Forces ref = direct_forces(p, GravityParams{}, t);
  check_relative_accuracy(p, t, ref, ref);
}

TEST(TreeGravityRelative, EvrardSphere32Cubed) {
  const Particles p = evrard(32768, 2019);
  const auto all = all_indices(p.pos.size());
  const auto t = random_subset(p.pos.size(), 500, 77);
  const Forces ref_all = direct_forces(p, GravityParams{}, all);  // exact a_old for every particle
  check_relative_accuracy(p, t, ref_all, ref_all);
}

TEST(TreeGravityRelative, ErrorFallsAsAlphaTightens) {
  const Particles p = plummer(4000, 5);
  const auto t = all_indices(p.pos.size());
  GravityParams par;
  const Forces ref = direct_forces(p, par, t);
  const auto a_old = magnitudes(ref.acc);
  par.theta_max = 0.9;
  double prev = 1e300;
  std::size_t prev_n = ~std::size_t{0};
  for (double alpha : {0.03, 0.01, 0.003, 0.001, 0.0003, 0.0001}) {
    par.alpha = alpha;
    std::size_t n = 0;
    const double e = rms_relative_error(tree_forces_relative(p, par, t, a_old, &n), ref, t);
    EXPECT_LT(e, 0.8 * prev) << "alpha=" << alpha;
    EXPECT_GT(n, prev_n == ~std::size_t{0} ? 0 : prev_n) << "alpha=" << alpha;
    prev = e;
    prev_n = n;
  }
  EXPECT_LT(prev, 1e-4);
}

TEST(TreeGravityRelative, FallsBackToGeometricWithoutPreviousAcceleration) {
  const Particles p = plummer(3000, 31);
  const auto t = all_indices(p.pos.size());
  const Forces geo = tree_forces(p, GravityParams{}, t);
  // All zero (the engine's first step) and empty: exactly the geometric result.
  const Forces zero = tree_forces_relative(p, GravityParams{}, t, std::vector<double>(t.size(), 0));
  EXPECT_EQ(std::memcmp(geo.acc.data(), zero.acc.data(), geo.acc.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(geo.pot.data(), zero.pot.data(), geo.pot.size() * sizeof(double)), 0);
  // alpha = 0 disables the relative criterion.
  GravityParams off;
  off.alpha = 0;
  const Forces f_off = tree_forces_relative(p, off, t, magnitudes(geo.acc));
  EXPECT_EQ(std::memcmp(geo.acc.data(), f_off.acc.data(), geo.acc.size() * sizeof(Vec3)), 0);
  // One particle without a previous value: its group falls back, the rest stays relative and
  // accurate.
  auto a_old = magnitudes(geo.acc);
  a_old[17] = 0;
  const Forces ref = direct_forces(p, GravityParams{}, t);
  EXPECT_LT(rms_relative_error(tree_forces_relative(p, GravityParams{}, t, a_old), ref, t), 1e-3);
  TreeGravity tree{GravityParams{}};
  tree.build(p.pos, p.mass);
  std::vector<Vec3> acc(t.size());
  std::vector<double> pot(t.size());
  EXPECT_THROW(tree.compute(t, acc, pot, std::vector<double>(5, 1.0)), std::invalid_argument);
}

TEST(TreeGravityRelative, ThreadCountIndependentAndActiveSubsetConsistent) {
  const Particles p = plummer(5000, 17);
  const auto all = all_indices(p.pos.size());
  const auto a_old = magnitudes(tree_forces(p, GravityParams{}, all).acc);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const Forces f1 = tree_forces_relative(p, GravityParams{}, all, a_old);
  omp_set_num_threads(2);
  const Forces f2 = tree_forces_relative(p, GravityParams{}, all, a_old);
  omp_set_num_threads(saved);
  EXPECT_EQ(std::memcmp(f1.acc.data(), f2.acc.data(), f1.acc.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(f1.pot.data(), f2.pot.data(), f1.pot.size() * sizeof(double)), 0);
  // A subset of targets gets bit-identical values (the group criterion uses all group members).
  const auto some = random_subset(p.pos.size(), 41, 6);
  const Forces fs = tree_forces_relative(p, GravityParams{}, some, a_old);
  for (std::size_t i : some) {
    EXPECT_EQ(fs.acc[i].x, f1.acc[i].x);
    EXPECT_EQ(fs.acc[i].y, f1.acc[i].y);
    EXPECT_EQ(fs.acc[i].z, f1.acc[i].z);
    EXPECT_EQ(fs.pot[i], f1.pot[i]);
  }
}

TEST(TreeGravityRelative, NeverApproximatesWithinSoftening) {
  const double eps = 0.01;
  const Particles p = two_tight_clusters(eps);
  GravityParams par;
  par.plummer_softening = eps;
  par.alpha = 1e3;  // would accept everything the safety net allows
  par.theta_max = 0.9;
  par.leaf_size = 4;
  par.group_size = 4;
  const auto t = all_indices(p.pos.size());
  const Forces ref = direct_forces(p, par, t);
  const Forces tree = tree_forces_relative(p, par, t, magnitudes(ref.acc));
  EXPECT_LT(rms_relative_error(tree, ref, t), 1e-12);
}

TEST(TreeGravity, CoincidentParticlesAreFinite) {
  Particles p{{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}}, {1, 1, 1, 1}};
  GravityParams par;
  par.plummer_softening = 0.1;
  const auto t = all_indices(4);
  const Forces tree = tree_forces(p, par, t), ref = direct_forces(p, par, t);
  for (std::size_t i : t) {
    EXPECT_TRUE(std::isfinite(tree.pot[i]));
    EXPECT_NEAR(tree.acc[i].x, ref.acc[i].x, 1e-12);
    EXPECT_NEAR(tree.pot[i], ref.pot[i], 1e-12);
  }
  // Two coincident companions at the central potential -G m / eps each, plus the far one.
  EXPECT_NEAR(tree.pot[0], -2.0 / 0.1 - 1.0, 1e-12);
}

}  // namespace
