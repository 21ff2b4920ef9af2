#pragma once
// Helpers for tests that run small simulations in-process: lattice ICs and a default config.
#include <cmath>
#include <random>
#include <string>

#include "io/hdf5_io.hpp"
#include "sim/run_config.hpp"
#include "sim/simulation.hpp"
#include "temporary_directory.hpp"

namespace arena::test {

// n^3 particles at cell centres of a periodic box of side `side`, mass from rho, uniform u,
// optional seeded jitter of `jitter` x spacing per axis; h = eta x spacing.
inline InitialConditions lattice(int n, double rho = 1.0, double u = 1.0, double jitter = 0.0, unsigned seed = 1,
                                 double side = 1.0) {
  InitialConditions ic;
  ic.box.size = {side, side, side};
  ic.box.periodic = true;
  const double dx = side / n;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::uint64_t id = 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        Vec3 x{(i + 0.5) * dx, (j + 0.5) * dx, (k + 0.5) * dx};
        for (int a = 0; a < 3; ++a) x[a] += jitter * dx * uniform(rng);
        ic.box.wrap(x);
        ic.x.push_back(x);
        ic.v.push_back({});
        ic.m.push_back(rho * dx * dx * dx);
        ic.h.push_back(1.2348 * dx);
        ic.u.push_back(u);
        ic.id.push_back(id++);
      }
  return ic;
}

// The particles of an n^3 unit lattice (density 1, u = `u`) within `radius` of the box centre, at
// rest in an open box of the lattice's size: the self-gravitating balls of the collapse tests.
inline InitialConditions lattice_ball(int n, double radius, double u) {
  const auto grid = lattice(n, 1.0, u);
  InitialConditions ic;
  ic.box.periodic = false;
  ic.box.size = grid.box.size;
  const Vec3 centre = 0.5 * grid.box.size;
  for (std::size_t i = 0; i < grid.x.size(); ++i)
    if (norm(grid.x[i] - centre) < radius) {
      ic.x.push_back(grid.x[i]);
      ic.v.push_back({});
      ic.m.push_back(grid.m[i]);
      ic.h.push_back(grid.h[i]);
      ic.u.push_back(grid.u[i]);
      ic.id.push_back(grid.id[i]);
    }
  return ic;
}

inline RunConfig config_for(const std::string& name, double t_end, double dt_max = 1e-2) {
  RunConfig c;
  c.time_end = t_end;
  c.dt_max = dt_max;
  c.dt_min = 1e-12;
  c.output_dir = temporary_directory(name);
  return c;
}

// A lattice with a seeded subsonic random velocity field and a hot spot: a flow with shocks,
// shear and compression to exercise every term of a scheme.
inline InitialConditions stirred_box(int n, double hot_u = 3.0) {
  auto ic = lattice(n, 1.0, 1.0, 0.05, 3);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> gauss(0.0, 0.2);
  for (auto& v : ic.v) v = {gauss(rng), gauss(rng), gauss(rng)};
  for (std::size_t i = 0; i < ic.x.size(); ++i)
    if (norm2(ic.x[i] - Vec3{0.5, 0.5, 0.5}) < 0.03) ic.u[i] = hot_u;
  return ic;
}

// Total energy (kinetic + thermal) and momentum of a particle set.
template <class S, class Part>
void totals(const std::vector<Part>& parts, double& energy, Vec3& momentum) {
  energy = 0;
  momentum = {};
  for (const auto& p : parts) {
    energy += 0.5 * p.m * norm2(p.v) + p.m * S::internal_energy(p);
    momentum += p.m * p.v;
  }
}

}  // namespace arena::test
