//! The ICAO / ISA standard atmosphere (ICAO Doc 7488/3; `rocket-data.md` §7), to 32 km.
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
    fn is_continuous_at_layer_boundaries() {
        for h in [11_000.0, 20_000.0] {
            let (below, above) = (isa(geometric(h - 1e-6)), isa(geometric(h + 1e-6)));
            assert!((below.pressure_pa - above.pressure_pa).abs() < 1e-3, "p at {h}");
            assert!((below.temperature_k - above.temperature_k).abs() < 1e-6, "T at {h}");
        }
    }

    #[test]
    fn matches_icao_table() {
        // ICAO Doc 7488/3 values at geopotential heights (rocket-data.md §7, checked against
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
