//! The text of the pictures, glyph by glyph: each glyph of the embedded
//! font is rasterised once per thread and size, and a string is laid out
//! from the cached glyphs with the font's advances and kerning, as
//! plotters' own `ab_glyph` text drawing lays it out (`FontData::draw` and
//! `estimate_layout` of plotters 0.3.7: each glyph outlined at the origin,
//! at the integer part of the running advance, half the size plus its top
//! bearing down), but with each glyph at its left side bearing from the
//! pen, which plotters leaves out. A tick label, a caption, a number that
//! changes from one picture to the next: all are drawn from glyphs
//! already made.

use std::cell::RefCell;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont};

/// A glyph at one size: its id, its advance and its pixels (offset from
/// the pen (x) and the line's top (y), and coverage 0 to 1, in the order
/// the rasteriser gives them; those below 1/16 left out: no alpha draws
/// them, see `plot_canvas::alpha_level`).
struct Glyph {
    id: GlyphId,
    advance: f32,
    pixels: Vec<(i16, i16, f32)>,
}

/// Least coverage of a glyph pixel kept (half an alpha level of
/// `plot_canvas::ALPHA_LEVELS`).
const MIN_COVERAGE: f32 = 1.0 / 16.0;

/// Glyphs kept per thread and size before that size's cache is emptied
/// (a few hundred characters are used).
const GLYPH_CACHE_MAX: usize = 4096;

/// A multiplicative hash for the small keys of the caches (the standard
/// hasher costs more than the lookups it guards).
#[derive(Default)]
struct MixHasher(u64);

impl Hasher for MixHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.write_u64(u64::from(v));
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x517C_C1B7_2722_0A95);
    }
}

type Map<K, V> = HashMap<K, V, BuildHasherDefault<MixHasher>>;

/// The glyphs and kerning of one size.
#[derive(Default)]
struct SizeCache {
    glyphs: Map<u32, Glyph>,
    kerning: Map<u32, f32>,
}

thread_local! {
    /// Per size (the bits of the `f32` size), its cache.
    static CACHE: RefCell<Vec<(u32, SizeCache)>> = const { RefCell::new(Vec::new()) };
}

/// The embedded font, parsed once; `None` if it cannot be read.
fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(super::plots::FONT).ok())
        .as_ref()
}

impl SizeCache {
    /// The glyph of `c` at `size_px`, from the cache or made now.
    fn glyph(&mut self, font: &FontRef<'static>, size_px: f32, c: char) -> &Glyph {
        if self.glyphs.len() >= GLYPH_CACHE_MAX && !self.glyphs.contains_key(&u32::from(c)) {
            self.glyphs.clear();
        }
        self.glyphs
            .entry(u32::from(c))
            .or_insert_with(|| make_glyph(font, size_px, c))
    }

    /// The kerning between glyphs `a` and `b`.
    fn kern(&mut self, font: &FontRef<'static>, size_px: f32, a: GlyphId, b: GlyphId) -> f32 {
        let key = u32::from(a.0) << 16 | u32::from(b.0);
        if self.kerning.len() >= GLYPH_CACHE_MAX && !self.kerning.contains_key(&key) {
            self.kerning.clear();
        }
        *self
            .kerning
            .entry(key)
            .or_insert_with(|| font.as_scaled(PxScale::from(size_px)).kern(a, b))
    }
}

/// The glyph of `c` at `size_px`, rasterised.
fn make_glyph(font: &FontRef<'static>, size_px: f32, c: char) -> Glyph {
    let scaled = font.as_scaled(size_px);
    let id = scaled.glyph_id(c);
    let mut pixels = Vec::new();
    if let Some(outline) = scaled.outline_glyph(scaled.scaled_glyph(c)) {
        let bounds = outline.px_bounds();
        // The glyph's box starts at its left side bearing from the pen
        // (plotters 0.3.7 puts it at the pen, which shifts every glyph by
        // its bearing: "a n d" for "and").
        let x_shift = bounds.min.x as i32;
        let y_shift = (size_px / 2.0 + bounds.min.y) as i32;
        outline.draw(|x, y, coverage| {
            if coverage >= MIN_COVERAGE {
                pixels.push(((x as i32 + x_shift) as i16, (y as i32 + y_shift) as i16, coverage));
            }
        });
    }
    Glyph {
        id,
        advance: scaled.h_advance(id),
        pixels,
    }
}

/// Calls `each(glyph, pen)` for every glyph of `text` at `size_px` with
/// the pen's position (the advances and kerning before it); `false` if
/// the embedded font cannot be read.
fn layout(size_px: f64, text: &str, mut each: impl FnMut(&Glyph, f32)) -> bool {
    let Some(font) = font() else {
        return false;
    };
    let size = size_px as f32;
    CACHE.with(|cache| {
        let mut cache = cache.borrow_mut();
        let index = match cache.iter().position(|(bits, _)| *bits == size.to_bits()) {
            Some(i) => i,
            None => {
                cache.push((size.to_bits(), SizeCache::default()));
                cache.len() - 1
            }
        };
        let sizes = &mut cache[index].1;
        let mut pen = 0f32;
        let mut previous: Option<GlyphId> = None;
        for c in text.chars() {
            let id = sizes.glyph(font, size, c).id;
            if let Some(p) = previous {
                pen += sizes.kern(font, size, p, id);
            }
            previous = Some(id);
            let glyph = &sizes.glyphs[&u32::from(c)];
            each(glyph, pen);
            pen += glyph.advance;
        }
    });
    true
}

/// The layout box of `text` at `size_px`, as plotters estimates it: the
/// sum of the advances and kerning, and `size / 1.24` high.
pub fn layout_box(size_px: f64, text: &str) -> Option<((i32, i32), (i32, i32))> {
    let mut width = 0f32;
    layout(size_px, text, |glyph, pen| width = pen + glyph.advance).then_some(())?;
    Some(((0, 0), (width as i32, (size_px / 1.24) as i32)))
}

/// Calls `put(x, y, coverage)` for every pixel of `text` at `size_px`
/// with its pen at `(0, 0)`; `false` if the embedded font cannot be read.
pub fn draw(size_px: f64, text: &str, mut put: impl FnMut(i32, i32, f32)) -> bool {
    layout(size_px, text, |glyph, pen| {
        let x_shift = pen as i32;
        for &(x, y, coverage) in &glyph.pixels {
            put(i32::from(x) + x_shift, i32::from(y), coverage);
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The columns of `text`'s pixels drawn at `size_px` with some ink.
    fn ink_columns(size_px: f64, text: &str) -> Vec<i32> {
        let mut columns = Vec::new();
        assert!(draw(size_px, text, |x, _, c| if c > 0.5 {
            columns.push(x)
        }));
        columns.sort_unstable();
        columns.dedup();
        columns
    }

    #[test]
    fn glyphs_sit_at_their_side_bearing_and_strings_follow_the_advances() {
        let font = font().expect("the embedded font reads");
        let size = 26.0;
        let scaled = font.as_scaled(size as f32);
        let bearing = |c: char| scaled.h_side_bearing(scaled.glyph_id(c));
        // One glyph: its ink begins at its left side bearing (within the
        // pixel its anti-aliased edge falls in).
        for c in ['n', 'd', 'T', '1', 'W'] {
            let first = ink_columns(size, &c.to_string())[0];
            assert!(
                (f64::from(first) - f64::from(bearing(c))).abs() <= 1.0,
                "{c}: ink from {first}, bearing {}",
                bearing(c)
            );
        }
        // Two glyphs: the second's ink begins at the first's advance (and
        // the kerning of the pair) plus its own bearing.
        for pair in ["nd", "dn", "an", "Te", "AV", "0."] {
            let mut chars = pair.chars();
            let (a, b) = (chars.next().unwrap(), chars.next().unwrap());
            let pen = scaled.h_advance(scaled.glyph_id(a)) + scaled.kern(scaled.glyph_id(a), scaled.glyph_id(b));
            let alone = ink_columns(size, &b.to_string());
            let together = ink_columns(size, pair);
            let expected = (pen as i32) + alone[0];
            assert!(
                together.contains(&expected) && together.contains(&(expected + alone.len() as i32 / 2)),
                "{pair}: {together:?} lacks the second glyph's ink at {expected}"
            );
        }
        // The layout box is the sum of the advances and kerning.
        let ((_, _), (width, height)) = layout_box(size, "and").unwrap();
        let advances: f32 = "and".chars().map(|c| scaled.h_advance(scaled.glyph_id(c))).sum();
        assert!((width as f32 - advances).abs() <= 1.0, "{width} against {advances}");
        assert_eq!(height, (size / 1.24) as i32);
    }
}
