Scheme: {name: gizmo-mfm}
TimeIntegration: {time_end: 0.2}
InitialConditions: {file_name: ic.hdf5}
