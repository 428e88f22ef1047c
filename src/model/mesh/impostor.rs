//! The impostor level: what stands in for the plant when it is a few dozen pixels tall. Like
//! game engines' tree LOD groups (a few mesh levels, then a billboard), the coarsest level can be
//! crossed billboards: `impostor_views` vertical quads through the trunk axis at evenly spaced
//! yaws, each showing an orthographic view of the plant along its normal, baked into one atlas
//! (albedo with alpha, and tangent-space normals) by the renderer.
//!
//! The model owns the geometry and the data: [`billboard_layout`] places each view's quad and
//! atlas rectangle, [`super::plant::add_impostor`] picks the mesh level to bake from, has an [`ImpostorBake`](super::plant::ImpostorBake)
//! (`super::plant::ImpostorBake`, the renderer's, passed in by the caller: the model never names the renderer) draw the atlas,
//! bleeds colour into the cut-away texels, encodes the PNGs and attaches the [`Impostor`] to
//! the plant as its last level. The export writes it as the last level in every layout.

use glam::Vec3;
use image::RgbaImage;

use crate::model::mesh::CpuMesh;
use crate::model::preset::ImpostorKind;
use crate::model::textures::alpha_coverage::keep_coverage;

/// Texels kept clear around each view in its atlas cell, so neither bilinear taps nor the first
/// few mips of one view reach its neighbour.
pub const CELL_PADDING_PX: u32 = 4;

/// One billboard: a vertical quad through the trunk axis and its rectangle in the atlas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BillboardView {
    /// Unit horizontal direction of increasing u (the baked image's right).
    pub right: Vec3,
    /// Unit horizontal normal: the side the view was baked from (`normal × right` = +Y).
    pub normal: Vec3,
    /// Half the quad's width (m) either side of the trunk axis.
    pub half_width_m: f32,
    /// Height of the quad's lower edge (m).
    pub bottom_m: f32,
    /// Height of the quad's upper edge (m).
    pub top_m: f32,
    /// The view's rectangle in the atlas, `[x, y, width, height]` (px, origin top-left).
    pub rect_px: [u32; 4],
}

impl BillboardView {
    /// The half depth (m) of the slab the orthographic bake sees: every point of `meshes`
    /// lies within it along the normal.
    pub fn depth_m(&self, meshes: &[&CpuMesh]) -> f32 {
        let mut d = 1e-3f32;
        for p in meshes.iter().flat_map(|m| &m.positions) {
            d = d.max(Vec3::from(*p).dot(self.normal).abs());
        }
        1.01 * d
    }
}

/// Billboards for `impostor_views = views`: rounded up to an even count, at least 2 (a
/// renderer cross-fades neighbours on complementary pixels by index parity).
pub fn billboard_count(views: u32) -> u32 {
    (views.max(2) + 1) & !1
}

/// Where every view goes: the atlas side and the billboards.
#[derive(Clone, Debug, PartialEq)]
pub struct ImpostorLayout {
    /// Atlas side (px).
    pub atlas_px: u32,
    /// The billboards, at yaws `k·π / n`.
    pub views: Vec<BillboardView>,
}

/// The billboards for a plant made of `meshes` (one level's bark and leaf cards, plant space:
/// the trunk axis is x = z = 0), `views` of them in an `atlas_px` atlas: a near-square grid of
/// square cells, each view's rectangle as large as its cell allows at the quad's own aspect.
/// The quad's size is rounded to whole texels, so one texel is the same size across it.
pub fn billboard_layout(meshes: &[&CpuMesh], atlas_px: u32, views: u32) -> ImpostorLayout {
    let n = billboard_count(views);
    let columns = (n as f32).sqrt().ceil() as u32;
    let cell = atlas_px / columns;
    let usable = cell.saturating_sub(2 * CELL_PADDING_PX).max(1);
    let (mut bottom, mut top) = (0.0f32, 1e-3f32);
    for p in meshes.iter().flat_map(|m| &m.positions) {
        bottom = bottom.min(p[1]);
        top = top.max(p[1]);
    }
    let views = (0..n)
        .map(|k| {
            let yaw = k as f32 * std::f32::consts::PI / n as f32;
            let (s, c) = yaw.sin_cos();
            let right = Vec3::new(c, 0.0, s);
            let normal = Vec3::new(-s, 0.0, c);
            let mut half_width = 1e-3f32;
            for p in meshes.iter().flat_map(|m| &m.positions) {
                half_width = half_width.max(Vec3::from(*p).dot(right).abs());
            }
            let height = top - bottom;
            let px_per_m = usable as f32 / (2.0 * half_width).max(height);
            let w = ((2.0 * half_width * px_per_m).ceil() as u32).clamp(1, usable);
            let h = ((height * px_per_m).ceil() as u32).clamp(1, usable);
            let (col, row) = (k % columns, k / columns);
            BillboardView {
                right,
                normal,
                half_width_m: w as f32 / (2.0 * px_per_m),
                bottom_m: bottom,
                top_m: bottom + h as f32 / px_per_m,
                rect_px: [
                    col * cell + CELL_PADDING_PX + (usable - w) / 2,
                    row * cell + CELL_PADDING_PX + (usable - h),
                    w,
                    h,
                ],
            }
        })
        .collect();
    ImpostorLayout { atlas_px, views }
}

impl ImpostorLayout {
    /// The quads: four corners per view (lower left, lower right, upper right, upper left seen
    /// from the normal's side), the view's normal, a tangent along `right` (w = 1: the
    /// bitangent `n × t` is +Y, the image's up) and the view's atlas rectangle as UVs.
    pub fn quads(&self) -> CpuMesh {
        let mut mesh = CpuMesh::default();
        let atlas = self.atlas_px as f32;
        for v in &self.views {
            let base = mesh.positions.len() as u32;
            let [x, y, w, h] = v.rect_px.map(|c| c as f32 / atlas);
            let side = v.right * v.half_width_m;
            let up = |height: f32| Vec3::new(0.0, height, 0.0);
            let corners = [
                (up(v.bottom_m) - side, [x, y + h]),
                (up(v.bottom_m) + side, [x + w, y + h]),
                (up(v.top_m) + side, [x + w, y]),
                (up(v.top_m) - side, [x, y]),
            ];
            for (p, uv) in corners {
                mesh.positions.push(p.to_array());
                mesh.normals.push(v.normal.to_array());
                mesh.tangents.push(v.right.extend(1.0).to_array());
                mesh.uvs.push(uv);
            }
            mesh.indices.extend([0, 1, 2, 0, 2, 3].map(|i| base + i));
        }
        mesh
    }
}

/// A baked impostor: the last level of a plant.
#[derive(Clone, Debug, PartialEq)]
pub struct Impostor {
    /// What kind it is.
    pub kind: ImpostorKind,
    /// The billboards (POSITION, NORMAL, TANGENT, TEXCOORD_0; double-sided).
    pub mesh: CpuMesh,
    /// Where each view is.
    pub layout: ImpostorLayout,
    /// The atlas's albedo (sRGB) with coverage in alpha, as PNG.
    pub albedo_png: Vec<u8>,
    /// The atlas's tangent-space normals (glTF's convention, linear), as PNG.
    pub normal_png: Vec<u8>,
    /// Plant height on screen (px) below which the impostor is drawn.
    pub below_px: f32,
    /// The mesh level the atlas was baked from.
    pub baked_from_level: usize,
}

impl Impostor {
    /// Bytes of the two PNGs.
    pub fn texture_bytes(&self) -> usize {
        self.albedo_png.len() + self.normal_png.len()
    }
}

/// Gives every cut-away texel (albedo alpha 0) the colour and normal (with the normal's alpha,
/// the leaf share) of the covered texels nearest it (rings of 4-neighbour averages, then the
/// mean of everything covered): bilinear taps and a viewer's mips at the silhouette then blend
/// the plant's own colour, not black (no dark halo). The albedo's alpha is left as it is.
pub fn bleed_into_cut_away(mut albedo: RgbaImage, mut normal: RgbaImage) -> (RgbaImage, RgbaImage) {
    let (w, h) = albedo.dimensions();
    let idx = |x: u32, y: u32| (y * w + x) as usize;
    let mut filled: Vec<bool> = albedo.pixels().map(|p| p[3] > 0).collect();
    let mut frontier: Vec<(u32, u32)> = Vec::new();
    for _ in 0..16 {
        frontier.clear();
        for y in 0..h {
            for x in 0..w {
                if filled[idx(x, y)] {
                    continue;
                }
                let near = [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)].into_iter().any(|(dx, dy)| {
                    let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                    nx >= 0 && ny >= 0 && (nx as u32) < w && (ny as u32) < h && filled[idx(nx as u32, ny as u32)]
                });
                if near {
                    frontier.push((x, y));
                }
            }
        }
        if frontier.is_empty() {
            break;
        }
        let mut updates = Vec::with_capacity(frontier.len());
        for &(x, y) in &frontier {
            let (mut a, mut n, mut count) = ([0u32; 3], [0u32; 4], 0u32);
            for (dx, dy) in [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)] {
                let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                if nx < 0 || ny < 0 || nx as u32 >= w || ny as u32 >= h || !filled[idx(nx as u32, ny as u32)] {
                    continue;
                }
                let (pa, pn) = (
                    albedo.get_pixel(nx as u32, ny as u32),
                    normal.get_pixel(nx as u32, ny as u32),
                );
                for c in 0..3 {
                    a[c] += pa[c] as u32;
                }
                for c in 0..4 {
                    n[c] += pn[c] as u32;
                }
                count += 1;
            }
            updates.push((x, y, a.map(|v| (v / count) as u8), n.map(|v| (v / count) as u8)));
        }
        for (x, y, a, n) in updates {
            let (pa, pn) = (albedo.get_pixel_mut(x, y), normal.get_pixel_mut(x, y));
            pa.0[..3].copy_from_slice(&a);
            pn.0.copy_from_slice(&n);
            filled[idx(x, y)] = true;
        }
    }
    // Farther texels take the mean of what is covered (and a flat normal when nothing is).
    let (mut a, mut n, mut count) = ([0u64; 3], [0u64; 4], 0u64);
    for (pa, pn) in albedo.pixels().zip(normal.pixels()).filter(|(p, _)| p[3] > 0) {
        for c in 0..3 {
            a[c] += pa[c] as u64;
        }
        for c in 0..4 {
            n[c] += pn[c] as u64;
        }
        count += 1;
    }
    let (ma, mn) = if count == 0 {
        ([0, 0, 0], [128, 128, 255, 0])
    } else {
        (a.map(|v| (v / count) as u8), n.map(|v| (v / count) as u8))
    };
    for (i, (pa, pn)) in albedo.pixels_mut().zip(normal.pixels_mut()).enumerate() {
        if !filled[i] {
            pa.0[..3].copy_from_slice(&ma);
            pn.0.copy_from_slice(&mn);
        }
    }
    (albedo, normal)
}

/// `albedo` with each view's alpha rescaled so the share of its rectangle an alpha test at ½
/// keeps (glTF MASK, the material's cutoff) is the plant's true coverage there (the mean alpha
/// of the filtered bake): thin twigs a texel covers a quarter of would otherwise all vanish,
/// and the far silhouette would be thinner than the plant's.
pub fn keep_true_coverage(mut albedo: RgbaImage, layout: &ImpostorLayout) -> RgbaImage {
    for v in &layout.views {
        let [x, y, w, h] = v.rect_px;
        let rect = image::imageops::crop_imm(&albedo, x, y, w, h).to_image();
        let mean = rect.pixels().map(|p| p[3] as f32 / 255.0).sum::<f32>() / (w * h).max(1) as f32;
        let kept = keep_coverage(&rect, 0.5, mean);
        image::imageops::replace(&mut albedo, &kept, x as i64, y as i64);
    }
    albedo
}

/// `img` as PNG bytes (the same bytes for the same pixels).
pub(crate) fn encode_png(img: &RgbaImage) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    img.write_with_encoder(image::codecs::png::PngEncoder::new(&mut out))
        .map_err(|e| format!("encoding the impostor atlas as PNG failed: {e}"))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> CpuMesh {
        CpuMesh {
            positions: vec![[-1.0, 0.0, -0.5], [2.0, 4.0, 0.5]],
            ..CpuMesh::default()
        }
    }

    #[test]
    fn billboards_cover_the_plant_and_fit_their_cells() {
        let mesh = cube();
        let layout = billboard_layout(&[&mesh], 1024, 4);
        assert_eq!(layout.views.len(), 4);
        for (k, v) in layout.views.iter().enumerate() {
            assert!((v.normal.cross(v.right) - Vec3::Y).length() < 1e-6);
            for p in &mesh.positions {
                assert!(Vec3::from(*p).dot(v.right).abs() <= v.half_width_m + 1e-5, "view {k}");
                assert!(p[1] >= v.bottom_m && p[1] <= v.top_m + 1e-5);
            }
            let [x, y, w, h] = v.rect_px;
            let (col, row) = (k as u32 % 2, k as u32 / 2);
            assert!(x >= col * 512 + CELL_PADDING_PX && x + w + CELL_PADDING_PX <= (col + 1) * 512);
            assert!(y >= row * 512 + CELL_PADDING_PX && y + h + CELL_PADDING_PX <= (row + 1) * 512);
            // One texel is as wide as it is tall.
            let (mx, my) = (2.0 * v.half_width_m / w as f32, (v.top_m - v.bottom_m) / h as f32);
            assert!((mx / my - 1.0).abs() < 1e-4, "{mx} {my}");
        }
        let quads = layout.quads();
        assert_eq!(quads.triangle_count(), 8);
        quads.sanity_check().unwrap();
    }

    #[test]
    fn bleeding_fills_cut_away_colour_and_keeps_alpha() {
        let mut albedo = RgbaImage::new(8, 8);
        let normal = RgbaImage::new(8, 8);
        albedo.put_pixel(2, 2, image::Rgba([200, 100, 50, 255]));
        let (a, _) = bleed_into_cut_away(albedo, normal);
        assert_eq!(a.get_pixel(7, 7).0, [200, 100, 50, 0]);
        assert_eq!(a.get_pixel(2, 2).0, [200, 100, 50, 255]);
    }
}
