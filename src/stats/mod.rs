//! Statistics: least squares, ANOVA, F-distribution p-values.
