//! Polynomial model terms and the design matrix they generate.

use nalgebra::DMatrix;

/// One monomial of a polynomial model: the product over factors of `x_f^{powers[f]}`.
/// All powers zero is the intercept.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Term {
    /// Exponent of each factor, in factor order.
    pub powers: Vec<u8>,
}

impl Term {
    /// The intercept for `k` factors.
    pub fn intercept(k: usize) -> Self {
        Self { powers: vec![0; k] }
    }

    /// Main effect of factor `i` of `k`.
    pub fn linear(k: usize, i: usize) -> Self {
        let mut powers = vec![0; k];
        powers[i] = 1;
        Self { powers }
    }

    /// Two-factor interaction `x_i x_j`.
    pub fn interaction(k: usize, i: usize, j: usize) -> Self {
        let mut powers = vec![0; k];
        powers[i] += 1;
        powers[j] += 1;
        Self { powers }
    }

    /// Pure square `x_i^2`.
    pub fn square(k: usize, i: usize) -> Self {
        let mut powers = vec![0; k];
        powers[i] = 2;
        Self { powers }
    }

    /// Total degree (0 for the intercept).
    pub fn degree(&self) -> u32 {
        self.powers.iter().map(|&p| p as u32).sum()
    }

    /// Whether this is the intercept.
    pub fn is_intercept(&self) -> bool {
        self.degree() == 0
    }

    /// Whether `self` divides `other` (every power ≤), i.e. `self` is contained in `other`.
    /// Used by the hierarchy rule: a term may not leave a model that still holds a term containing it.
    pub fn divides(&self, other: &Term) -> bool {
        self.powers.len() == other.powers.len() && self.powers.iter().zip(&other.powers).all(|(a, b)| a <= b)
    }

    /// Value of the monomial at point `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.powers.iter().zip(x).map(|(&p, &v)| v.powi(p as i32)).product()
    }

    /// Name from factor names: `1`, `A`, `AB`, `A^2`, `X0X1`.
    pub fn name(&self, factor_names: &[&str]) -> String {
        if self.is_intercept() {
            return "1".to_string();
        }
        let mut s = String::new();
        for (f, &p) in self.powers.iter().enumerate() {
            if p == 0 {
                continue;
            }
            s.push_str(factor_names.get(f).copied().unwrap_or("?"));
            if p > 1 {
                s.push_str(&format!("^{p}"));
            }
        }
        s
    }
}

/// The full quadratic model in Design-Expert order: intercept, main effects, two-factor
/// interactions (AB, AC, …, BC, …), pure squares.
pub fn full_quadratic(k: usize) -> Vec<Term> {
    let mut t = vec![Term::intercept(k)];
    t.extend((0..k).map(|i| Term::linear(k, i)));
    for i in 0..k {
        for j in i + 1..k {
            t.push(Term::interaction(k, i, j));
        }
    }
    t.extend((0..k).map(|i| Term::square(k, i)));
    t
}

/// Intercept plus the main effects of `k` factors.
pub fn main_effects(k: usize) -> Vec<Term> {
    let mut t = vec![Term::intercept(k)];
    t.extend((0..k).map(|i| Term::linear(k, i)));
    t
}

/// Design matrix: one row per run (`points[r]` holds the factor values), one column per term.
pub fn design_matrix(points: &[Vec<f64>], terms: &[Term]) -> DMatrix<f64> {
    DMatrix::from_fn(points.len(), terms.len(), |r, c| terms[c].eval(&points[r]))
}
