//! SVG figures of FEM runs: deformed meshes coloured by equivalent plastic
//! strain (paper Fig. 6) and the energy balance over time.
