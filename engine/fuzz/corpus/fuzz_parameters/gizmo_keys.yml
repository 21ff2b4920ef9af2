Scheme: {name: gizmo-mfv, kernel: wendland-c2}
TimeIntegration: {time_end: 0.2}
InitialConditions: {file_name: ic.hdf5}
Gizmo: {cell_limiter: true, face_limiter: true, hllc_variant: true, conservative_flux_exchange: false, slope_limiter_include_self: true}
