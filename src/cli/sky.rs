//! `sylva sky`: the Preetham sky's colour in one view direction.

use super::{Failure, check_finite, check_range};
use crate::model::sky::{PreethamSky, sun_from_solar_time};
use clap::Args;

/// Arguments of `sylva sky`.
#[derive(Debug, Args)]
pub struct SkyArgs {
    /// Atmospheric turbidity, 2–10 (2 = very clear, 10 = hazy).
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub turbidity: f64,
    /// Sun zenith angle (degrees; 0 = overhead, 90 = on the horizon, more = below it).
    #[arg(
        long,
        required_unless_present = "latitude_deg",
        conflicts_with = "latitude_deg",
        allow_negative_numbers = true
    )]
    pub sun_zenith_deg: Option<f64>,
    /// Sun azimuth (degrees clockwise from north).
    #[arg(
        long,
        default_value_t = 0.0,
        conflicts_with = "latitude_deg",
        allow_negative_numbers = true
    )]
    pub sun_azimuth_deg: f64,
    /// Instead of the sun's angles: place, day and time.
    #[command(flatten)]
    pub solar_time: SolarTimeArgs,
    /// View zenith angle (degrees; 0 = straight up).
    #[arg(long, allow_negative_numbers = true)]
    pub view_zenith_deg: f64,
    /// View azimuth (degrees clockwise from north).
    #[arg(long, allow_negative_numbers = true)]
    pub view_azimuth_deg: f64,
    /// Print one JSON object {x, y, Y, rgb} instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The sun from where and when: `--latitude-deg`, `--day-of-year`, `--solar-time-h` (all three
/// or none), for `sylva sky` and `sylva render`.
#[derive(Debug, Args)]
pub struct SolarTimeArgs {
    /// Instead of the sun's angles: latitude (degrees, north positive) ...
    #[arg(long, requires_all = ["day_of_year", "solar_time_h"], allow_negative_numbers = true)]
    pub latitude_deg: Option<f64>,
    /// ... day of the year (1–366) ...
    #[arg(long, requires = "latitude_deg", allow_negative_numbers = true)]
    pub day_of_year: Option<f64>,
    /// ... and local solar time (hours, 0–24, 12 = solar noon: sundial time, not clock time).
    #[arg(long, requires = "latitude_deg", allow_negative_numbers = true)]
    pub solar_time_h: Option<f64>,
}

impl SolarTimeArgs {
    /// The sun's zenith angle and azimuth (rad), when the three flags were given; checked.
    pub fn sun_angles(&self) -> Result<Option<(f64, f64)>, Failure> {
        let (Some(lat), Some(day), Some(hours)) = (self.latitude_deg, self.day_of_year, self.solar_time_h) else {
            return Ok(None);
        };
        check_range("--latitude-deg", lat, -90.0, 90.0)?;
        check_range("--day-of-year", day, 1.0, 366.0)?;
        check_range("--solar-time-h", hours, 0.0, 24.0)?;
        Ok(Some(sun_from_solar_time(lat.to_radians(), day, hours)))
    }
}

/// The sun's zenith angle and azimuth (rad) from either form of the arguments.
pub(crate) fn sun_angles(a: &SkyArgs) -> Result<(f64, f64), Failure> {
    match a.solar_time.sun_angles()? {
        Some(angles) => Ok(angles),
        None => {
            let zenith = a.sun_zenith_deg.unwrap_or(0.0);
            check_range("--sun-zenith-deg", zenith, 0.0, 180.0)?;
            check_finite("--sun-azimuth-deg", a.sun_azimuth_deg)?;
            Ok((zenith.to_radians(), a.sun_azimuth_deg.to_radians()))
        }
    }
}

/// Runs `sylva sky`.
pub(crate) fn run(a: &SkyArgs) -> Result<(), Failure> {
    check_range("--turbidity", a.turbidity, 2.0, 10.0)?;
    let (sun_zenith, sun_azimuth) = sun_angles(a)?;
    check_range("--view-zenith-deg", a.view_zenith_deg, 0.0, 180.0)?;
    check_finite("--view-azimuth-deg", a.view_azimuth_deg)?;
    // Every input is checked above; a sky error left would be the model's own reason.
    let sky = PreethamSky::new(a.turbidity, sun_zenith, sun_azimuth).map_err(Failure::input)?;
    let s = sky.sample_angles(a.view_zenith_deg.to_radians(), a.view_azimuth_deg.to_radians());
    let rgb = s.to_linear_srgb();
    if a.json {
        let v = serde_json::json!({ "x": s.x, "y": s.y, "Y": s.luminance_kcd_m2, "rgb": rgb });
        println!("{v}");
    } else {
        println!(
            "x {:.6}  y {:.6}  Y {:.6} kcd/m²  linear sRGB {:.6} {:.6} {:.6} kcd/m²",
            s.x, s.y, s.luminance_kcd_m2, rgb[0], rgb[1], rgb[2]
        );
        if sky.sun_elevation_rad() < 0.0 {
            println!(
                "(sun {:.2}° below the horizon: model at the horizon, twilight-faded)",
                -sky.sun_elevation_rad().to_degrees()
            );
        }
    }
    Ok(())
}
