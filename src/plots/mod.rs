//! Shared SVG figure styling (plotters, SVG backend, no system fonts needed).
