//! Constitutive models in the axisymmetric 4-component stress
//! `[σ_r, σ_z, σ_θ, τ_rz]`: linear isotropic elasticity and J2 (von Mises)
//! elastoplasticity with linear isotropic hardening, integrated by radial return
//! (Simo & Hughes, *Computational Inelasticity*, 1998, Box 3.2).

/// An isotropic solid: elastic constants, density and optional J2 plasticity.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name used in files and messages.
    pub name: String,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson ratio ν (−1 < ν < 0.5).
    pub poisson: f64,
    /// Initial (tensile) yield stress Y (Pa); `None`: linear elastic.
    pub yield_stress: Option<f64>,
    /// Linear isotropic hardening modulus H = dσ_y/dε̄_p (Pa).
    pub hardening_modulus: f64,
}

impl Material {
    /// Shear modulus G = E / (2(1+ν)).
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson))
    }

    /// Lamé λ = Eν / ((1+ν)(1−2ν)).
    pub fn lame_lambda(&self) -> f64 {
        let (e, nu) = (self.youngs_modulus, self.poisson);
        e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }

    /// P-wave (constrained) modulus M = λ + 2G.
    pub fn p_wave_modulus(&self) -> f64 {
        self.lame_lambda() + 2.0 * self.shear_modulus()
    }

    /// Dilatational wave speed c = √(M/ρ) (m/s), which sets the explicit time step.
    pub fn wave_speed(&self) -> f64 {
        (self.p_wave_modulus() / self.density).sqrt()
    }

    /// Plane-strain modulus E/(1−ν²) (the sphere's E* on a rigid flat).
    pub fn plane_strain_modulus(&self) -> f64 {
        self.youngs_modulus / (1.0 - self.poisson * self.poisson)
    }

    /// Elastic strain energy density ½ σ:C⁻¹:σ (J/m³) of stress `s`.
    pub fn elastic_energy_density(&self, s: &[f64; 4]) -> f64 {
        let (e, nu) = (self.youngs_modulus, self.poisson);
        let g = self.shear_modulus();
        let tr2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
        let cross = s[0] * s[1] + s[1] * s[2] + s[2] * s[0];
        (tr2 - 2.0 * nu * cross) / (2.0 * e) + s[3] * s[3] / (2.0 * g)
    }

    /// Precompute the constants the stress update needs.
    pub fn update_constants(&self) -> StressUpdate {
        StressUpdate {
            lambda: self.lame_lambda(),
            g: self.shear_modulus(),
            yield_stress: self.yield_stress.unwrap_or(f64::INFINITY),
            hardening: self.hardening_modulus,
        }
    }
}

/// Constants of the stress update of one material (see [`Material::update_constants`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressUpdate {
    lambda: f64,
    g: f64,
    yield_stress: f64,
    hardening: f64,
}

impl StressUpdate {
    /// Update stress `s` by the strain increment `de = [Δε_r, Δε_z, Δε_θ, Δγ_rz]`
    /// (engineering shear) with elastic predictor and radial return. `eps_p` is the
    /// accumulated equivalent plastic strain ε̄_p, updated in place. Returns the
    /// plastic work density increment σ_y Δε̄_p (J/m³), 0 when elastic.
    #[inline]
    pub fn update(&self, s: &mut [f64; 4], eps_p: &mut f64, de: &[f64; 4]) -> f64 {
        let tr = de[0] + de[1] + de[2];
        let lt = self.lambda * tr;
        let g2 = 2.0 * self.g;
        s[0] += lt + g2 * de[0];
        s[1] += lt + g2 * de[1];
        s[2] += lt + g2 * de[2];
        s[3] += self.g * de[3];
        if self.yield_stress.is_infinite() {
            return 0.0;
        }
        let p = (s[0] + s[1] + s[2]) / 3.0;
        let d = [s[0] - p, s[1] - p, s[2] - p];
        let ss = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * s[3] * s[3];
        let q = (1.5 * ss).sqrt();
        let sy = self.yield_stress + self.hardening * *eps_p;
        let f = q - sy;
        if f <= 0.0 {
            return 0.0;
        }
        let dgam = f / (3.0 * self.g + self.hardening);
        let scale = 1.0 - 3.0 * self.g * dgam / q;
        s[0] = p + d[0] * scale;
        s[1] = p + d[1] * scale;
        s[2] = p + d[2] * scale;
        s[3] *= scale;
        *eps_p += dgam;
        (sy + self.hardening * dgam) * dgam
    }
}

/// Von Mises equivalent stress of `s = [σ_r, σ_z, σ_θ, τ_rz]`.
pub fn von_mises(s: &[f64; 4]) -> f64 {
    let p = (s[0] + s[1] + s[2]) / 3.0;
    let d = [s[0] - p, s[1] - p, s[2] - p];
    (1.5 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * s[3] * s[3])).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(y: Option<f64>, h: f64) -> Material {
        Material {
            name: "m".into(),
            density: 1000.0,
            youngs_modulus: 1e9,
            poisson: 0.3,
            yield_stress: y,
            hardening_modulus: h,
        }
    }

    #[test]
    fn radial_return_lands_on_the_hardened_yield_surface() {
        let m = mat(Some(1e7), 1e8);
        let u = m.update_constants();
        let mut s = [0.0; 4];
        let mut ep = 0.0;
        // uniaxial-strain compression in z, big step
        let w = u.update(&mut s, &mut ep, &[0.0, -0.05, 0.0, 0.0]);
        assert!(ep > 0.0 && w > 0.0);
        let sy = 1e7 + 1e8 * ep;
        assert!((von_mises(&s) - sy).abs() < 1e-6 * sy);
    }

    #[test]
    fn elastic_update_is_hookes_law() {
        let m = mat(None, 0.0);
        let u = m.update_constants();
        let mut s = [0.0; 4];
        let mut ep = 0.0;
        u.update(&mut s, &mut ep, &[1e-4, 0.0, 0.0, 2e-4]);
        let lam = m.lame_lambda();
        let g = m.shear_modulus();
        assert!((s[0] - (lam + 2.0 * g) * 1e-4).abs() < 1.0);
        assert!((s[1] - lam * 1e-4).abs() < 1.0);
        assert!((s[3] - g * 2e-4).abs() < 1.0);
        assert_eq!(ep, 0.0);
    }
}
