Scheme: {name: anarchy-pu}
TimeIntegration: {time_end: 0.2}
InitialConditions: {file_name: ic.hdf5}
SPH: {viscosity_alpha: 0.1, viscosity_alpha_max: 2.0, viscosity_alpha_min: 0.0, viscosity_length: 0.25, diffusion_alpha: 0.0, diffusion_alpha_max: 1.0, diffusion_alpha_min: 0.0, diffusion_beta: 1.0, u_change_timestep: false}
