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
use std::rc::Rc;
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, GlyphId, ScaleFont};

/// A glyph's pixels: offset from the pen (x) and the line's top (y), and
/// coverage 0 to 1, in the order the rasteriser gives them.
type Pixels = Rc<Vec<(i16, i16, f32)>>;

/// Glyphs kept per thread before the cache is emptied (a few sizes of a
/// few hundred characters are used).
const GLYPH_CACHE_MAX: usize = 4096;

thread_local! {
    static GLYPHS: RefCell<HashMap<(char, u32), Pixels>> = RefCell::new(HashMap::new());
}

/// The embedded font, parsed once; `None` if it cannot be read.
fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(super::plots::FONT).ok())
        .as_ref()
}

/// The layout box of `text` at `size_px`, as plotters estimates it: the
/// sum of the advances and kerning, and `size / 1.24` high.
pub fn layout_box(size_px: f64, text: &str) -> Option<((i32, i32), (i32, i32))> {
    let font = font()?.as_scaled(size_px as f32);
    let mut width = 0f32;
    let mut previous: Option<GlyphId> = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        width += font.h_advance(id);
        if let Some(p) = previous {
            width += font.kern(p, id);
        }
        previous = Some(id);
    }
    Some(((0, 0), (width as i32, (size_px / 1.24) as i32)))
}

/// The pixels of `c` at `size_px`, from the cache or made now.
fn glyph(font: &FontRef<'static>, size_px: f64, c: char) -> Pixels {
    let key = (c, (size_px as f32).to_bits());
    if let Some(p) = GLYPHS.with(|g| g.borrow().get(&key).cloned()) {
        return p;
    }
    let scaled = font.as_scaled(size_px as f32);
    let mut pixels = Vec::new();
    if let Some(outline) = scaled.outline_glyph(scaled.scaled_glyph(c)) {
        let bounds = outline.px_bounds();
        // The glyph's box starts at its left side bearing from the pen
        // (plotters 0.3.7 puts it at the pen, which shifts every glyph by
        // its bearing: "a n d" for "and").
        let x_shift = bounds.min.x as i32;
        let y_shift = ((size_px as f32) / 2.0 + bounds.min.y) as i32;
        outline.draw(|x, y, coverage| {
            pixels.push(((x as i32 + x_shift) as i16, (y as i32 + y_shift) as i16, coverage));
        });
    }
    let pixels = Rc::new(pixels);
    GLYPHS.with(|g| {
        let mut cache = g.borrow_mut();
        if cache.len() >= GLYPH_CACHE_MAX {
            cache.clear();
        }
        cache.insert(key, Rc::clone(&pixels));
    });
    pixels
}

/// Calls `put(x, y, coverage)` for every pixel of `text` at `size_px`
/// with its pen at `(0, 0)`; `false` if the embedded font cannot be read.
pub fn draw(size_px: f64, text: &str, mut put: impl FnMut(i32, i32, f32)) -> bool {
    let Some(font) = font() else {
        return false;
    };
    let scaled = font.as_scaled(size_px as f32);
    let mut pen = 0f32;
    let mut previous: Option<char> = None;
    for c in text.chars() {
        if let Some(p) = previous {
            pen += scaled.kern(scaled.glyph_id(p), scaled.glyph_id(c));
        }
        previous = Some(c);
        let x_shift = pen as i32;
        for &(x, y, coverage) in glyph(font, size_px, c).iter() {
            put(i32::from(x) + x_shift, i32::from(y), coverage);
        }
        pen += scaled.h_advance(scaled.glyph_id(c));
    }
    true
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
