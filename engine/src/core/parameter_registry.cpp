#include "core/parameter_registry.hpp"

#include <algorithm>

namespace arena {

namespace {
using T = ParameterType;
constexpr bool computed = true;
}  // namespace

// In the order of docs/parameters.md. Meanings cite docs/physics.md sections.
const std::vector<ParameterSpec>& parameter_registry() {
  static const std::vector<ParameterSpec> table = {
      {"Scheme", "name", T::string, "pu",
       "`du`, `da`, `pu`, `anarchy-pu`, `gizmo-mfm`, `gizmo-mfv` (`arena list` shows what this build runs)"},
      {"Scheme", "kernel", T::string, "wendland-c2", "`cubic-spline`, `quintic-spline`, `wendland-c2`"},

      {"SPH", "resolution_eta", T::number, "1.2348",
       "eta: h^3 n(h) = eta^3; 48 neighbours with the cubic spline (docs/physics.md 1.4)"},
      {"SPH", "CFL_condition", T::number, "0.1", "C_CFL of the hydro time step, in (0, 1]"},
      {"SPH", "h_tolerance", T::number, "1e-4", "relative convergence of the h iteration, in (0, 1)"},
      {"SPH", "h_max", T::number, "inf", "upper bound on h (safety valve, e.g. 0.5 for Evrard)"},
      {"SPH", "h_min", T::number, "0", "lower bound on h (at least 0, below `SPH.h_max`)"},
      {"SPH", "max_ghost_iterations", T::integer, "30", "h iterations before the run fails (exit 2), in [1, 10^6]"},
      {"SPH", "max_volume_change", T::number, "1.4",
       "time-step limit on the change of h: dt <= ln(1.4)/3 h / abs(dh/dt); above 1"},
      {"SPH", "viscosity_alpha", T::number, "0.8; anarchy-pu: 0.1",
       "du, da, pu, anarchy-pu: Monaghan alpha, multiplied into the Balsara switch (anarchy-pu: the initial alpha)",
       computed},
      {"SPH", "u_change_timestep", T::boolean, "pu: true; anarchy-pu: false",
       "pu, anarchy-pu: SWIFT@2019's extra condition dt <= abs(0.1 u / (du/dt)) (docs/physics.md 2.3; with it "
       "on, ANARCHY-PU Sedov N = 32 stops below dt_min, `configs/schemes/anarchy-pu.yaml`)",
       computed},
      {"SPH", "pressure_bar_drift", T::string, "u_ratio",
       "pu, anarchy-pu: a drift scales P-bar with rho and by u_new / u_old (`u_ratio`, SWIFT's predict_extra), or "
       "with rho only (`density`); docs/physics.md 2.3, docs/anarchy_u_change.md"},
      {"SPH", "viscosity_alpha_max", T::number, "2",
       "anarchy-pu: upper bound of the switched viscosity alpha "
       "(docs/physics.md 2.4)"},
      {"SPH", "viscosity_alpha_min", T::number, "0", "anarchy-pu: lower bound of the switched viscosity alpha"},
      {"SPH", "viscosity_length", T::number, "0.25", "anarchy-pu: ell: alpha decays on tau = H / (ell c)"},
      {"SPH", "diffusion_alpha", T::number, "0", "anarchy-pu: initial alpha_D"},
      {"SPH", "diffusion_beta", T::number, "0.01", "anarchy-pu: beta_D of the diffusion switch"},
      {"SPH", "diffusion_alpha_max", T::number, "1", "anarchy-pu: upper bound of alpha_D"},
      {"SPH", "diffusion_alpha_min", T::number, "0", "anarchy-pu: lower bound of alpha_D"},
      {"SPH", "diffusion_conservative_exchange", T::boolean, "true",
       "anarchy-pu: each pair's diffusion integrated over min(dt_i, dt_j) and applied once to both sides at "
       "kick2 (an inactive partner gets its share): conserves the thermal energy with individual steps. "
       "`false`: SWIFT's rate form (each side's rate times its own step). docs/anarchy_u_change.md"},
      {"SPH", "diffusion_speed", T::string, "mu",
       "anarchy-pu: diffusion speed v_D = max(c_i + c_j + `mu`_ij, 0), or `swift2019`: c_i + c_j + v_ij.x_ij "
       "(the code the paper ran; docs/physics.md 2.4)"},
      {"SPH", "viscosity_signal_speed", T::string, "gradient_max",
       "anarchy-pu: the viscosity's v_sig: mean of the two gradient-loop neighbourhood maxima (`gradient_max`, "
       "SWIFT's) or the pair's c_i + c_j - 3 mu_ij (`pair`, PU's); Noh: stress/README.md"},
      {"SPH", "pressure_bar_kick", T::string, "self",
       "anarchy-pu: when kick2 resets the predicted u to u_full (second half-kick and diffusion exchange), "
       "P-bar, dP-bar/dh and F_i follow through their self term (`self`), or keep the density loop's values "
       "(`keep`, SWIFT's reset); docs/physics.md 2.4, stress/README.md (sedov-hard)"},

      {"Gizmo", "cell_limiter", T::boolean, "true",
       "gizmo-mfm, gizmo-mfv: the cell slope limiter "
       "(docs/physics.md 2.5-2.7)"},
      {"Gizmo", "face_limiter", T::boolean, "true", "gizmo-mfm, gizmo-mfv: the face (pairwise) slope limiter"},
      {"Gizmo", "slope_limiter_include_self", T::boolean, "false",
       "gizmo-mfm, gizmo-mfv: include phi_i in the cell extrema"},
      {"Gizmo", "conservative_flux_exchange", T::boolean, "false",
       "gizmo-mfm, gizmo-mfv: SWIFT@HEAD: fluxes integrated over min(dt_i, dt_j) and applied at kick2"},
      {"Gizmo", "thermal_energy_floor", T::boolean, "true",
       "gizmo-mfm, gizmo-mfv: a kick lets the thermal energy E fall by at most half (Hopkins' GIZMO; the SPH "
       "schemes' floor). `false`: SWIFT@2019's clamp at 0, after which the rescue makes the particle vacuum "
       "(drains cold free surfaces, stress/README.md)"},
      {"Gizmo", "hllc_variant", T::string, "toro",
       "gizmo-mfm, gizmo-mfv: `toro`, or `swift2019` (reproduces the 2019 HLLC star-state bug, MFV)"},
      {"Gizmo", "gravity_drift", T::string, "once",
       "gizmo-mfv: `once`: a drift adds a_grav dt to the fluid velocity; `swift2019`: it re-adds v - v_full "
       "(all the gravity since the kick) at every drift, as the paper's code (docs/physics.md 2.5)"},
      {"Gizmo", "energy_conversion", T::string, "total",
       "gizmo-mfm, gizmo-mfv: how a kick turns the total-energy flux into thermal energy: `total` (E + |p|^2/2m "
       "changes by the flux exactly), `predicted` (with the velocity predicted to the flux loop, Hopkins' GIZMO), "
       "`swift2019` (with the velocity the last kick left, first order; docs/physics.md 2.5)"},

      {"TimeIntegration", "time_begin", T::number, "0", "start time"},
      {"TimeIntegration", "time_end", T::number, "",
       "end time, after time_begin (always written, every particle "
       "active)"},
      {"TimeIntegration", "dt_min", T::number, "1e-10", "a step below this fails the run (exit 2); at most dt_max"},
      {"TimeIntegration", "dt_max", T::number, "0.01", "largest step"},
      {"TimeIntegration", "timestep_limiter", T::boolean, "true",
       "neighbour bins differ by at most 2 (docs/physics.md 3.5; off for Gresho and Evrard in the study)"},
      {"TimeIntegration", "limiter_rule", T::string, "bins",
       "`bins`: neighbours within 2 bins; `vsig_ratio` (SWIFT@2019, the paper's): a neighbour with a v_sig 4.1 "
       "times smaller is woken onto the smallest bin starting now (docs/physics.md 3.5)"},
      {"TimeIntegration", "global_timestep", T::boolean, "false",
       "every particle on the smallest step (tests, comparisons)"},
      {"TimeIntegration", "lazy_drift", T::boolean, "true",
       "drift only the tree leaves a step reaches (docs/physics.md 3.7); false drifts every particle every step"},

      {"InitialConditions", "file_name", T::string, "", "HDF5 IC in SWIFT's layout (docs/formats.md)"},
      {"InitialConditions", "periodic", T::boolean, "true",
       "periodic box (wraps stray particles) or open "
       "(rejects them)"},
      {"InitialConditions", "smoothing_length_scaling", T::number, "1", "factor applied to the ICs' h"},

      {"Neighbours", "list_scale", T::number, "0",
       "0: automatic (1.2 for GIZMO, 1.25 for SPH); else in (1.15, 3]: Verlet lists reach this times H when "
       "built; a larger skin lasts more steps but is screened every step. Speed only: results are identical "
       "for any value"},

      {"Snapshots", "basename", T::string, "snapshot", "files `<basename>_NNNN.hdf5` (a file name without `/`)"},
      {"Snapshots", "output_dir", T::string, ".", "directory for snapshots, `run_summary.json`, `statistics.txt`"},
      {"Snapshots", "output_list", T::number_list, "[]", "output times; the end time is always written"},
      {"Snapshots", "delta_time", T::number, "0", "> 0: also an output every interval from time_begin"},
      {"Snapshots", "compression", T::integer, "0", "gzip level 0-9 of the snapshot datasets (SWIFT's key)"},

      {"InternalUnitSystem", "UnitMass_in_cgs", T::number, "1", "grams per internal mass unit (positive)"},
      {"InternalUnitSystem", "UnitLength_in_cgs", T::number, "1", "centimetres per internal length unit"},
      {"InternalUnitSystem", "UnitVelocity_in_cgs", T::number, "1",
       "cm/s per internal velocity unit (time unit = length / velocity)"},
      {"InternalUnitSystem", "UnitCurrent_in_cgs", T::number, "1", "amperes per internal current unit"},
      {"InternalUnitSystem", "UnitTemp_in_cgs", T::number, "1", "kelvin per internal temperature unit"},

      {"Statistics", "delta_time", T::number, "0",
       "interval of `statistics.txt` rows (0: first and last step only; not negative)"},

      {"Relaxation", "damping_time", T::number, "0",
       "> 0: v_full *= exp(-dt / damping_time) at every kick "
       "(glass making, docs/physics.md 5.1)"},
      {"Relaxation", "quench_damping_time", T::number, "0", "> 0: damping time used from quench_start_time on"},
      {"Relaxation", "quench_start_time", T::number, "time_end", "start of the quench", computed},

      {"Gravity", "enabled", T::boolean, "false",
       "self-gravity with isolated boundaries; off: no gravity code runs, no gravity fields"},
      {"Gravity", "G", T::number, "1", "gravitational constant"},
      {"Gravity", "softening", T::number, "0.001",
       "Plummer-equivalent softening; Wendland-C2 support 3x (docs/physics.md 4)"},
      {"Gravity", "opening_angle", T::number, "0.4",
       "geometric opening angle theta (first step, and wherever no previous acceleration exists)"},
      {"Gravity", "relative_opening_tolerance", T::number, "0.003",
       "relative criterion G M b^3 / r^5 <= alpha min abs(a_old) of the group (0: geometric only)"},
      {"Gravity", "max_opening_angle", T::number, "0.7", "geometric bound b / r < theta_max of the relative criterion"},
      {"Gravity", "eta", T::number, "0.025", "gravity time step sqrt(2 eta eps / abs(a))"},

      {"Health", "max_energy_drift", T::number, "0", "> 0: relative drift of the total energy that fails the run"},
      {"Health", "max_mass_drift", T::number, "0",
       "> 0: relative drift of the total mass that fails the run (MFV exchanges mass)"},
      {"Health", "max_momentum_drift", T::number, "0",
       "> 0: drift of any momentum component, over sum m abs(v), that fails the run"},
      {"Health", "max_h_at_bounds_fraction", T::number, "0.01", "share of particles allowed at h_max (at least 8)"},
      {"Health", "max_vacuum_fraction", T::number, "0.01",
       "GIZMO: share of particles allowed at once in the rescue's vacuum state (m = E = 0, docs/physics.md 2.5; "
       "at least 8); the run summary's `vacuum_particles` is the most seen"},

      {"Restarts", "enabled", T::boolean, "true", "write restart files while running"},
      {"Restarts", "delta_wall_seconds", T::number, "1800", "wall seconds between restart files (0: after every step)"},
      {"Restarts", "directory", T::string, "<output_dir>/restart",
       "where `restart.bin` and the previous `restart.prev.bin` go", computed},
      {"Restarts", "keep_at_end", T::boolean, "false", "keep the restart files of a run that finished"},
  };
  return table;
}

const ParameterSpec* find_parameter(std::string_view key) {
  const auto dot = key.find_first_of(".:");
  if (dot == std::string_view::npos) return nullptr;
  const auto section = key.substr(0, dot), name = key.substr(dot + 1);
  const auto& table = parameter_registry();
  const auto it = std::find_if(table.begin(), table.end(),
                               [&](const ParameterSpec& p) { return p.section == section && p.name == name; });
  return it == table.end() ? nullptr : &*it;
}

std::string_view type_name(ParameterType type) {
  switch (type) {
    case ParameterType::number:
      return "number";
    case ParameterType::integer:
      return "integer";
    case ParameterType::boolean:
      return "bool";
    case ParameterType::string:
      return "string";
    case ParameterType::number_list:
      return "list of numbers";
  }
  return "?";
}

std::string parameters_markdown() {
  // Built by appends only: GCC 12 reports a false -Wrestrict on `"literal" + std::string` at -O2.
  std::string out = "| section | key | type | default | meaning |\n|---|---|---|---|---|\n";
  for (const auto& p : parameter_registry()) {
    out.append("| ").append(p.section).append(" | `").append(p.name).append("` | ");
    out.append(type_name(p.type)).append(" | ");
    if (p.required())
      out.append("**required**");
    else if (p.computed)
      out.append(p.default_text);
    else
      out.append("`").append(p.default_text).append("`");
    out.append(" | ").append(p.meaning).append(" |\n");
  }
  return out;
}

}  // namespace arena
