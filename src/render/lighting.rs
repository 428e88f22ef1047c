//! Sun, sky ambient and exposure, all derived from the sky model.

use crate::model::sky::{PreethamSky, SkyError, direction_from_angles};
use glam::Vec3;

/// Calibration constant of an incident-light meter (ISO 2720; 250 for a flat receptor).
pub const INCIDENT_METER_C: f64 = 250.0;

/// What lights one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// The sky.
    pub sky: PreethamSky,
    /// Unit direction toward the sun.
    pub sun_dir: Vec3,
    /// Sun illuminance at normal incidence (lux, linear sRGB).
    pub sun_lux: [f32; 3],
    /// Sky illuminance on a horizontal surface (lux, linear sRGB).
    pub sky_lux: [f32; 3],
    /// Exposure value at ISO 100 of the scene's horizontal illuminance, compensation included.
    pub ev100: f32,
}

impl Lighting {
    /// Lighting for turbidity and sun angles, exposed like an incident-light meter would, then
    /// shifted by `ev_compensation` stops (positive = brighter).
    pub fn new(
        turbidity: f64,
        sun_elevation_rad: f64,
        sun_azimuth_rad: f64,
        ev_compensation: f32,
    ) -> Result<Self, SkyError> {
        let sky = PreethamSky::new(
            turbidity,
            std::f64::consts::FRAC_PI_2 - sun_elevation_rad,
            sun_azimuth_rad,
        )?;
        let sun_dir = sky.sun_direction().as_vec3();
        let sun = sky.sun_illuminance_rgb_lux();
        let ambient = sky.sky_irradiance_rgb_lux(24);
        let luminance = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let horizontal_lux = luminance(sun) * sky.sun_direction().y.max(0.0) + luminance(ambient);
        // Metering stops at starlight (about 0.001 lux): the exposure stays finite and a night
        // without a moon is dark, as it is.
        let ev100 = (horizontal_lux.max(1e-3) * 100.0 / INCIDENT_METER_C).log2() as f32 - ev_compensation;
        Ok(Self {
            sun_dir,
            sun_lux: sun.map(|c| c as f32),
            sky_lux: ambient.map(|c| c as f32),
            ev100,
            sky,
        })
    }

    /// Display units per cd/m²: `1 / (1.2 · 2^EV₁₀₀)`, the saturation-based exposure of a camera
    /// at ISO 100 (Lagarde & de Rousiers 2014).
    pub fn exposure(&self) -> f32 {
        1.0 / (1.2 * 2f32.powf(self.ev100))
    }
}

/// Unit vector for an elevation above the horizon and an azimuth clockwise from north (rad).
pub fn direction_from_elevation(elevation_rad: f64, azimuth_rad: f64) -> Vec3 {
    direction_from_angles(std::f64::consts::FRAC_PI_2 - elevation_rad, azimuth_rad).as_vec3()
}
