//! A real-coded genetic algorithm for Eq. 27.
