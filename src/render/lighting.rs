//! Sun, sky ambient and exposure, all derived from the sky model.

use crate::model::sky::{PreethamSky, SkyError, SkyParams};
use glam::Vec3;

/// Calibration constant of an incident-light meter (ISO 2720; 250 for a flat receptor).
pub const INCIDENT_METER_C: f64 = 250.0;

/// Exposure value (ISO 100) of overcast daylight, about the light of a sunset: scenes at least
/// this bright are shown as metered; darker ones darker (see [`DARK_ADAPTATION`]).
pub const EV_DAYLIGHT: f32 = 12.0;
/// Share of each stop of light below [`EV_DAYLIGHT`] that the exposure makes up for: 0.5 shows a
/// scene 8 stops darker than daylight (civil dusk) 4 stops darker, so dusk looks like dusk and
/// night like night, as an eye only partly adapted would see them.
pub const DARK_ADAPTATION: f32 = 0.5;

/// How the exposure is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exposure {
    /// Metered from the scene (incident light, with dark adaptation), then shifted by this many
    /// stops (positive = brighter).
    Metered {
        /// Compensation (stops).
        compensation_ev: f32,
    },
    /// A fixed exposure value at ISO 100, the same whatever the sky (for time-lapse sequences).
    Fixed {
        /// EV₁₀₀.
        ev100: f32,
    },
}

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
    /// What an incident-light meter reads for the scene's horizontal illuminance (EV₁₀₀).
    pub metered_ev100: f32,
    /// The exposure value used (EV₁₀₀): higher is darker.
    pub ev100: f32,
}

impl Lighting {
    /// Lighting for the sky `params`, exposed as `exposure` says.
    pub fn new(params: &SkyParams, exposure: Exposure) -> Result<Self, SkyError> {
        let sky = params.sky()?;
        let sun_dir = sky.sun_direction().as_vec3();
        let sun = sky.sun_illuminance_rgb_lux();
        let ambient = sky.sky_irradiance_rgb_lux(24);
        let luminance = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let horizontal_lux = luminance(sun) * sky.sun_direction().y.max(0.0) + luminance(ambient);
        // Metering stops at starlight (about 0.001 lux): the exposure stays finite.
        let metered_ev100 = (horizontal_lux.max(1e-3) * 100.0 / INCIDENT_METER_C).log2() as f32;
        let ev100 = match exposure {
            Exposure::Metered { compensation_ev } => {
                let dark_stops = (EV_DAYLIGHT - metered_ev100).max(0.0);
                metered_ev100 + (1.0 - DARK_ADAPTATION) * dark_stops - compensation_ev
            }
            Exposure::Fixed { ev100 } => ev100,
        };
        Ok(Self {
            sun_dir,
            sun_lux: sun.map(|c| c as f32),
            sky_lux: ambient.map(|c| c as f32),
            metered_ev100,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn lit(elevation_deg: f64) -> Lighting {
        let params = SkyParams {
            turbidity: 3.0,
            sun_elevation_rad: elevation_deg.to_radians(),
            sun_azimuth_rad: 0.0,
        };
        Lighting::new(&params, Exposure::Metered { compensation_ev: 0.0 }).unwrap()
    }

    /// Display brightness (luminance) of a white horizontal surface.
    fn white_ground(l: &Lighting) -> f32 {
        let y = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let lux = y(l.sun_lux) * l.sun_dir.y.max(0.0) + y(l.sky_lux);
        lux / std::f32::consts::PI * l.exposure()
    }

    #[test]
    fn daylight_is_metered_and_dusk_and_night_get_darker() {
        let noon = lit(60.0);
        assert!((noon.metered_ev100 - 15.5).abs() < 1.0, "{}", noon.metered_ev100);
        assert_eq!(noon.ev100, noon.metered_ev100);
        // Metered daylight shows a white surface at the same brightness whatever the sun.
        assert!((white_ground(&lit(20.0)) / white_ground(&noon) - 1.0).abs() < 1e-3);
        let mut last = white_ground(&lit(5.0));
        for elevation in [0.0, -2.0, -4.0, -6.0, -10.0, -18.0] {
            let b = white_ground(&lit(elevation));
            assert!(b < last && b.is_finite() && b >= 0.0, "{elevation}°: {b} after {last}");
            last = b;
        }
        let params = SkyParams {
            turbidity: 3.0,
            sun_elevation_rad: 0.3,
            sun_azimuth_rad: 0.0,
        };
        let fixed = Lighting::new(&params, Exposure::Fixed { ev100: 9.0 }).unwrap();
        assert_eq!(fixed.ev100, 9.0);
    }
}
