//! The ICAO / ISA standard atmosphere (ICAO Doc 7488/3; `docs/rocket-data.md` §7), to 32 km.
//!
//! Geometric altitude is converted to geopotential with R_e = 6 356 766 m, as the standard does.

/// Air at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air {
    pub temperature_k: f64,
    pub pressure_pa: f64,
    pub density_kg_m3: f64,
    pub speed_of_sound_m_s: f64,
}

pub const G0_M_S2: f64 = 9.80665;
const R_AIR_J_KG_K: f64 = 287.052_87;
const KAPPA: f64 = 1.4;
const T0_K: f64 = 288.15;
const P0_PA: f64 = 101_325.0;
const R_GEOPOTENTIAL_M: f64 = 6_356_766.0;
const T11_K: f64 = 216.65;

/// The standard atmosphere at geometric altitude `altitude_m` (clamped to [−2 km, 32 km]).
pub fn isa(altitude_m: f64) -> Air {
    let z = altitude_m.clamp(-2000.0, 32_000.0);
    let h = R_GEOPOTENTIAL_M * z / (R_GEOPOTENTIAL_M + z);
    let (temperature_k, pressure_pa) = if h <= 11_000.0 {
        let t = T0_K - 0.0065 * h;
        (t, P0_PA * (t / T0_K).powf(G0_M_S2 / (0.0065 * R_AIR_J_KG_K)))
    } else if h <= 20_000.0 {
        (T11_K, p11_pa() * (-G0_M_S2 * (h - 11_000.0) / (R_AIR_J_KG_K * T11_K)).exp())
    } else {
        let t = T11_K + 0.001 * (h - 20_000.0);
        (t, p20_pa() * (t / T11_K).powf(-G0_M_S2 / (0.001 * R_AIR_J_KG_K)))
    };
    Air {
        temperature_k,
        pressure_pa,
        density_kg_m3: pressure_pa / (R_AIR_J_KG_K * temperature_k),
        speed_of_sound_m_s: (KAPPA * R_AIR_J_KG_K * temperature_k).sqrt(),
    }
}

/// Density and speed of sound, the two things the flight model reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirDensitySound {
    pub density_kg_m3: f64,
    pub speed_of_sound_m_s: f64,
}

/// Spacing of [`AirTable`]'s nodes, m.
const TABLE_STEP_M: f64 = 25.0;

/// The ISA density and speed of sound tabulated with their exact altitude derivatives and read by
/// cubic Hermite interpolation: the same atmosphere to 1e-11 relative (a test checks it), without the
/// `powf` that was 8 % of the flight's right-hand side. Each layer has its own uniform grid whose end
/// nodes sit on the layer boundaries, so the lapse-rate kinks of the standard stay where they are.
#[derive(Debug, Clone)]
pub struct AirTable {
    /// (first node's altitude, node spacing, index of the first node in `nodes`) per layer.
    layers: [(f64, f64, usize); 3],
    /// Geometric altitudes of the layer boundaries (11 and 20 km geopotential).
    bounds: [f64; 2],
    /// (ρ, dρ/dz, a, da/dz) at each node.
    nodes: Vec<[f64; 4]>,
}

fn geometric_m(h_geopotential_m: f64) -> f64 {
    R_GEOPOTENTIAL_M * h_geopotential_m / (R_GEOPOTENTIAL_M - h_geopotential_m)
}

/// ρ, dρ/dz, a, da/dz at geometric altitude `z` inside a layer of lapse rate `lapse_k_m` (per m of
/// geopotential height): hydrostatics dp/dz = −ρ g0 dH/dz with ρ = p/(R T).
fn exact_node(z: f64, lapse_k_m: f64) -> [f64; 4] {
    let air = isa(z);
    let dh_dz = (R_GEOPOTENTIAL_M / (R_GEOPOTENTIAL_M + z)).powi(2);
    let dt_dz = lapse_k_m * dh_dz;
    let dp_dz = -air.density_kg_m3 * G0_M_S2 * dh_dz;
    let t = air.temperature_k;
    let drho_dz = dp_dz / (R_AIR_J_KG_K * t) - air.density_kg_m3 * dt_dz / t;
    let da_dz = air.speed_of_sound_m_s * dt_dz / (2.0 * t);
    [air.density_kg_m3, drho_dz, air.speed_of_sound_m_s, da_dz]
}

impl AirTable {
    pub fn new() -> Self {
        let z11 = geometric_m(11_000.0);
        let z20 = geometric_m(20_000.0);
        let spans = [(-2000.0, z11, -0.0065), (z11, z20, 0.0), (z20, 32_000.0, 0.001)];
        let mut nodes = Vec::new();
        let mut layers = [(0.0, 0.0, 0); 3];
        for (k, &(lo, hi, lapse)) in spans.iter().enumerate() {
            let cells = ((hi - lo) / TABLE_STEP_M).ceil() as usize;
            let step = (hi - lo) / cells as f64;
            layers[k] = (lo, step, nodes.len());
            // A boundary node appears in both layers, each with its own one-sided derivative.
            nodes.extend((0..=cells).map(|i| exact_node(lo + i as f64 * step, lapse)));
        }
        Self { layers, bounds: [z11, z20], nodes }
    }

    /// Density and speed of sound at geometric altitude `altitude_m` (clamped to [−2 km, 32 km]).
    #[inline(always)]
    pub fn at(&self, altitude_m: f64) -> AirDensitySound {
        let z = altitude_m.clamp(-2000.0, 32_000.0);
        let layer = if z < self.bounds[0] {
            0
        } else if z < self.bounds[1] {
            1
        } else {
            2
        };
        let (lo, step, first) = self.layers[layer];
        let last_cell = if layer == 2 { self.nodes.len() - 2 } else { self.layers[layer + 1].2 - 2 };
        let u = (z - lo) / step;
        let i = (first + u as usize).min(last_cell);
        let t = u - (i - first) as f64;
        let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        let (h00, h10, h01, h11) = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t, 3.0 * t2 - 2.0 * t3, t3 - t2);
        AirDensitySound {
            density_kg_m3: h00 * a[0] + h10 * step * a[1] + h01 * b[0] + h11 * step * b[1],
            speed_of_sound_m_s: h00 * a[2] + h10 * step * a[3] + h01 * b[2] + h11 * step * b[3],
        }
    }
}

impl Default for AirTable {
    fn default() -> Self {
        Self::new()
    }
}

/// Pressure at the 11 km tropopause, from the troposphere's law (22 632 Pa).
fn p11_pa() -> f64 {
    P0_PA * (T11_K / T0_K).powf(G0_M_S2 / (0.0065 * R_AIR_J_KG_K))
}

/// Pressure at 20 km geopotential, from the isothermal layer's law (5474.9 Pa).
fn p20_pa() -> f64 {
    p11_pa() * (-G0_M_S2 * 9_000.0 / (R_AIR_J_KG_K * T11_K)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometric(h_geopotential_m: f64) -> f64 {
        R_GEOPOTENTIAL_M * h_geopotential_m / (R_GEOPOTENTIAL_M - h_geopotential_m)
    }

    #[test]
    fn table_matches_the_formulas() {
        // Cubic Hermite on a 25 m grid: the interpolation error is about Δ⁴/384 times the fourth
        // derivative, ≈ 2e-13 relative for a density scale height of 8 km; 1e-11 leaves room.
        let table = AirTable::new();
        for k in 0..=34_000 {
            let z = -2000.0 + k as f64 + 0.37;
            let (exact, fast) = (isa(z), table.at(z));
            assert!((fast.density_kg_m3 / exact.density_kg_m3 - 1.0).abs() < 1e-11, "rho at {z}");
            assert!((fast.speed_of_sound_m_s / exact.speed_of_sound_m_s - 1.0).abs() < 1e-11, "a at {z}");
        }
    }

    #[test]
    fn is_continuous_at_layer_boundaries() {
        for h in [11_000.0, 20_000.0] {
            let (below, above) = (isa(geometric(h - 1e-6)), isa(geometric(h + 1e-6)));
            assert!((below.pressure_pa - above.pressure_pa).abs() < 1e-3, "p at {h}");
            assert!((below.temperature_k - above.temperature_k).abs() < 1e-6, "T at {h}");
        }
    }

    #[test]
    fn matches_icao_table() {
        // ICAO Doc 7488/3 values at geopotential heights (docs/rocket-data.md §7, checked against
        // MathWorks atmosisa there): (H km, T K, p Pa, ρ kg/m³, a m/s). Tolerances are the table's
        // printed precision.
        let table = [
            (0.0, 288.15, 101_325.0, 1.2250, 340.29),
            (1.0, 281.65, 89_875.0, 1.1116, 336.43),
            (5.0, 255.65, 54_020.0, 0.7361, 320.53),
            (11.0, 216.65, 22_632.0, 0.3639, 295.07),
            (20.0, 216.65, 5_475.0, 0.0880, 295.07),
        ];
        for (h_km, t, p, rho, a) in table {
            let air = isa(geometric(h_km * 1000.0));
            assert!((air.temperature_k - t).abs() < 0.01, "T at {h_km} km");
            assert!((air.pressure_pa - p).abs() < 10.0, "p at {h_km} km: {}", air.pressure_pa);
            assert!((air.density_kg_m3 - rho).abs() < 1e-4, "rho at {h_km} km: {}", air.density_kg_m3);
            assert!((air.speed_of_sound_m_s - a).abs() < 0.01, "a at {h_km} km");
        }
    }
}
