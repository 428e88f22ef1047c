//! Preetham daylight sky (Preetham, Shirley, Smits 1999) and the sun, on the CPU in f64.
//!
//! This is the reference the WGSL port (`shaders/sky.wgsl`) is tested against. Directions are in
//! world space, Y up; azimuths are clockwise from north seen from above, with north = −Z and
//! east = +X. Luminance is absolute (kcd/m²); exposure and tone mapping belong to the renderer.
//!
//! Valid range: turbidity 2–10 (below ≈1.64 the luminance normaliser changes sign, and the fit
//! was made for 2–10), so anything outside is rejected. The model itself is evaluated with the sun
//! at most at the horizon (below it the zenith luminance goes negative and the chromaticity cubic
//! runs away); a sun below the horizon dims the horizon sky by [`twilight_factor`] instead. Views
//! below the horizon see the horizon's values (their `cos θ` is clamped to [`MIN_COS_VIEW`]).

use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI};

/// Lowest turbidity the model accepts (the fit's lower end).
pub const TURBIDITY_MIN: f64 = 2.0;
/// Highest turbidity the model accepts (the fit's upper end).
pub const TURBIDITY_MAX: f64 = 10.0;
/// Smallest `cos θ` of a view used in the Perez function; keeps `e^(B / cos θ)` finite at and
/// below the horizon.
pub const MIN_COS_VIEW: f64 = 1e-3;
/// Sun elevation (degrees, negative) below which the twilight fade stops at its floor.
pub const NIGHT_ELEVATION_DEG: f64 = -18.0;
/// The sky a scene is lit by: the one value sky settings travel in, from the command line or
/// the editor's panel through the render settings to the lighting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyParams {
    /// Atmospheric turbidity, [`TURBIDITY_MIN`]–[`TURBIDITY_MAX`] (2 very clear, 3 clear, 6 hazy).
    pub turbidity: f64,
    /// Sun elevation above the horizon (rad; below 0 the sky dims through twilight).
    pub sun_elevation_rad: f64,
    /// Sun azimuth, clockwise from north (−Z) seen from above (rad).
    pub sun_azimuth_rad: f64,
}

impl Default for SkyParams {
    /// A clear sky with the sun 40° up in the south-east.
    fn default() -> Self {
        Self {
            turbidity: 3.0,
            sun_elevation_rad: 40f64.to_radians(),
            sun_azimuth_rad: 135f64.to_radians(),
        }
    }
}

impl SkyParams {
    /// The Preetham sky for these settings (an error outside the model's range).
    pub fn sky(&self) -> Result<PreethamSky, SkyError> {
        PreethamSky::new(self.turbidity, FRAC_PI_2 - self.sun_elevation_rad, self.sun_azimuth_rad)
    }
}

/// Illuminance of the sun outside the atmosphere at normal incidence (lux).
pub const SOLAR_ILLUMINANCE_LUX: f64 = 128_000.0;
/// Wavelengths (µm) that stand in for linear sRGB's red, green and blue in the sun's
/// attenuation (the dominant wavelengths of the primaries).
pub const RGB_WAVELENGTHS_UM: [f64; 3] = [0.612, 0.549, 0.464];

/// Why a sky could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SkyError {
    /// Turbidity outside [2, 10] or not a number.
    #[error("turbidity must be within 2–10 (the range the Preetham fit covers), got {0}")]
    Turbidity(f64),
    /// An angle that is not a finite number.
    #[error("{field} must be a finite angle, got {value}")]
    Angle {
        /// Which angle.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}

/// A colour as CIE xyY, with `Y` in kcd/m².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xyy {
    /// Chromaticity x.
    pub x: f64,
    /// Chromaticity y.
    pub y: f64,
    /// Luminance (kcd/m²).
    pub luminance_kcd_m2: f64,
}

impl Xyy {
    /// Linear sRGB (D65) in kcd/m²; components outside the gamut are clipped at 0.
    pub fn to_linear_srgb(self) -> [f64; 3] {
        let big_y = self.luminance_kcd_m2;
        if !(self.y > 0.0) || !(big_y > 0.0) {
            return [0.0; 3];
        }
        let big_x = self.x * big_y / self.y;
        let big_z = (1.0 - self.x - self.y) * big_y / self.y;
        [
            3.2406 * big_x - 1.5372 * big_y - 0.4986 * big_z,
            -0.9689 * big_x + 1.8758 * big_y + 0.0415 * big_z,
            0.0557 * big_x - 0.2040 * big_y + 1.0570 * big_z,
        ]
        .map(|c| c.max(0.0))
    }
}

/// Perez coefficients `[A, B, C, D, E]` for turbidity `t`, paper values (4 digits).
pub fn perez_coefficients(t: f64) -> [[f64; 5]; 3] {
    [
        // Y
        [
            0.1787 * t - 1.4630,
            -0.3554 * t + 0.4275,
            -0.0227 * t + 5.3251,
            0.1206 * t - 2.5771,
            -0.0670 * t + 0.3703,
        ],
        // x
        [
            -0.0193 * t - 0.2592,
            -0.0665 * t + 0.0008,
            -0.0004 * t + 0.2125,
            -0.0641 * t - 0.8989,
            -0.0033 * t + 0.0452,
        ],
        // y
        [
            -0.0167 * t - 0.2608,
            -0.0950 * t + 0.0092,
            -0.0079 * t + 0.2102,
            -0.0441 * t - 1.6537,
            -0.0109 * t + 0.0529,
        ],
    ]
}

/// Perez distribution `F(θ, γ) = (1 + A e^(B / cos θ)) (1 + C e^(D γ) + E cos² γ)`.
pub fn perez(c: &[f64; 5], cos_theta: f64, gamma_rad: f64) -> f64 {
    let cos_gamma = gamma_rad.cos();
    (1.0 + c[0] * (c[1] / cos_theta.max(MIN_COS_VIEW)).exp())
        * (1.0 + c[2] * (c[3] * gamma_rad).exp() + c[4] * cos_gamma * cos_gamma)
}

/// Zenith colour for turbidity `t` and sun zenith angle `sun_zenith_rad` (used as given: clamp
/// it to the horizon first).
pub fn zenith(t: f64, sun_zenith_rad: f64) -> Xyy {
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * sun_zenith_rad);
    let luminance = (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192;
    let s = sun_zenith_rad;
    let (s2, s3) = (s * s, s * s * s);
    let t2 = t * t;
    let x = t2 * (0.00166 * s3 - 0.00375 * s2 + 0.00209 * s)
        + t * (-0.02903 * s3 + 0.06377 * s2 - 0.03202 * s + 0.00394)
        + (0.11693 * s3 - 0.21196 * s2 + 0.06052 * s + 0.25886);
    let y = t2 * (0.00275 * s3 - 0.00610 * s2 + 0.00317 * s)
        + t * (-0.04214 * s3 + 0.08970 * s2 - 0.04153 * s + 0.00516)
        + (0.15346 * s3 - 0.26756 * s2 + 0.06670 * s + 0.26688);
    Xyy {
        x,
        y,
        luminance_kcd_m2: luminance,
    }
}

/// Sky luminance scale for a sun at `sun_elevation_rad`: 1 with the sun up, then one decade
/// per 2° of depression (about what twilight measurements show), floored at
/// [`NIGHT_ELEVATION_DEG`]. Continuous at the horizon, never negative.
pub fn twilight_factor(sun_elevation_rad: f64) -> f64 {
    let elevation_deg = sun_elevation_rad.to_degrees().clamp(NIGHT_ELEVATION_DEG, 0.0);
    10f64.powf(elevation_deg / 2.0)
}

/// Unit direction for a zenith angle and an azimuth (clockwise from north = −Z, east = +X).
pub fn direction_from_angles(zenith_rad: f64, azimuth_rad: f64) -> DVec3 {
    let (sin_z, cos_z) = zenith_rad.sin_cos();
    DVec3::new(sin_z * azimuth_rad.sin(), cos_z, -sin_z * azimuth_rad.cos())
}

/// Zenith angle and azimuth (both rad) of a direction; the zero vector reads as the zenith.
pub fn angles_from_direction(dir: DVec3) -> (f64, f64) {
    let d = dir.normalize_or(DVec3::Y);
    let zenith = d.y.clamp(-1.0, 1.0).acos();
    let azimuth = d.x.atan2(-d.z).rem_euclid(2.0 * PI);
    (zenith, azimuth)
}

/// Sun position from latitude, day of year and local solar time (the paper's declination
/// formula; solar time is what a sundial reads, so no equation of time or longitude is needed).
/// Returns (zenith angle, azimuth) in radians.
pub fn sun_from_solar_time(latitude_rad: f64, day_of_year: f64, solar_time_h: f64) -> (f64, f64) {
    let declination = 0.4093 * (2.0 * PI * (day_of_year - 81.0) / 368.0).sin();
    let hour_angle = PI * (solar_time_h - 12.0) / 12.0;
    let (sin_l, cos_l) = latitude_rad.sin_cos();
    let (sin_d, cos_d) = declination.sin_cos();
    let sin_elevation = (sin_l * sin_d + cos_l * cos_d * hour_angle.cos()).clamp(-1.0, 1.0);
    let azimuth = (-hour_angle.sin() * cos_d).atan2(sin_d * cos_l - cos_d * sin_l * hour_angle.cos());
    (FRAC_PI_2 - sin_elevation.asin(), azimuth.rem_euclid(2.0 * PI))
}

/// Relative optical air mass toward a sun at `sun_zenith_rad` (Kasten), clamped at the
/// horizon so it stays finite (≈ 36.5 there).
pub fn air_mass(sun_zenith_rad: f64) -> f64 {
    let z = sun_zenith_rad.clamp(0.0, FRAC_PI_2);
    1.0 / (z.cos() + 0.15 * (93.885 - z.to_degrees()).powf(-1.253))
}

/// Direct-sun transmittance at wavelength `lambda_um` for turbidity `t` and air mass `m`:
/// Rayleigh `exp(−0.008735 m λ^−4.08)` times aerosol `exp(−m β λ^−1.3)`, `β = 0.04608 T − 0.04586`
/// (the corrected forms of the paper's formulas; ozone, gas and water absorption are left out).
pub fn sun_transmittance(lambda_um: f64, t: f64, m: f64) -> f64 {
    let beta = 0.04608 * t - 0.04586;
    let rayleigh = (-0.008735 * m * lambda_um.powf(-4.08)).exp();
    let aerosol = (-m * beta * lambda_um.powf(-1.3)).exp();
    rayleigh * aerosol
}

/// One sky: turbidity and sun position, with everything per-sky precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct PreethamSky {
    turbidity: f64,
    sun_dir: DVec3,
    /// Sun zenith angle used by the model (at most π/2).
    model_sun_zenith_rad: f64,
    coefficients: [[f64; 5]; 3],
    zenith: Xyy,
    /// `F(0, θ_s)` for Y, x, y.
    normalisers: [f64; 3],
    twilight: f64,
}

impl PreethamSky {
    /// A sky for turbidity `turbidity` (2–10) and a sun at `sun_zenith_rad` / `sun_azimuth_rad`.
    /// A sun below the horizon is allowed: the model is clamped there and twilight fades it.
    pub fn new(turbidity: f64, sun_zenith_rad: f64, sun_azimuth_rad: f64) -> Result<Self, SkyError> {
        if !(TURBIDITY_MIN..=TURBIDITY_MAX).contains(&turbidity) {
            return Err(SkyError::Turbidity(turbidity));
        }
        for (field, value) in [("sun zenith angle", sun_zenith_rad), ("sun azimuth", sun_azimuth_rad)] {
            if !value.is_finite() {
                return Err(SkyError::Angle { field, value });
            }
        }
        let sun_dir = direction_from_angles(sun_zenith_rad, sun_azimuth_rad);
        // The zenith angle as a direction sees it, so 100° and 260° agree.
        let (true_zenith, _) = angles_from_direction(sun_dir);
        let model_zenith = true_zenith.min(FRAC_PI_2);
        let coefficients = perez_coefficients(turbidity);
        let zenith = zenith(turbidity, model_zenith);
        let normalisers = coefficients.map(|c| perez(&c, 1.0, model_zenith));
        Ok(Self {
            turbidity,
            sun_dir,
            model_sun_zenith_rad: model_zenith,
            coefficients,
            zenith,
            normalisers,
            twilight: twilight_factor(FRAC_PI_2 - true_zenith),
        })
    }

    /// Atmospheric turbidity, 2–10.
    pub fn turbidity(&self) -> f64 {
        self.turbidity
    }

    /// Unit direction toward the sun.
    pub fn sun_direction(&self) -> DVec3 {
        self.sun_dir
    }

    /// Luminance scale of the twilight fade (1 with the sun up; see [`twilight_factor`]).
    pub fn twilight(&self) -> f64 {
        self.twilight
    }

    /// Sun elevation above the horizon (rad; negative below it).
    pub fn sun_elevation_rad(&self) -> f64 {
        FRAC_PI_2 - self.sun_dir.y.clamp(-1.0, 1.0).acos()
    }

    /// The zenith colour (twilight included).
    pub fn zenith(&self) -> Xyy {
        Xyy {
            luminance_kcd_m2: self.zenith.luminance_kcd_m2 * self.twilight,
            ..self.zenith
        }
    }

    /// Sky colour seen looking along `view_dir` (any length; zero reads as the zenith).
    pub fn sample(&self, view_dir: DVec3) -> Xyy {
        let v = view_dir.normalize_or(DVec3::Y);
        // Below the horizon: the horizon's values, so the function stays finite and continuous.
        let v = if v.y < MIN_COS_VIEW { horizontal(v) } else { v };
        let cos_theta = v.y.max(MIN_COS_VIEW);
        let gamma = v.dot(self.model_sun_dir()).clamp(-1.0, 1.0).acos();
        let ratio = |i: usize| perez(&self.coefficients[i], cos_theta, gamma) / self.normalisers[i];
        Xyy {
            x: self.zenith.x * ratio(1),
            y: self.zenith.y * ratio(2),
            luminance_kcd_m2: (self.zenith.luminance_kcd_m2 * ratio(0) * self.twilight).max(0.0),
        }
    }

    /// Sky colour for a view zenith angle and azimuth (rad).
    pub fn sample_angles(&self, view_zenith_rad: f64, view_azimuth_rad: f64) -> Xyy {
        self.sample(direction_from_angles(view_zenith_rad, view_azimuth_rad))
    }

    /// The sun direction the model uses: the real one, lifted to the horizon when below it.
    fn model_sun_dir(&self) -> DVec3 {
        if self.sun_dir.y < 0.0 {
            horizontal(self.sun_dir)
        } else {
            self.sun_dir
        }
    }

    /// Sun illuminance at normal incidence (lux) as linear sRGB whose luminance is the lux value:
    /// the extraterrestrial sun (taken as white) attenuated per channel. The disc fades out over
    /// the last degree above the horizon, so no direct light ever comes from below it.
    pub fn sun_illuminance_rgb_lux(&self) -> [f64; 3] {
        let m = air_mass(self.model_sun_zenith_rad);
        let setting = smoothstep(0.0, 1f64.to_radians(), self.sun_elevation_rad());
        RGB_WAVELENGTHS_UM.map(|l| SOLAR_ILLUMINANCE_LUX * sun_transmittance(l, self.turbidity, m) * setting)
    }

    /// Sky (not sun) illuminance on a horizontal surface (lux), linear sRGB: the cosine-weighted
    /// integral of the sky over the upper hemisphere, by a midpoint rule on `rings × 4·rings` cells.
    pub fn sky_irradiance_rgb_lux(&self, rings: usize) -> [f64; 3] {
        let rings = rings.max(1);
        let sectors = 4 * rings;
        let d_theta = FRAC_PI_2 / rings as f64;
        let d_phi = 2.0 * PI / sectors as f64;
        let mut sum = [0.0; 3];
        for i in 0..rings {
            let theta = (i as f64 + 0.5) * d_theta;
            let weight = theta.cos() * theta.sin() * d_theta * d_phi;
            for j in 0..sectors {
                let rgb = self.sample_angles(theta, (j as f64 + 0.5) * d_phi).to_linear_srgb();
                for c in 0..3 {
                    sum[c] += rgb[c] * weight;
                }
            }
        }
        // kcd/m² · sr → lux.
        sum.map(|s| s * 1000.0)
    }
}

/// The horizontal unit vector along `v`'s azimuth; north (−Z) when `v` is vertical. The WGSL
/// port has the same fallback.
pub fn horizontal(v: DVec3) -> DVec3 {
    let h = DVec3::new(v.x, 0.0, v.z);
    let len = h.length();
    if len < 1e-12 { DVec3::NEG_Z } else { h / len }
}

/// Hermite step from 0 at `edge0` to 1 at `edge1`.
fn smoothstep(edge0: f64, edge1: f64, x: f64) -> f64 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn zenith_matches_the_reference_check_values() {
        // docs/algorithms.md §5 (paper coefficients).
        let checks = [
            (2.0, 0.0, 15.500672, 0.266740, 0.277200),
            (2.0, 30.0, 5.886743, 0.251421, 0.255924),
            (3.0, 45.0, 7.320358, 0.245678, 0.251476),
            (6.0, 60.0, 9.585270, 0.265468, 0.281789),
            (6.0, 90.0, 1.126200, 0.291686, 0.314924),
        ];
        for (t, deg, big_y, x, y) in checks {
            let z = zenith(t, f64::to_radians(deg));
            assert!(
                rel(z.luminance_kcd_m2, big_y) < 1e-5,
                "T={t} {deg}°: Y {}",
                z.luminance_kcd_m2
            );
            assert!(rel(z.x, x) < 1e-5, "T={t} {deg}°: x {}", z.x);
            assert!(rel(z.y, y) < 1e-5, "T={t} {deg}°: y {}", z.y);
        }
    }

    #[test]
    fn azimuths_run_clockwise_from_north() {
        let at = |az_deg: f64| direction_from_angles(FRAC_PI_2, az_deg.to_radians());
        let close = |a: DVec3, b: DVec3| (a - b).length() < 1e-12;
        assert!(close(at(0.0), DVec3::NEG_Z), "north is −Z");
        assert!(close(at(90.0), DVec3::X), "east is +X");
        assert!(close(at(180.0), DVec3::Z), "south is +Z");
        assert!(close(at(270.0), DVec3::NEG_X), "west is −X");
        assert!(close(direction_from_angles(0.0, 1.0), DVec3::Y));
        for (z, a) in [(0.3, 0.0), (1.2, 2.0), (2.9, 5.5)] {
            let (z2, a2) = angles_from_direction(direction_from_angles(z, a));
            assert!((z - z2).abs() < 1e-12 && (a - a2).abs() < 1e-12);
        }
    }

    #[test]
    fn sun_attenuation_matches_check_values() {
        // Kasten air mass and the corrected Rayleigh and aerosol terms (docs/algorithms.md §5, errata),
        // evaluated by hand from the formulas.
        for (deg, m) in [(0.0, 0.999494), (60.0, 1.992764), (85.0, 10.32308), (90.0, 36.510325)] {
            assert!(
                rel(air_mass(f64::to_radians(deg)), m) < 2e-6,
                "m({deg}°) = {}",
                air_mass(f64::to_radians(deg))
            );
        }
        assert!(rel(sun_transmittance(0.55, 3.0, 1.0), 0.740009) < 2e-6);
        assert!(rel(sun_transmittance(0.464, 6.0, air_mass(60f64.to_radians())), 0.192750) < 2e-6);
    }

    #[test]
    fn twilight_is_continuous_and_positive() {
        assert_eq!(twilight_factor(0.1), 1.0);
        assert_eq!(twilight_factor(0.0), 1.0);
        assert!((twilight_factor(-2f64.to_radians()) - 0.1).abs() < 1e-12);
        assert!(twilight_factor(-90f64.to_radians()) > 0.0);
        assert_eq!(
            twilight_factor(-30f64.to_radians()),
            twilight_factor(-18f64.to_radians())
        );
    }

    #[test]
    fn solar_position_at_the_equinox() {
        // Day 81 has zero declination: at noon on the equator the sun is overhead; at 50°N it
        // stands 40° high in the south; at 6 h it rises in the east.
        let (z, _) = sun_from_solar_time(0.0, 81.0, 12.0);
        assert!(z.abs() < 1e-9);
        let (z, a) = sun_from_solar_time(50f64.to_radians(), 81.0, 12.0);
        assert!((z.to_degrees() - 50.0).abs() < 1e-9 && (a.to_degrees() - 180.0).abs() < 1e-9);
        let (z, a) = sun_from_solar_time(50f64.to_radians(), 81.0, 6.0);
        assert!((z.to_degrees() - 90.0).abs() < 1e-9 && (a.to_degrees() - 90.0).abs() < 1e-9);
    }

    #[test]
    fn the_horizon_sun_is_red_and_the_noon_sun_is_white() {
        let noon = PreethamSky::new(2.0, 0.0, 0.0).unwrap().sun_illuminance_rgb_lux();
        let low = PreethamSky::new(2.0, 88f64.to_radians(), 0.0)
            .unwrap()
            .sun_illuminance_rgb_lux();
        assert!(noon[2] / noon[0] > 0.8, "{noon:?}");
        assert!(low[2] / low[0] < 0.2 && low[0] < noon[0], "{low:?}");
        let below = PreethamSky::new(6.0, 95f64.to_radians(), 0.0)
            .unwrap()
            .sun_illuminance_rgb_lux();
        assert_eq!(below, [0.0; 3]);
        // No direct light from a sun at or just below the horizon (it would shine through the
        // ground onto downward faces).
        for deg in [90.0, 90.5] {
            let s = PreethamSky::new(3.0, f64::to_radians(deg), 0.0).unwrap();
            assert_eq!(s.sun_illuminance_rgb_lux(), [0.0; 3], "{deg}°");
        }
    }
}
