//! Design of experiments: Plackett–Burman and Box–Behnken designs, factor coding (Eq. 23), response-surface fits.
