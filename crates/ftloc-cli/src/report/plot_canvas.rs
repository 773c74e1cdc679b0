//! The canvas the pictures of `ftloc locate --plot` are drawn on and the
//! PNG it is written to, made for drawing a thousand pictures quickly:
//!
//! * [`Canvas`], plotters' RGB bitmap backend with a text cache: a short
//!   string is rasterised once per thread for each font, size and colour
//!   (the tick labels, axis names and legends repeat from one picture to
//!   the next) and replayed from its coverage mask; the alpha
//!   of every partly covered pixel (anti-aliased text and lines) is
//!   quantised to [`ALPHA_LEVELS`] levels, so that the picture has few
//!   colours and fits a palette;
//! * [`write_png`]: an indexed (palette) PNG when the picture has at most
//!   256 colours, as the pictures drawn with opaque colours have, without
//!   row filters (the PNG specification's advice for palette images) at
//!   the fast deflate level; an RGB PNG otherwise.
//!
//! Measured on the contact pictures of a one-hour press log
//! (benches/RESULTS.md, "Pictures").

use std::cell::RefCell;
use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::rc::Rc;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform, rasterizer,
    text_anchor::{HPos, VPos},
};
use plotters_bitmap::BitMapBackendError;

/// Levels of a partly covered pixel's alpha (0 to 1 in this many steps);
/// pixels below half a step are not drawn.
pub const ALPHA_LEVELS: f64 = 8.0;
/// Strings kept in a thread's text cache (it is emptied when full).
const TEXT_CACHE_MAX: usize = 2048;
/// Longest string cached (characters): the labels, names and legends that
/// repeat; a caption line is made for one picture and drawn uncached.
const TEXT_CACHE_MAX_CHARS: usize = 48;

/// A string rasterised once: its layout box, colour and the quantised
/// alpha (in [`ALPHA_LEVELS`] steps) of its pixels, relative to the layout
/// origin.
struct Raster {
    layout: ((i32, i32), (i32, i32)),
    rgb: (u8, u8, u8),
    pixels: Vec<(i16, i16, u8)>,
}

/// What a string's raster depends on.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct TextKey {
    text: String,
    family: String,
    style: String,
    size_bits: u64,
    rgb: (u8, u8, u8),
    alpha_bits: u64,
}

thread_local! {
    static TEXT_CACHE: RefCell<HashMap<TextKey, Rc<Raster>>> = RefCell::new(HashMap::new());
}

/// The quantised alpha of a text pixel (0: not drawn).
fn quantise_alpha(alpha: f64) -> f64 {
    // A truncating cast, not `round` (a libm call without SSE 4.1).
    f64::from((alpha.clamp(0.0, 1.0) * ALPHA_LEVELS + 0.5) as u32) / ALPHA_LEVELS
}

/// plotters' RGB bitmap backend with the text cache (module docs); every
/// other primitive is the bitmap backend's own.
pub struct Canvas<'a> {
    inner: BitMapBackend<'a>,
}

impl<'a> Canvas<'a> {
    /// A canvas drawing into `rgb` (3 bytes a pixel, `size` pixels).
    pub fn with_buffer(rgb: &'a mut [u8], size: (u32, u32)) -> Self {
        Self {
            inner: BitMapBackend::with_buffer(rgb, size),
        }
    }

    /// The raster of `text` in `style`, from the cache or made now.
    fn raster<S: BackendTextStyle>(text: &str, style: &S) -> Result<Rc<Raster>, DrawingErrorKind<BitMapBackendError>> {
        let colour = style.color();
        let key = TextKey {
            text: text.to_owned(),
            family: style.family().as_str().to_owned(),
            style: style.style().as_str().to_owned(),
            size_bits: style.size().to_bits(),
            rgb: colour.rgb,
            alpha_bits: colour.alpha.to_bits(),
        };
        let cached = text.chars().count() <= TEXT_CACHE_MAX_CHARS;
        if cached && let Some(r) = TEXT_CACHE.with(|c| c.borrow().get(&key).cloned()) {
            return Ok(r);
        }
        let layout = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let mut pixels = Vec::new();
        style
            .draw(text, (0, 0), |x, y, c| {
                let level = (quantise_alpha(c.alpha) * ALPHA_LEVELS) as u8;
                if level > 0 {
                    pixels.push((x as i16, y as i16, level));
                }
                Ok::<(), std::convert::Infallible>(())
            })
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?
            .map_err(|never| match never {})?;
        let raster = Rc::new(Raster {
            layout,
            rgb: colour.rgb,
            pixels,
        });
        if !cached {
            return Ok(raster);
        }
        TEXT_CACHE.with(|c| {
            let mut cache = c.borrow_mut();
            if cache.len() >= TEXT_CACHE_MAX {
                cache.clear();
            }
            cache.insert(key, Rc::clone(&raster));
        });
        Ok(raster)
    }
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = BitMapBackendError;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    /// Every pixel drawn with a partial alpha (the anti-aliased edges of
    /// lines and text) is drawn with its alpha quantised to
    /// [`ALPHA_LEVELS`] levels, so that a picture has few colours.
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let alpha = quantise_alpha(color.alpha);
        if alpha == 0.0 {
            return Ok(());
        }
        self.inner.draw_pixel(point, BackendColor { alpha, rgb: color.rgb })
    }

    /// Horizontal and vertical one-pixel lines: the bitmap backend's fast
    /// fill; others through plotters' rasteriser and [`Self::draw_pixel`].
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if (from.0 == to.0 || from.1 == to.1) && style.stroke_width() == 1 {
            return self.inner.draw_line(from, to, style);
        }
        rasterizer::draw_line(self, from, to, style)
    }

    /// Filled: the bitmap backend's fast fill; outlined: four lines.
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if fill {
            return self.inner.draw_rect(upper_left, bottom_right, style, fill);
        }
        rasterizer::draw_rect(self, upper_left, bottom_right, style, fill)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    /// plotters' default text drawing (anchor, rotation, clipping to the
    /// canvas), the glyphs from the cache.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let raster = Self::raster(text, style)?;
        let ((min_x, min_y), (max_x, max_y)) = raster.layout;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let transform: FontTransform = style.transform();
        let (w, h) = self.get_size();
        for &(x, y, level) in &raster.pixels {
            let colour = BackendColor {
                alpha: f64::from(level) / ALPHA_LEVELS,
                rgb: raster.rgb,
            };
            let (x, y) = transform.transform(i32::from(x) + dx - min_x, i32::from(y) + dy - min_y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                self.draw_pixel((x, y), colour)?;
            }
        }
        Ok(())
    }
}

/// A drawing area on a [`Canvas`].
pub type Area<'a> = DrawingArea<Canvas<'a>, Shift>;

/// Most distinct colours a picture may have to be written with a palette
/// (a power of two).
const MAX_COLOURS: usize = 4096;

/// The distinct colours of an RGB buffer, numbered in the order they
/// first appear: an open-addressing table on the packed colour (`EMPTY`
/// is no 24-bit colour).
struct ColourTable {
    keys: Vec<u32>,
    ids: Vec<u16>,
    /// The colours by number.
    colours: Vec<u32>,
}

impl ColourTable {
    const SLOTS: usize = 2 * MAX_COLOURS;
    const EMPTY: u32 = u32::MAX;

    fn new() -> Self {
        Self {
            keys: vec![Self::EMPTY; Self::SLOTS],
            ids: vec![0; Self::SLOTS],
            colours: Vec::with_capacity(MAX_COLOURS),
        }
    }

    /// The number of `colour`, added if new; `None` when the table is full.
    fn id(&mut self, colour: u32) -> Option<u16> {
        let mut slot = (colour.wrapping_mul(0x9E37_79B1) >> 19) as usize % Self::SLOTS;
        loop {
            if self.keys[slot] == colour {
                return Some(self.ids[slot]);
            }
            if self.keys[slot] == Self::EMPTY {
                if self.colours.len() == MAX_COLOURS {
                    return None;
                }
                let id = self.colours.len() as u16;
                self.keys[slot] = colour;
                self.ids[slot] = id;
                self.colours.push(colour);
                return Some(id);
            }
            slot = (slot + 1) % Self::SLOTS;
        }
    }
}

/// Pixels turned into palette ids, with the count of each colour (a run
/// of the last colour counted when it ends).
struct Runs {
    ids: Vec<u16>,
    counts: Vec<u32>,
    last_colour: u32,
    last_id: u16,
    run: u32,
}

impl Runs {
    /// One RGB pixel; `None` when the table is full.
    #[inline]
    fn pixel(&mut self, px: &[u8], table: &mut ColourTable) -> Option<()> {
        let colour = u32::from(px[0]) << 16 | u32::from(px[1]) << 8 | u32::from(px[2]);
        if colour != self.last_colour {
            self.counts[usize::from(self.last_id)] += self.run;
            self.run = 0;
            self.last_id = table.id(colour)?;
            self.last_colour = colour;
        }
        self.run += 1;
        self.ids.push(self.last_id);
        Some(())
    }
}

fn unpack(colour: u32) -> [u8; 3] {
    [(colour >> 16) as u8, (colour >> 8) as u8, colour as u8]
}

/// The picture's palette (RGB triples) and its pixels as palette indices;
/// `None` when it has more than [`MAX_COLOURS`] colours. With more than
/// 256, the 256 most frequent ones make the palette and each other colour
/// (a few pixels each, where anti-aliased edges of lines crossed) is drawn
/// in the palette colour nearest to it.
fn palette(rgb: &[u8]) -> Option<(Vec<u8>, Vec<u8>)> {
    let mut table = ColourTable::new();
    let mut runs = Runs {
        ids: Vec::with_capacity(rgb.len() / 3),
        counts: vec![0u32; MAX_COLOURS],
        last_colour: ColourTable::EMPTY,
        last_id: 0,
        run: 0,
    };
    // Four pixels at a time when they repeat the last colour (the white
    // and the shaded areas), else one by one.
    let mut four_last = [0u8; 12];
    let blocks = rgb.chunks_exact(12);
    let rest = blocks.remainder();
    for block in blocks {
        if runs.last_colour != ColourTable::EMPTY && *block == four_last {
            runs.run += 4;
            runs.ids.extend_from_slice(&[runs.last_id; 4]);
            continue;
        }
        for px in block.chunks_exact(3) {
            runs.pixel(px, &mut table)?;
        }
        let [r, g, b] = unpack(runs.last_colour);
        four_last = [r, g, b, r, g, b, r, g, b, r, g, b];
    }
    for px in rest.chunks_exact(3) {
        runs.pixel(px, &mut table)?;
    }
    let Runs {
        ids,
        mut counts,
        last_id,
        run,
        ..
    } = runs;
    counts[usize::from(last_id)] += run;
    let n = table.colours.len();
    let mut order: Vec<usize> = (0..n).collect();
    // Most frequent first; ties by colour, so that the palette does not
    // depend on where a colour first appears.
    order.sort_by_key(|&i| (std::cmp::Reverse(counts[i]), table.colours[i]));
    let kept = n.min(256);
    let mut lut = [0u8; MAX_COLOURS];
    let mut colours = Vec::with_capacity(3 * kept);
    for (p, &i) in order[..kept].iter().enumerate() {
        lut[i] = p as u8;
        colours.extend_from_slice(&unpack(table.colours[i]));
    }
    // The palette by channel, for a search the compiler vectorises.
    let channel =
        |k: usize| -> [i32; 256] { std::array::from_fn(|i| colours.get(3 * i + k).map_or(1 << 20, |&v| i32::from(v))) };
    let (reds, greens, blues) = (channel(0), channel(1), channel(2));
    let mut distances = [0i32; 256];
    for &i in &order[kept..] {
        let [r, g, b] = unpack(table.colours[i]).map(i32::from);
        for p in 0..256 {
            let (dr, dg, db) = (reds[p] - r, greens[p] - g, blues[p] - b);
            distances[p] = dr * dr + dg * dg + db * db;
        }
        let mut nearest = 0;
        for p in 1..256 {
            if distances[p] < distances[nearest] {
                nearest = p;
            }
        }
        lut[i] = nearest as u8;
    }
    // `MAX_COLOURS` is a power of two: the mask spares the bounds check.
    let indices = ids.iter().map(|&i| lut[usize::from(i) & (MAX_COLOURS - 1)]).collect();
    Some((colours, indices))
}

/// Writes an RGB buffer of `(width, height)` as a PNG: indexed without row
/// filters when it has at most 256 colours, else RGB with adaptive
/// filters; fast deflate in both cases (module docs).
///
/// # Errors
/// The file cannot be created or written.
pub fn write_png(path: &Path, rgb: &[u8], (width, height): (u32, u32)) -> anyhow::Result<()> {
    let write = || -> Result<(), Box<dyn std::error::Error>> {
        let file = BufWriter::with_capacity(1 << 16, File::create(path)?);
        let mut encoder = png::Encoder::new(file, width, height);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let indexed = palette(rgb);
        match &indexed {
            Some((colours, _)) => {
                encoder.set_color(png::ColorType::Indexed);
                encoder.set_palette(colours.clone());
                encoder.set_filter(png::FilterType::NoFilter);
                encoder.set_adaptive_filter(png::AdaptiveFilterType::NonAdaptive);
            }
            None => {
                encoder.set_color(png::ColorType::Rgb);
                encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
            }
        }
        let mut writer = encoder.write_header()?;
        match &indexed {
            Some((_, indices)) => writer.write_image_data(indices)?,
            None => writer.write_image_data(rgb)?,
        }
        writer.finish()?;
        Ok(())
    };
    write().map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

/// Draws with `draw` on a white `size` canvas and writes it to `path`.
///
/// # Errors
/// A drawing error or a file that cannot be written, naming the file.
pub fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), Box<dyn std::error::Error>>,
) -> anyhow::Result<()> {
    super::plots::register_font()?;
    let mut rgb = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = Canvas::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root).map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
        root.present()
            .map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
    }
    write_png(path, &rgb, size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_few_colours_make_a_palette_and_many_do_not() {
        let rgb: Vec<u8> = [[255, 255, 255], [0, 114, 178], [255, 255, 255], [20, 20, 20]]
            .into_iter()
            .flatten()
            .collect();
        let (colours, indices) = palette(&rgb).unwrap();
        assert_eq!(colours, vec![255, 255, 255, 0, 114, 178, 20, 20, 20]);
        assert_eq!(indices, vec![0, 1, 0, 2]);
        let exactly: Vec<u8> = (0..256u32).flat_map(|i| [i as u8, 1, 2]).collect();
        assert_eq!(palette(&exactly).unwrap().0.len(), 768);
        let too_many: Vec<u8> = (0..MAX_COLOURS as u32 + 1)
            .flat_map(|i| [(i % 256) as u8, (i / 256) as u8, 7])
            .collect();
        assert!(palette(&too_many).is_none());
    }

    #[test]
    fn rare_colours_take_the_nearest_frequent_one() {
        // 255 frequent greys, white the most frequent, and two rare
        // colours next to white and to black.
        let mut rgb: Vec<u8> = Vec::new();
        for g in 0..255u8 {
            for _ in 0..(if g == 254 { 50 } else { 3 }) {
                rgb.extend_from_slice(&[g, g, g]);
            }
        }
        rgb.extend_from_slice(&[255, 255, 255, 255, 255, 255]);
        rgb.extend_from_slice(&[254, 255, 253]);
        rgb.extend_from_slice(&[1, 0, 3]);
        let (colours, indices) = palette(&rgb).unwrap();
        assert_eq!(colours.len(), 3 * 256);
        let n = indices.len();
        assert_eq!(&colours[3 * indices[n - 2] as usize..][..3], &[254, 254, 254]);
        assert_eq!(&colours[3 * indices[n - 1] as usize..][..3], &[1, 1, 1]);
    }

    #[test]
    fn both_kinds_of_png_decode_to_the_same_pixels() {
        let tmp = tempfile::tempdir().unwrap();
        // More pixels than `MAX_COLOURS`, so that all distinct is too many.
        let (w, h) = (80u32, 60u32);
        let few: Vec<u8> = (0..w * h)
            .flat_map(|i| if i % 7 == 0 { [0, 114, 178] } else { [255, 255, 255] })
            .collect();
        let many: Vec<u8> = (0..w * h).flat_map(|i| [(i % 256) as u8, (i / 256) as u8, 9]).collect();
        for (name, rgb, colour_type) in [
            ("few.png", &few, png::ColorType::Indexed),
            ("many.png", &many, png::ColorType::Rgb),
        ] {
            let path = tmp.path().join(name);
            write_png(&path, rgb, (w, h)).unwrap();
            let mut decoder = png::Decoder::new(std::io::BufReader::new(File::open(&path).unwrap()));
            decoder.set_transformations(png::Transformations::EXPAND);
            let mut reader = decoder.read_info().unwrap();
            assert_eq!(reader.info().color_type, colour_type, "{name}");
            let mut buf = vec![0; reader.output_buffer_size()];
            let info = reader.next_frame(&mut buf).unwrap();
            assert_eq!(&buf[..info.buffer_size()], &rgb[..], "{name}");
        }
    }

    #[test]
    fn cached_text_draws_the_same_pixels_again() {
        crate::report::plots::register_font().unwrap();
        let size = (240u32, 120u32);
        let draw = || {
            let mut rgb = vec![255u8; 3 * (size.0 * size.1) as usize];
            {
                let root = Canvas::with_buffer(&mut rgb, size).into_drawing_area();
                let font = ("sans-serif", 15).into_font().color(&RGBColor(20, 20, 20));
                root.draw(&Text::new("force (N), σ 0.1", (5, 5), font.clone())).unwrap();
                root.draw(&Text::new(
                    "force (N), σ 0.1",
                    (200, 110),
                    font.transform(FontTransform::Rotate270),
                ))
                .unwrap();
                root.present().unwrap();
            }
            rgb
        };
        let first = draw();
        assert!(TEXT_CACHE.with(|c| c.borrow().len()) >= 1);
        let second = draw();
        assert_eq!(first, second);
        // Ink was drawn, in a few levels of grey.
        let greys: std::collections::HashSet<&[u8]> = first.chunks_exact(3).collect();
        assert!(
            greys.len() > 3 && greys.len() <= 1 + ALPHA_LEVELS as usize,
            "{}",
            greys.len()
        );
    }

    #[test]
    fn alpha_is_quantised() {
        assert_eq!(quantise_alpha(0.0), 0.0);
        assert_eq!(quantise_alpha(0.05), 0.0);
        assert_eq!(quantise_alpha(0.1), 0.125);
        assert_eq!(quantise_alpha(0.97), 1.0);
        assert_eq!(quantise_alpha(1.5), 1.0);
    }
}
