//! The paper's printed tables as the audit reads them (rows of `paper_tables/*.csv`).

use crate::audit::printed::Printed;
use crate::paper::read_csv;
use serde::Deserialize;
use std::path::PathBuf;

/// Table 2: one PB factor.
#[derive(Debug, Clone, Deserialize)]
pub struct FactorRow {
    /// `X0` … `X7`.
    pub symbol: String,
    /// `rolling_friction` or `surface_energy`.
    pub parameter: String,
    /// Material pair.
    pub pair: String,
    /// Low level (actual units).
    pub low: f64,
    /// High level.
    pub high: f64,
    /// Unit.
    pub unit: String,
}

/// Table 4 row.
#[derive(Debug, Clone, Deserialize)]
pub struct FrictionRow {
    /// Material pair.
    pub pair: String,
    /// Tilt angles (deg).
    pub alpha1_deg: f64,
    /// Tilt angle 2.
    pub alpha2_deg: f64,
    /// Tilt angle 3.
    pub alpha3_deg: f64,
    /// Printed μ.
    pub mu: Printed,
    /// Approach speed (m/s).
    pub v_app_m_s: f64,
    /// Rebound speed (m/s).
    pub v_off_m_s: f64,
    /// Printed e.
    pub e: Printed,
}

/// Table 5 row.
#[derive(Debug, Clone, Deserialize)]
pub struct BulkRow {
    /// Powder.
    pub powder: String,
    /// Empty cylinder (g).
    pub empty_g: f64,
    /// Full cylinder (g).
    pub full_g: f64,
    /// Volume (ml).
    pub volume_ml: f64,
    /// Printed bulk density (g/cm3).
    pub bulk_density_g_cm3: Printed,
}

/// Table 6 row (actual units for X0..X7, coded dummies).
#[derive(Debug, Clone, Deserialize)]
#[allow(non_snake_case)]
pub struct PbRow {
    /// Run number.
    pub run: usize,
    /// Factor X0.
    pub X0: f64,
    /// Factor X1.
    pub X1: f64,
    /// Factor X2.
    pub X2: f64,
    /// Factor X3.
    pub X3: f64,
    /// Factor X4.
    pub X4: f64,
    /// Factor X5.
    pub X5: f64,
    /// Factor X6.
    pub X6: f64,
    /// Factor X7.
    pub X7: f64,
    /// Dummy A.
    pub A: f64,
    /// Dummy B.
    pub B: f64,
    /// Dummy C.
    pub C: f64,
    /// AOR (deg), printed.
    pub aor_deg: Printed,
}

impl PbRow {
    /// X0..X7 in order.
    pub fn factors(&self) -> [f64; 8] {
        [self.X0, self.X1, self.X2, self.X3, self.X4, self.X5, self.X6, self.X7]
    }
}

/// ANOVA table row (Tables 7, 9).
#[derive(Debug, Clone, Deserialize)]
pub struct AnovaRowPrinted {
    /// Source.
    pub source: String,
    /// Sum of squares (R² and adjusted R² rows carry their value here).
    pub sum_sq: Printed,
    /// df.
    pub df: Option<Printed>,
    /// Mean square.
    pub mean_sq: Option<Printed>,
    /// F-value.
    pub f_value: Option<Printed>,
    /// p-value.
    pub p_value: Option<Printed>,
    /// `significant` or `-`.
    pub remark: Option<String>,
}

/// Table 8 row.
#[derive(Debug, Clone, Deserialize)]
#[allow(non_snake_case)]
pub struct BbdRow {
    /// Run number.
    pub run: usize,
    /// X0.
    pub X0: f64,
    /// X1.
    pub X1: f64,
    /// X5.
    pub X5: f64,
    /// AOR (deg).
    pub aor_deg: Printed,
}

/// Eq. 25 / 26 coefficient.
#[derive(Debug, Clone, Deserialize)]
pub struct CoefRow {
    /// Term (`1`, `X0`, `X0X1`, `A`, `AB` …).
    pub term: String,
    /// Printed coefficient.
    pub coefficient: Printed,
}

/// Table 10 row.
#[derive(Debug, Clone, Deserialize)]
pub struct GaRow {
    /// Coded variable.
    pub coded: String,
    /// Real factor.
    pub real: String,
    /// Coded max.
    pub coded_max: f64,
    /// Coded min.
    pub coded_min: f64,
    /// Optimal coded value.
    pub coded_optimal: f64,
    /// Printed real value.
    pub real_value: Printed,
}

/// Table 11 row.
#[derive(Debug, Clone, Deserialize)]
pub struct AorExpRow {
    /// Powder.
    pub powder: String,
    /// Group 1 (deg).
    pub group1_deg: f64,
    /// Group 2.
    pub group2_deg: f64,
    /// Group 3.
    pub group3_deg: f64,
    /// Printed average.
    pub average_deg: Printed,
}

/// Table 12 row.
#[derive(Debug, Clone, Deserialize)]
pub struct AorSimRow {
    /// Material.
    pub material: String,
    /// x+ reading (deg).
    pub x_plus_deg: f64,
    /// x− reading.
    pub x_minus_deg: f64,
    /// y+ reading.
    pub y_plus_deg: f64,
    /// y− reading.
    pub y_minus_deg: f64,
    /// Printed average.
    pub average_deg: Printed,
    /// Experimental AOR (deg).
    pub experimental_deg: f64,
    /// Printed error (%).
    pub error_pct: Printed,
}

/// Table 13 row.
#[derive(Debug, Clone, Deserialize)]
pub struct SurfaceRow {
    /// Powder.
    pub powder: String,
    /// Experimental std.
    pub experiment_std: f64,
    /// Printed improvement (%), empty for PEEK.
    pub experiment_improvement_pct: Option<Printed>,
    /// Simulated std.
    pub simulation_std: f64,
    /// Printed improvement (%).
    pub simulation_improvement_pct: Option<Printed>,
}

/// Table 1 row.
#[derive(Debug, Clone, Deserialize)]
pub struct MaterialRow {
    /// Material.
    pub material: String,
    /// E (GPa).
    pub youngs_modulus_gpa: f64,
    /// Poisson ratio.
    pub poisson: f64,
    /// Density (kg/m3).
    pub density_kg_m3: f64,
    /// Reference.
    pub reference: String,
}

/// Table 3 row.
#[derive(Debug, Clone, Deserialize)]
pub struct PsdRow {
    /// D10 / D50 / D90.
    pub quantile: String,
    /// PEEK diameter (µm).
    pub peek_um: f64,
    /// CF length (µm).
    pub cf_um: f64,
}

/// A number from the running text.
#[derive(Debug, Clone, Deserialize)]
pub struct TextValue {
    /// Key.
    pub key: String,
    /// Printed value.
    pub value: Printed,
    /// Where.
    pub location: String,
}

/// Everything the audit reads.
#[derive(Debug, Clone)]
pub struct PaperInputs {
    /// Table 1.
    pub materials: Vec<MaterialRow>,
    /// Table 2.
    pub factors: Vec<FactorRow>,
    /// Table 3.
    pub psd: Vec<PsdRow>,
    /// Table 4.
    pub friction: Vec<FrictionRow>,
    /// Table 5.
    pub bulk: Vec<BulkRow>,
    /// Table 6.
    pub pb: Vec<PbRow>,
    /// Table 7.
    pub pb_anova: Vec<AnovaRowPrinted>,
    /// Table 8.
    pub bbd: Vec<BbdRow>,
    /// Table 9.
    pub bbd_anova: Vec<AnovaRowPrinted>,
    /// Eq. 25.
    pub eq25: Vec<CoefRow>,
    /// Eq. 26.
    pub eq26: Vec<CoefRow>,
    /// Table 10.
    pub ga: Vec<GaRow>,
    /// Table 11.
    pub aor_exp: Vec<AorExpRow>,
    /// Table 12.
    pub aor_sim: Vec<AorSimRow>,
    /// Table 13.
    pub surface: Vec<SurfaceRow>,
    /// Numbers from the text.
    pub text: Vec<TextValue>,
}

/// File names of the tables, as under `paper_tables/`.
pub const FILES: [&str; 16] = [
    "table01_materials.csv",
    "table02_pb_factors.csv",
    "table03_psd.csv",
    "table04_friction_restitution.csv",
    "table05_bulk_density.csv",
    "table06_pb_design.csv",
    "table07_pb_anova.csv",
    "table08_bbd_design.csv",
    "table09_bbd_anova.csv",
    "eq25_actual_coefficients.csv",
    "eq26_coded_coefficients.csv",
    "table10_ga_optimum.csv",
    "table11_aor_experiment.csv",
    "table12_aor_simulation.csv",
    "table13_surface_std.csv",
    "text_values.csv",
];

impl PaperInputs {
    /// Load every table; `path` maps a file name of [`FILES`] to its location.
    pub fn load(path: &dyn Fn(&str) -> PathBuf) -> anyhow::Result<Self> {
        Ok(Self {
            materials: read_csv(&path(FILES[0]))?,
            factors: read_csv(&path(FILES[1]))?,
            psd: read_csv(&path(FILES[2]))?,
            friction: read_csv(&path(FILES[3]))?,
            bulk: read_csv(&path(FILES[4]))?,
            pb: read_csv(&path(FILES[5]))?,
            pb_anova: read_csv(&path(FILES[6]))?,
            bbd: read_csv(&path(FILES[7]))?,
            bbd_anova: read_csv(&path(FILES[8]))?,
            eq25: read_csv(&path(FILES[9]))?,
            eq26: read_csv(&path(FILES[10]))?,
            ga: read_csv(&path(FILES[11]))?,
            aor_exp: read_csv(&path(FILES[12]))?,
            aor_sim: read_csv(&path(FILES[13]))?,
            surface: read_csv(&path(FILES[14]))?,
            text: read_csv(&path(FILES[15]))?,
        })
    }

    /// A text value by key.
    pub fn text_value(&self, key: &str) -> anyhow::Result<Printed> {
        self.text
            .iter()
            .find(|t| t.key == key)
            .map(|t| t.value)
            .ok_or_else(|| anyhow::anyhow!("text_values.csv has no key `{key}`"))
    }

    /// A Table 2 factor by symbol.
    pub fn factor(&self, symbol: &str) -> anyhow::Result<&FactorRow> {
        self.factors
            .iter()
            .find(|f| f.symbol == symbol)
            .ok_or_else(|| anyhow::anyhow!("table02 has no factor `{symbol}`"))
    }
}
