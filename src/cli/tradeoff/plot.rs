//! Cost-against-error plots as PNG: one polyline per series on linear or log axes, with tick
//! labels in a 3×5 pixel font of its own (no font file or text crate in the build).

use image::{Rgb, RgbImage};

/// One line in a plot.
pub(super) struct Series {
    /// Legend text (letters, digits and `.-=%λ` draw; others are skipped).
    pub label: String,
    /// (cost, error) points in sweep order.
    pub points: Vec<(f64, f64)>,
}

const W: u32 = 560;
const H: u32 = 360;
const LEFT: u32 = 64;
const RIGHT: u32 = 16;
const TOP: u32 = 16;
const BOTTOM: u32 = 44;
const COLOURS: [[u8; 3]; 6] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
    [255, 127, 14],
    [23, 190, 207],
];

/// Glyph rows (3 bits each, top to bottom) of the characters tick labels and legends use.
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        '=' => [0, 7, 0, 7, 0],
        '%' => [5, 1, 2, 4, 5],
        'e' => [0, 7, 7, 4, 7],
        ' ' => [0; 5],
        c if c.is_ascii_alphabetic() => letter(c.to_ascii_lowercase()),
        'λ' => [4, 2, 2, 5, 5],
        _ => return None,
    })
}

fn letter(c: char) -> [u8; 5] {
    match c {
        'a' => [2, 5, 7, 5, 5],
        'b' => [6, 5, 6, 5, 6],
        'c' => [7, 4, 4, 4, 7],
        'd' => [6, 5, 5, 5, 6],
        'e' => [7, 4, 6, 4, 7],
        'f' => [7, 4, 6, 4, 4],
        'g' => [7, 4, 5, 5, 7],
        'h' => [5, 5, 7, 5, 5],
        'i' => [7, 2, 2, 2, 7],
        'j' => [1, 1, 1, 5, 7],
        'k' => [5, 5, 6, 5, 5],
        'l' => [4, 4, 4, 4, 7],
        'm' => [5, 7, 7, 5, 5],
        'n' => [6, 5, 5, 5, 5],
        'o' => [7, 5, 5, 5, 7],
        'p' => [7, 5, 7, 4, 4],
        'q' => [7, 5, 5, 7, 1],
        'r' => [6, 5, 6, 5, 5],
        's' => [7, 4, 7, 1, 7],
        't' => [7, 2, 2, 2, 2],
        'u' => [5, 5, 5, 5, 7],
        'v' => [5, 5, 5, 5, 2],
        'w' => [5, 5, 7, 7, 5],
        'x' => [5, 5, 2, 5, 5],
        'y' => [5, 5, 2, 2, 2],
        'z' => [7, 1, 2, 4, 7],
        _ => [0; 5],
    }
}

/// Draws `text` with its top-left corner at (x, y), 2× scaled.
fn text(img: &mut RgbImage, x: i32, y: i32, s: &str, colour: [u8; 3]) {
    let mut cx = x;
    for c in s.chars() {
        let Some(rows) = glyph(c) else { continue };
        for (ry, row) in rows.iter().enumerate() {
            for bit in 0..3 {
                if row & (4 >> bit) != 0 {
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        put(img, cx + bit * 2 + dx, y + ry as i32 * 2 + dy, colour);
                    }
                }
            }
        }
        cx += 8;
    }
}

fn put(img: &mut RgbImage, x: i32, y: i32, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgb(c));
    }
}

fn line(img: &mut RgbImage, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).clamp(1, 4096);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        put(img, (x0 + (x1 - x0) * t) as i32, (y0 + (y1 - y0) * t) as i32, c);
    }
}

/// Short number for a tick label.
fn short(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

/// A plot of every series, cost on x and error on y (log x when `log_x`); the axes' names are in
/// the corners. Non-finite points are left out.
pub(super) fn plot(series: &[Series], x_name: &str, y_name: &str, log_x: bool) -> RgbImage {
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    let finite: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_x || *x > 0.0))
        .collect();
    let tx = |x: f64| if log_x { x.log10() } else { x };
    let (mut x_lo, mut x_hi) = finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(tx(p.0)), b.max(tx(p.0)))
    });
    let y_hi = finite.iter().fold(0f64, |a, p| a.max(p.1)).max(1e-9) * 1.08;
    if !(x_hi > x_lo) {
        (x_lo, x_hi) = (x_lo - 0.5, x_lo + 0.5);
    }
    if !x_lo.is_finite() {
        (x_lo, x_hi) = (0.0, 1.0);
    }
    let (px0, px1, py0, py1) = (LEFT as f64, (W - RIGHT) as f64, (H - BOTTOM) as f64, TOP as f64);
    let map = |x: f64, y: f64| {
        (
            px0 + (tx(x) - x_lo) / (x_hi - x_lo) * (px1 - px0),
            py0 + y / y_hi * (py1 - py0),
        )
    };
    let grey = [200, 200, 200];
    let ink = [40, 40, 40];
    line(&mut img, (px0, py0), (px1, py0), ink);
    line(&mut img, (px0, py0), (px0, py1), ink);
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        let y = py0 + f * (py1 - py0);
        line(&mut img, (px0, y), (px1, y), grey);
        text(&mut img, 4, y as i32 - 5, &short(f * y_hi), ink);
        let xv = x_lo + f * (x_hi - x_lo);
        let x = px0 + f * (px1 - px0);
        line(&mut img, (x, py0), (x, py0 + 4.0), ink);
        let label = short(if log_x { 10f64.powf(xv) } else { xv });
        text(&mut img, x as i32 - 4 * label.len() as i32, py0 as i32 + 8, &label, ink);
    }
    text(
        &mut img,
        px1 as i32 - 8 * x_name.len() as i32,
        H as i32 - 14,
        x_name,
        ink,
    );
    text(&mut img, LEFT as i32 + 6, 2, y_name, ink);
    for (k, s) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_x || *x > 0.0))
            .map(|&(x, y)| map(x, y))
            .collect();
        for w in pts.windows(2) {
            line(&mut img, w[0], w[1], c);
        }
        for &(x, y) in &pts {
            for dx in -2..=2 {
                for dy in -2..=2 {
                    put(&mut img, x as i32 + dx, y as i32 + dy, c);
                }
            }
        }
        text(
            &mut img,
            px1 as i32 - 8 * s.label.chars().count() as i32,
            TOP as i32 + 4 + 14 * k as i32,
            &s.label,
            c,
        );
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_draws_its_series_and_survives_bad_points() {
        let s = Series {
            label: "tolerance".into(),
            points: vec![(10.0, 1.0), (100.0, 0.5), (1000.0, 0.1), (f64::NAN, 1.0), (0.0, 2.0)],
        };
        let img = plot(&[s], "triangles", "delta e", true);
        assert_eq!(img.dimensions(), (W, H));
        let blue = img.pixels().filter(|p| p.0 == COLOURS[0]).count();
        assert!(blue > 50, "the series was drawn: {blue}");
        let empty = plot(&[], "x", "y", false);
        assert_eq!(empty.dimensions(), (W, H));
    }
}
