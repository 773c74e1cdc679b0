//! The canvas the pictures of `ftloc locate --plot` are drawn on and the
//! PNG it is written to, made for drawing a thousand pictures quickly:
//!
//! * [`Picture`]: the pixels as numbers into a table of at most
//!   [`MAX_COLOURS`] (256) colours, numbered as they first appear: one
//!   byte a pixel (the 1.2 MB of a contact picture stay in the cache),
//!   and no colour to find again when the PNG is written. Blending a
//!   translucent colour over a pixel is a lookup in that colour's table
//!   of (number under it, alpha level), computed once per distinct pair.
//!   When the palette is full, a [`Colours::Snapped`] picture (a contact
//!   picture) gives a new blend the nearest colour it has, the picture's
//!   own colours and their blends on the background numbered first
//!   ([`Picture::seed`]). Measured against the same pictures drawn exact
//!   (10-minute press log, and the `mesh-straight` one with its mesh):
//!   1.0 to 1.3 % of the pixels differ, nearly all where many lines of
//!   action cross, by a median 4 to 5 units a channel (99 % within 26,
//!   the worst 44: a shade of the same blue). A [`Colours::Exact`]
//!   picture (the timeline, whose translucent envelopes overlap in
//!   thousands of shades) turns into plain RGB instead;
//! * [`Canvas`], the plotters backend drawing on it: one-pixel lines and
//!   fills written directly, text from glyphs rasterised once
//!   ([`super::plot_glyphs`]), both through a [`Pen`] that finds the
//!   colour's number and blend table once; the alpha of every partly
//!   covered pixel (anti-aliased text and lines) is quantised to
//!   [`ALPHA_LEVELS`] levels, so that a picture has few colours;
//! * [`write_png`]: an indexed PNG with the Paeth row filter at the fast
//!   deflate level (the palette most frequent colour first), or an RGB
//!   PNG with adaptive filters.
//!
//! Blending is plotters' bitmap backend's per-pixel rule (each channel
//! moves `a/256` of the way to the new colour, truncated), so a picture is
//! what plotters' own backend would draw with the same quantised alphas
//! (a test compares the two). Measured on the contact pictures of a
//! one-hour press log (benches/RESULTS.md, "Pictures").

use std::convert::Infallible;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform, rasterizer,
    text_anchor::{HPos, VPos},
};

/// Levels of a partly covered pixel's alpha (0 to 1 in this many steps);
/// pixels below half a step are not drawn.
pub const ALPHA_LEVELS: f64 = 8.0;
/// [`ALPHA_LEVELS`] as an integer: the level of an opaque pixel.
const OPAQUE: u8 = ALPHA_LEVELS as u8;
/// The quantised alpha of a pixel (0: not drawn).
#[cfg(test)]
fn quantise_alpha(alpha: f64) -> f64 {
    f64::from(alpha_level(alpha)) / ALPHA_LEVELS
}

/// The alpha of a pixel as a level, 0 to [`OPAQUE`].
fn alpha_level(alpha: f64) -> u8 {
    // A truncating cast, not `round` (a libm call without SSE 4.1).
    (alpha.clamp(0.0, 1.0) * ALPHA_LEVELS + 0.5) as u8
}

/// An RGB colour packed as `0xRRGGBB`.
type Packed = u32;

fn pack((r, g, b): (u8, u8, u8)) -> Packed {
    u32::from(r) << 16 | u32::from(g) << 8 | u32::from(b)
}

fn unpack(colour: Packed) -> [u8; 3] {
    [(colour >> 16) as u8, (colour >> 8) as u8, colour as u8]
}

/// One channel moved `a / 256` of the way from `under` to `over`,
/// truncated towards `under` (plotters' bitmap backend's rule).
fn blend_channel(under: u8, over: u8, a: u32) -> u8 {
    if over > under {
        under + (u32::from(over - under) * a / 256) as u8
    } else {
        under - (u32::from(under - over) * a / 256) as u8
    }
}

/// `over` at alpha level `level` (1 to [`OPAQUE`] - 1) on `under`.
fn blend(under: [u8; 3], over: [u8; 3], level: u8) -> [u8; 3] {
    // plotters: `(alpha * 256).floor()`, exact for alpha = level / 8.
    let a = u32::from(level) * (256 / u32::from(OPAQUE));
    std::array::from_fn(|k| blend_channel(under[k], over[k], a))
}

/// Most distinct colours a [`Picture`] is drawn with by number: a PNG
/// palette's 256, one byte a pixel.
pub const MAX_COLOURS: usize = 256;

/// Colours a blend may add to a [`Colours::Snapped`] picture: the last
/// few numbers are kept for opaque colours drawn after the blends have
/// filled the palette (a picture's own colours are a dozen).
const BLEND_COLOURS: usize = MAX_COLOURS - 32;

/// How a [`Picture`] keeps its colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colours {
    /// Every pixel exact: colour numbers while there are at most
    /// [`MAX_COLOURS`], RGB from the first colour more (the timeline,
    /// whose translucent envelopes overlap in thousands of shades).
    Exact,
    /// At most [`MAX_COLOURS`], one byte a pixel to the end: a blend
    /// that would be a new colour once the palette is full takes the
    /// nearest colour already in it (a few pixels where anti-aliased
    /// edges cross: the contact pictures).
    Snapped,
}

/// No blend computed yet (in a [`BlendTable`]).
const NO_BLEND: u16 = u16::MAX;

/// Slots per colour number in a [`BlendTable`]: every level from 0 (the
/// number itself) to [`OPAQUE`] (the colour's own number), so that a
/// pixel is drawn without a branch on its level (a line's levels change
/// unpredictably from pixel to pixel).
const LEVEL_SLOTS: usize = 16;
/// The slots of a [`BlendTable`].
const TABLE_SLOTS: usize = MAX_COLOURS * LEVEL_SLOTS;

/// The blends of one translucent colour: the number of the colour at each
/// alpha level over each colour number, computed once each.
struct BlendTable {
    colour: Packed,
    /// Indexed by `under * LEVEL_SLOTS + level`.
    ids: Box<[u16; TABLE_SLOTS]>,
}

/// Blend tables kept per picture (a picture draws a dozen translucent
/// colours at most; more replace the oldest).
const BLEND_TABLES: usize = 24;

/// At most [`MAX_COLOURS`] colours, numbered as they are added, with a
/// table from colour to number and a table of blends per translucent
/// colour.
struct Palette {
    /// The colours by number.
    colours: Vec<Packed>,
    /// The colours by channel (unused numbers far away), for the nearest
    /// colour in a search the compiler vectorises.
    channels: [[i32; MAX_COLOURS]; 3],
    /// Open addressing on the packed colour (`EMPTY` is no 24-bit colour).
    keys: Vec<Packed>,
    ids: Vec<u8>,
    /// The last colour looked up and its number (runs of one colour).
    last: (Packed, u8),
    tables: Vec<BlendTable>,
    /// The table used last.
    table: usize,
    mode: Colours,
}

impl Palette {
    const SLOTS: usize = 4 * MAX_COLOURS;
    const EMPTY: Packed = u32::MAX;
    /// Farther from every colour than any other (its square three times fits an `i32`).
    const FAR: i32 = 1 << 12;

    /// A palette of white alone (number 0).
    fn white(mode: Colours) -> Self {
        let mut palette = Self {
            colours: Vec::with_capacity(MAX_COLOURS),
            channels: [[Self::FAR; MAX_COLOURS]; 3],
            keys: vec![Self::EMPTY; Self::SLOTS],
            ids: vec![0; Self::SLOTS],
            last: (Self::EMPTY, 0),
            tables: Vec::new(),
            table: 0,
            mode,
        };
        palette.exact(0xFF_FFFF, MAX_COLOURS);
        palette
    }

    /// The number of `colour`, added if new and the palette has fewer than
    /// `limit` colours; `None` when it has not.
    #[inline]
    fn exact(&mut self, colour: Packed, limit: usize) -> Option<u8> {
        if self.last.0 == colour {
            return Some(self.last.1);
        }
        let mut slot = (colour.wrapping_mul(0x9E37_79B1) >> 22) as usize % Self::SLOTS;
        loop {
            if self.keys[slot] == colour {
                break;
            }
            if self.keys[slot] == Self::EMPTY {
                let n = self.colours.len();
                if n >= limit {
                    return None;
                }
                self.keys[slot] = colour;
                self.ids[slot] = n as u8;
                self.colours.push(colour);
                for (k, v) in unpack(colour).into_iter().enumerate() {
                    self.channels[k][n] = i32::from(v);
                }
                break;
            }
            slot = (slot + 1) % Self::SLOTS;
        }
        self.last = (colour, self.ids[slot]);
        Some(self.ids[slot])
    }

    /// The number of opaque `colour`; `None` when it is new, the palette
    /// full and the picture [`Colours::Exact`].
    #[inline]
    fn opaque(&mut self, colour: Packed) -> Option<u8> {
        match self.exact(colour, MAX_COLOURS) {
            None if self.mode == Colours::Snapped => Some(self.nearest(colour)),
            id => id,
        }
    }

    /// The number of the colour nearest `colour` (squared RGB distance;
    /// the first of equals).
    #[cold]
    fn nearest(&self, colour: Packed) -> u8 {
        let [r, g, b] = unpack(colour).map(i32::from);
        let [reds, greens, blues] = &self.channels;
        let mut distances = [0i32; MAX_COLOURS];
        for p in 0..MAX_COLOURS {
            let (dr, dg, db) = (reds[p] - r, greens[p] - g, blues[p] - b);
            distances[p] = dr * dr + dg * dg + db * db;
        }
        let mut nearest = 0;
        for p in 1..MAX_COLOURS {
            if distances[p] < distances[nearest] {
                nearest = p;
            }
        }
        nearest as u8
    }

    /// The blend table of `colour`, made if new.
    #[inline]
    fn table_of(&mut self, colour: Packed) -> usize {
        if self.tables.get(self.table).is_some_and(|t| t.colour == colour) {
            return self.table;
        }
        self.table = match self.tables.iter().position(|t| t.colour == colour) {
            Some(i) => i,
            None => self.new_table(colour),
        };
        self.table
    }

    #[cold]
    fn new_table(&mut self, colour: Packed) -> usize {
        let table = BlendTable {
            colour,
            ids: Box::new([NO_BLEND; TABLE_SLOTS]),
        };
        if self.tables.len() < BLEND_TABLES {
            self.tables.push(table);
            self.tables.len() - 1
        } else {
            // The oldest but the last one used.
            let i = (self.table + 1) % BLEND_TABLES;
            self.tables[i] = table;
            i
        }
    }

    /// The number of `colour` at alpha `level` (1 to [`OPAQUE`] - 1)
    /// blended over colour number `under`; `None` when the blend is a new
    /// colour, the palette full and the picture [`Colours::Exact`].
    #[inline]
    fn blended(&mut self, under: u8, colour: Packed, level: u8) -> Option<u8> {
        let t = self.table_of(colour);
        let slot = usize::from(under) * LEVEL_SLOTS + usize::from(level);
        let cached = self.tables[t].ids[slot & (TABLE_SLOTS - 1)];
        if cached != NO_BLEND {
            return Some(cached as u8);
        }
        self.blend_new(t, slot, under, colour, level)
    }

    /// [`Palette::blended`] not in the table yet (level 0: `under`
    /// itself; [`OPAQUE`]: `colour`'s own number).
    #[cold]
    fn blend_new(&mut self, t: usize, slot: usize, under: u8, colour: Packed, level: u8) -> Option<u8> {
        if level == 0 {
            self.tables[t].ids[slot] = u16::from(under);
            return Some(under);
        }
        if level >= OPAQUE {
            let id = self.opaque(colour)?;
            self.tables[t].ids[slot] = u16::from(id);
            return Some(id);
        }
        let mixed = blend(unpack(self.colours[usize::from(under)]), unpack(colour), level);
        let mixed = pack((mixed[0], mixed[1], mixed[2]));
        let id = match self.mode {
            Colours::Exact => self.exact(mixed, MAX_COLOURS)?,
            Colours::Snapped => match self.exact(mixed, BLEND_COLOURS) {
                Some(id) => id,
                None => self.nearest(mixed),
            },
        };
        self.tables[t].ids[slot] = u16::from(id);
        Some(id)
    }

    /// The PNG palette (RGB triples) and the number each colour gets in
    /// it: most frequent first, as counted on every [`SAMPLE_ROWS`]th row
    /// of `ids` (rows of `width`), ties by colour (so that the palette
    /// does not depend on the order the colours were drawn in).
    fn png_order(&self, ids: &[u8], width: usize) -> (Vec<u8>, [u8; MAX_COLOURS]) {
        let mut counts = [0u32; MAX_COLOURS];
        for row in ids.chunks_exact(width.max(1)).step_by(SAMPLE_ROWS) {
            for block in row.chunks(BLOCK) {
                match one_colour(block) {
                    Some(id) => counts[usize::from(id)] += block.len() as u32,
                    None => block.iter().for_each(|&id| counts[usize::from(id)] += 1),
                }
            }
        }
        let mut order: Vec<usize> = (0..self.colours.len()).collect();
        // Most frequent first: the fast deflate's fixed codes are shortest
        // for small bytes (measured: 15 % more bytes over a 10-minute
        // log's pictures in the order the colours were drawn in).
        order.sort_by_key(|&i| (std::cmp::Reverse(counts[i]), self.colours[i]));
        let mut lut = [0u8; MAX_COLOURS];
        let mut colours = Vec::with_capacity(3 * order.len());
        for (p, &i) in order.iter().enumerate() {
            lut[i] = p as u8;
            colours.extend_from_slice(&unpack(self.colours[i]));
        }
        (colours, lut)
    }
}

/// The PNG palette's order is counted on every this many rows of a
/// picture: an approximate order compresses as well as the exact one
/// (the 299 pictures of a 10-minute press log: 47.3 MB counting every
/// row, 47.1 every 4th, 47.4 every 8th, 47.3 every 16th), and counting
/// while drawing cost more than the lines' pixels themselves.
const SAMPLE_ROWS: usize = 8;

/// The number of a block of pixels that are all one colour (a fold without
/// branches, which the compiler vectorises); `None` for a mixed block.
fn one_colour(block: &[u8]) -> Option<u8> {
    let first = *block.first()?;
    (block.iter().fold(0, |acc, &i| acc | (i ^ first)) == 0).then_some(first)
}

/// Pixels a [`one_colour`] block has.
const BLOCK: usize = 32;

/// The pixels of a picture: colour numbers while it has at most
/// [`MAX_COLOURS`] colours, RGB after.
enum Pixels {
    Indexed { ids: Vec<u8>, palette: Box<Palette> },
    Rgb(Vec<u8>),
}

thread_local! {
    /// The colour numbers of the last picture drawn on this thread, for
    /// the next one.
    static SPARE_IDS: std::cell::Cell<Vec<u8>> = const { std::cell::Cell::new(Vec::new()) };
}

impl Drop for Picture {
    fn drop(&mut self) {
        if let Pixels::Indexed { ids, .. } = &mut self.pixels {
            let ids = std::mem::take(ids);
            SPARE_IDS.with(|spare| spare.set(ids));
        }
    }
}

/// A picture being drawn: white at first (module docs).
pub struct Picture {
    width: usize,
    height: usize,
    pixels: Pixels,
}

impl Picture {
    /// A white picture of `(width, height)` pixels keeping its colours as
    /// `mode` says.
    pub fn white((width, height): (u32, u32), mode: Colours) -> Self {
        let (width, height) = (width as usize, height as usize);
        // The last picture's buffer, if this thread drew one: its pages
        // are mapped already (a new 1.2 MB allocation is mapped and
        // faulted in anew for each picture).
        let mut ids = SPARE_IDS.with(|spare| spare.take());
        ids.clear();
        ids.resize(width * height, 0);
        Self {
            width,
            height,
            pixels: Pixels::Indexed {
                ids,
                palette: Box::new(Palette::white(mode)),
            },
        }
    }

    /// Gives each of `colours` and its blends at every alpha level over
    /// `under` a number now (for a [`Colours::Snapped`] picture: the
    /// anti-aliased edges of the picture's own colours on its background
    /// keep their exact colour however many other blends fill the palette
    /// first; without it, faint edges of the lines of action drawn after
    /// the traces took the nearest grey).
    pub fn seed(&mut self, under: RGBColor, colours: &[RGBColor]) {
        if let Pixels::Indexed { palette, .. } = &mut self.pixels {
            let under = [under.0, under.1, under.2];
            for c in colours {
                let over = [c.0, c.1, c.2];
                palette.exact(pack((c.0, c.1, c.2)), MAX_COLOURS);
                for level in 1..OPAQUE {
                    let mixed = blend(under, over, level);
                    palette.exact(pack((mixed[0], mixed[1], mixed[2])), BLEND_COLOURS);
                }
            }
        }
    }

    /// Its size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width as u32, self.height as u32)
    }

    /// Its pixels as RGB, 3 bytes each, row by row.
    pub fn to_rgb(&self) -> Vec<u8> {
        match &self.pixels {
            Pixels::Indexed { ids, palette } => ids
                .iter()
                .flat_map(|&i| unpack(palette.colours[usize::from(i)]))
                .collect(),
            Pixels::Rgb(rgb) => rgb.clone(),
        }
    }

    /// Whether it is still drawn by colour number.
    #[cfg(test)]
    fn is_indexed(&self) -> bool {
        matches!(self.pixels, Pixels::Indexed { .. })
    }

    /// From now on RGB (one colour more than [`MAX_COLOURS`]).
    #[cold]
    fn become_rgb(&mut self) {
        self.pixels = Pixels::Rgb(self.to_rgb());
    }

    /// Pixel `i` (row-major) drawn in `colour` at alpha `level` (1 to
    /// [`OPAQUE`]).
    #[inline]
    fn put(&mut self, i: usize, colour: Packed, level: u8) {
        if let Pixels::Indexed { ids, palette } = &mut self.pixels {
            let old = ids[i];
            let id = if level >= OPAQUE {
                palette.opaque(colour)
            } else {
                palette.blended(old, colour, level)
            };
            if let Some(id) = id {
                ids[i] = id;
                return;
            }
            self.become_rgb();
        }
        if let Pixels::Rgb(rgb) = &mut self.pixels {
            let px = &mut rgb[3 * i..3 * i + 3];
            let over = unpack(colour);
            let new = if level >= OPAQUE {
                over
            } else {
                blend([px[0], px[1], px[2]], over, level)
            };
            px.copy_from_slice(&new);
        }
    }

    /// `(x, y)` in `colour` at `level`, if it is inside the picture.
    #[inline]
    fn put_at(&mut self, (x, y): BackendCoord, colour: Packed, level: u8) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.put(y as usize * self.width + x as usize, colour, level);
        }
    }

    /// A [`Pen`] of `colour` on this picture, if it is drawn by number
    /// and [`Colours::Snapped`] (where no pixel turns it to RGB).
    #[inline]
    fn pen(&mut self, colour: Packed) -> Option<Pen<'_>> {
        let width = self.width;
        let height = self.height;
        match &mut self.pixels {
            Pixels::Indexed { ids, palette } if palette.mode == Colours::Snapped => {
                let table = palette.table_of(colour);
                Some(Pen {
                    ids,
                    palette,
                    table,
                    colour,
                    width,
                    height,
                })
            }
            _ => None,
        }
    }

    /// A one-pixel anti-aliased line from `from` to `to`, neither
    /// horizontal nor vertical, in `colour` at `alpha` ([`line_pixels`]).
    fn line(&mut self, from: BackendCoord, to: BackendCoord, colour: Packed, alpha: f64) {
        let size = (self.width as i32, self.height as i32);
        if let Some(mut pen) = self.pen(colour) {
            // `alpha_level(alpha * b)` with the clamp done once: `b` is 0
            // to 1.
            let alpha8 = alpha.clamp(0.0, 1.0) * ALPHA_LEVELS;
            line_pixels(from, to, size, |p, b| pen.put_at(p, (alpha8 * b + 0.5) as u8));
        } else {
            line_pixels(from, to, size, |p, b| {
                let level = alpha_level(alpha * b);
                if level > 0 {
                    self.put_at(p, colour, level);
                }
            });
        }
    }

    /// The rectangle `[x0, x1) × [y0, y1)` clipped to the picture.
    fn fill(&mut self, (x0, y0): BackendCoord, (x1, y1): BackendCoord, colour: Packed, level: u8) {
        let clamp = |v: i32, hi: usize| v.clamp(0, hi as i32) as usize;
        let (x0, x1) = (clamp(x0, self.width), clamp(x1, self.width));
        let (y0, y1) = (clamp(y0, self.height), clamp(y1, self.height));
        let width = self.width;
        if level >= OPAQUE
            && let Pixels::Indexed { ids, palette } = &mut self.pixels
            && let Some(id) = palette.opaque(colour)
        {
            for y in y0..y1 {
                ids[y * width + x0..y * width + x1].fill(id);
            }
            return;
        }
        for y in y0..y1 {
            for i in y * width + x0..y * width + x1 {
                self.put(i, colour, level);
            }
        }
    }
}

/// The pixels of a one-pixel anti-aliased line from `from` to `to` on a
/// picture of `size`, neither horizontal nor vertical, each given to
/// `put` with its coverage (0 to 1): plotters' rasteriser
/// (`plotters_backend::rasterizer::draw_line`, the same steps, clipping
/// and coverage: two pixels a column, split by the fractional part of the
/// exact ordinate), without a backend call per pixel.
#[inline]
fn line_pixels(
    mut from: BackendCoord,
    mut to: BackendCoord,
    (w, h): (i32, i32),
    mut put: impl FnMut(BackendCoord, f64),
) {
    let steep = (from.0 - to.0).abs() < (from.1 - to.1).abs();
    if steep {
        from = (from.1, from.0);
        to = (to.1, to.0);
    }
    if from.0 > to.0 {
        std::mem::swap(&mut from, &mut to);
    }
    let size_limit = if steep { (h, w) } else { (w, h) };
    if steep {
        line_steps::<true>(from, to, size_limit, &mut put);
    } else {
        line_steps::<false>(from, to, size_limit, &mut put);
    }
}

/// The steps of [`line_pixels`] from `from` to `to` (`from.0 <= to.0`,
/// the long axis first; `STEEP`: swapped back for `put`).
#[inline(always)]
fn line_steps<const STEEP: bool>(
    from: BackendCoord,
    to: BackendCoord,
    size_limit: (i32, i32),
    put: &mut impl FnMut(BackendCoord, f64),
) {
    let grad = f64::from(to.1 - from.1) / f64::from(to.0 - from.0);
    // `floor` without the libm call (no SSE 4.1 in the baseline target).
    let floor = |v: f64| {
        let t = v as i64 as f64;
        if t > v { t - 1.0 } else { t }
    };
    let mut put = |(x, y): BackendCoord, b: f64| put(if STEEP { (y, x) } else { (x, y) }, b);
    let y_step_limit = floor(f64::from(to.1.min(size_limit.1 - 1).max(0) - from.1) / grad) as i32;
    let batch_start = (f64::from(from.1.min(size_limit.1 - 2).max(0) - from.1) / grad)
        .abs()
        .ceil() as i32
        + from.0;
    let batch_limit = to.0.min(size_limit.0 - 2).min(from.0 + y_step_limit - 1);
    let mut y = f64::from(from.1) + f64::from(batch_start - from.0) * grad;
    for x in batch_start..=batch_limit {
        let fl = floor(y);
        put((x, y as i32), 1.0 + fl - y);
        put((x, y as i32 + 1), y - fl);
        y += grad;
    }
    if to.0 > batch_limit && y < f64::from(to.1) {
        let x = batch_limit + 1;
        let fl = floor(y);
        if 1.0 + fl - y > 1e-5 {
            put((x, y as i32), 1.0 + fl - y);
        }
        if y - fl > 1e-5 && y + 1.0 < f64::from(to.1) {
            put((x, y as i32 + 1), y - fl);
        }
    }
}

/// Many pixels of one colour on a [`Colours::Snapped`] picture drawn by
/// number: the colour's blend table found once, and no pixel that could
/// turn the picture to RGB.
struct Pen<'a> {
    ids: &'a mut [u8],
    palette: &'a mut Palette,
    table: usize,
    colour: Packed,
    width: usize,
    height: usize,
}

impl Pen<'_> {
    /// Pixel `i` (row-major) at alpha `level` (0, the pixel unchanged, to
    /// [`OPAQUE`]), without a branch on the level.
    #[inline(always)]
    fn put(&mut self, i: usize, level: u8) {
        let old = self.ids[i];
        let slot = usize::from(old) * LEVEL_SLOTS + usize::from(level);
        let cached = self.palette.tables[self.table].ids[slot & (TABLE_SLOTS - 1)];
        self.ids[i] = if cached != NO_BLEND {
            cached as u8
        } else {
            // A snapped picture always has a number for a blend.
            self.palette
                .blend_new(self.table, slot & (TABLE_SLOTS - 1), old, self.colour, level)
                .unwrap_or(old)
        };
    }

    /// `(x, y)` at `level`, if it is inside the picture.
    #[inline(always)]
    fn put_at(&mut self, (x, y): BackendCoord, level: u8) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.put(y as usize * self.width + x as usize, level);
        }
    }
}

/// The plotters backend drawing on a [`Picture`] (module docs).
pub struct Canvas<'a> {
    picture: &'a mut Picture,
}

impl<'a> Canvas<'a> {
    /// A canvas drawing on `picture`.
    pub fn new(picture: &'a mut Picture) -> Self {
        Self { picture }
    }
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.picture.size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Infallible>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Infallible>> {
        Ok(())
    }

    /// Every pixel drawn with a partial alpha (the anti-aliased edges of
    /// lines and text) is drawn with its alpha quantised to
    /// [`ALPHA_LEVELS`] levels, so that a picture has few colours.
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result<(), DrawingErrorKind<Infallible>> {
        let level = alpha_level(color.alpha);
        if level > 0 {
            self.picture.put_at(point, pack(color.rgb), level);
        }
        Ok(())
    }

    /// One-pixel lines drawn directly (horizontal and vertical ones as
    /// fills, others by [`Picture::line`]); wider ones by plotters'
    /// rasteriser (as polygons).
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Infallible>> {
        if (from.0 == to.0 || from.1 == to.1) && style.stroke_width() == 1 {
            let level = alpha_level(style.color().alpha);
            if level > 0 {
                let (x0, x1) = (from.0.min(to.0), from.0.max(to.0));
                let (y0, y1) = (from.1.min(to.1), from.1.max(to.1));
                self.picture
                    .fill((x0, y0), (x1 + 1, y1 + 1), pack(style.color().rgb), level);
            }
            return Ok(());
        }
        if style.stroke_width() == 1 {
            let colour = style.color();
            if colour.alpha > 0.0 {
                self.picture.line(from, to, pack(colour.rgb), colour.alpha);
            }
            return Ok(());
        }
        rasterizer::draw_line(self, from, to, style)
    }

    /// Filled: row by row; outlined: four lines.
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Infallible>> {
        if !fill {
            return rasterizer::draw_rect(self, upper_left, bottom_right, style, fill);
        }
        let level = alpha_level(style.color().alpha);
        if level > 0 {
            let (x0, x1) = (upper_left.0.min(bottom_right.0), upper_left.0.max(bottom_right.0));
            let (y0, y1) = (upper_left.1.min(bottom_right.1), upper_left.1.max(bottom_right.1));
            // As plotters' bitmap backend: the lower right corner excluded.
            self.picture.fill((x0, y0), (x1, y1), pack(style.color().rgb), level);
        }
        Ok(())
    }

    /// plotters' default text drawing (anchor, rotation, clipping to the
    /// canvas); the embedded font's glyphs from the cache of
    /// [`super::plot_glyphs`], any other font through plotters.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Infallible>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let embedded = style.family().as_str() == "sans-serif" && style.style().as_str() == "normal";
        let layout = match embedded
            .then(|| super::plot_glyphs::layout_box(style.size(), text))
            .flatten()
        {
            Some(layout) => layout,
            None => style
                .layout_box(text)
                .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?,
        };
        let ((min_x, min_y), (max_x, max_y)) = layout;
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
        let rgb = pack(colour.rgb);
        let (ox, oy) = (dx - min_x, dy - min_y);
        if embedded && let Some(mut pen) = self.picture.pen(rgb) {
            // The cached glyphs on a snapped picture: each pixel through
            // the pen.
            let alpha = colour.alpha as f32;
            let drawn = super::plot_glyphs::draw(style.size(), text, |x, y, c| {
                let (x, y) = transform.transform(x + ox, y + oy);
                pen.put_at((pos.0 + x, pos.1 + y), alpha_level(f64::from(alpha * c)));
            });
            if drawn {
                return Ok(());
            }
        }
        let picture = &mut *self.picture;
        let mut put = |x: i32, y: i32, coverage: f64| {
            let level = alpha_level(colour.alpha * coverage);
            if level > 0 {
                let (x, y) = transform.transform(x + ox, y + oy);
                picture.put_at((pos.0 + x, pos.1 + y), rgb, level);
            }
        };
        if embedded && super::plot_glyphs::draw(style.size(), text, |x, y, c| put(x, y, f64::from(c))) {
            return Ok(());
        }
        style
            .draw(text, (0, 0), |x, y, c| {
                put(x, y, c.alpha / colour.alpha);
                Ok::<(), Infallible>(())
            })
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?
            .map_err(|never| match never {})
    }
}

/// A drawing area on a [`Canvas`].
pub type Area<'a> = DrawingArea<Canvas<'a>, Shift>;

/// Writes `picture` as a PNG: indexed with the Paeth filter while it is
/// drawn by colour number, else RGB with adaptive filters; fast deflate in
/// both cases (module docs).
///
/// # Errors
/// The file cannot be created or written.
pub fn write_png(path: &Path, picture: &Picture) -> anyhow::Result<()> {
    let write = || -> Result<(), Box<dyn std::error::Error>> {
        let mut file = BufWriter::with_capacity(1 << 16, File::create(path)?);
        let (width, height) = picture.size();
        match &picture.pixels {
            Pixels::Indexed { ids, palette } => {
                let (colours, lut) = palette.png_order(ids, width as usize);
                // Paeth, against the PNG specification's advice for
                // palette images (tuned for zlib): the fast deflate codes
                // runs of zeros best, and the filter turns the shaded
                // areas, grid and repeated rows into zeros. Measured on
                // the 311 pictures of a 10-minute press log: 74.4 MB
                // without a filter, Sub 65.0, Up 57.5, Paeth 49.5, at the
                // same time within the noise (benches/RESULTS.md).
                super::plot_png::write_indexed(&mut file, (width, height), ids, &lut, &colours)?;
                file.flush()?;
            }
            Pixels::Rgb(rgb) => {
                let mut encoder = png::Encoder::new(file, width, height);
                encoder.set_depth(png::BitDepth::Eight);
                encoder.set_compression(png::Compression::Fast);
                encoder.set_color(png::ColorType::Rgb);
                encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
                let mut writer = encoder.write_header()?;
                writer.write_image_data(rgb)?;
                writer.finish()?;
            }
        }
        Ok(())
    };
    write().map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))
}

/// Draws with `draw` on a white `size` canvas keeping its colours as
/// `mode` says, with the colours of `seeds` ([`Picture::seed`]: each
/// background and the colours drawn translucent on it), and writes it to
/// `path`.
///
/// # Errors
/// A drawing error or a file that cannot be written, naming the file.
pub fn render(
    path: &Path,
    size: (u32, u32),
    mode: Colours,
    seeds: &[(RGBColor, &[RGBColor])],
    draw: impl FnOnce(&Area<'_>) -> Result<(), Box<dyn std::error::Error>>,
) -> anyhow::Result<()> {
    super::plots::register_font()?;
    let mut picture = Picture::white(size, mode);
    for &(under, colours) in seeds {
        picture.seed(under, colours);
    }
    {
        let root = Canvas::new(&mut picture).into_drawing_area();
        draw(&root).map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
        root.present()
            .map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
    }
    write_png(path, &picture)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters_bitmap::BitMapBackend;

    fn decode(path: &Path) -> (png::ColorType, Vec<u8>) {
        let mut decoder = png::Decoder::new(std::io::BufReader::new(File::open(path).unwrap()));
        decoder.set_transformations(png::Transformations::EXPAND);
        let mut reader = decoder.read_info().unwrap();
        let colour_type = reader.info().color_type;
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        (colour_type, buf)
    }

    #[test]
    fn colours_are_numbered_as_they_appear_and_blends_follow_plotters_rule() {
        let mut picture = Picture::white((4, 1), Colours::Exact);
        picture.put(1, 0x0072B2, OPAQUE);
        picture.put(2, 0x141414, OPAQUE);
        picture.put(3, 0x0072B2, OPAQUE);
        let Pixels::Indexed { ids, palette } = &picture.pixels else {
            panic!("three colours make a palette")
        };
        assert_eq!(ids, &vec![0u8, 1, 2, 1]);
        assert_eq!(palette.colours, vec![0xFF_FFFF, 0x0072B2, 0x141414]);
        // Half of blue over white, twice (the second from the cache), and a
        // quarter of black over blue: each channel a/256 of the way,
        // truncated towards the colour underneath.
        picture.put(0, 0x0072B2, 4);
        picture.put(2, 0x0072B2, 4);
        picture.put(1, 0x000000, 2);
        let rgb = picture.to_rgb();
        assert_eq!(&rgb[0..3], &[128, 185, 217]);
        assert_eq!(&rgb[6..9], &[10, 67, 99]);
        assert_eq!(&rgb[3..6], &[0, 86, 134]);
        assert!(picture.is_indexed());
    }

    #[test]
    fn one_colour_too_many_turns_the_picture_to_rgb_with_the_same_pixels() {
        let tmp = tempfile::tempdir().unwrap();
        let (w, h) = (80u32, 60u32);
        let mut picture = Picture::white((w, h), Colours::Exact);
        let mut expected = vec![255u8; 3 * (w * h) as usize];
        for i in 0..MAX_COLOURS + 100 {
            let colour = (i as u32) << 8 | 7;
            picture.put(i, colour, OPAQUE);
            expected[3 * i..3 * i + 3].copy_from_slice(&unpack(colour));
            // White is number 0.
            assert_eq!(picture.is_indexed(), i < MAX_COLOURS - 1, "{i}");
        }
        // Blending goes on in RGB.
        let last = (w * h) as usize - 1;
        picture.put(last, 0, 4);
        expected[3 * last..].copy_from_slice(&[128, 128, 128]);
        assert_eq!(picture.to_rgb(), expected);
        let path = tmp.path().join("many.png");
        write_png(&path, &picture).unwrap();
        assert_eq!(decode(&path), (png::ColorType::Rgb, expected));
    }

    #[test]
    fn an_indexed_png_decodes_to_the_pictures_pixels() {
        let tmp = tempfile::tempdir().unwrap();
        let (w, h) = (80u32, 60u32);
        let mut picture = Picture::white((w, h), Colours::Exact);
        for i in (0..(w * h) as usize).step_by(7) {
            picture.put(i, 0x0072B2, (i % 8 + 1) as u8);
        }
        let path = tmp.path().join("few.png");
        write_png(&path, &picture).unwrap();
        assert_eq!(decode(&path), (png::ColorType::Indexed, picture.to_rgb()));
    }

    /// plotters' own bitmap backend with the alphas quantised as the
    /// canvas quantises them (and no text cache).
    struct Reference<'a>(BitMapBackend<'a>);

    impl DrawingBackend for Reference<'_> {
        type ErrorType = plotters_bitmap::BitMapBackendError;
        fn get_size(&self) -> (u32, u32) {
            self.0.get_size()
        }
        fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.ensure_prepared()
        }
        fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            self.0.present()
        }
        fn draw_pixel(
            &mut self,
            point: BackendCoord,
            color: BackendColor,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            let alpha = quantise_alpha(color.alpha);
            if alpha == 0.0 {
                return Ok(());
            }
            self.0.draw_pixel(point, BackendColor { alpha, rgb: color.rgb })
        }
        fn draw_line<S: BackendStyle>(
            &mut self,
            from: BackendCoord,
            to: BackendCoord,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            if (from.0 == to.0 || from.1 == to.1) && style.stroke_width() == 1 {
                return self.0.draw_line(from, to, style);
            }
            rasterizer::draw_line(self, from, to, style)
        }
        fn draw_rect<S: BackendStyle>(
            &mut self,
            upper_left: BackendCoord,
            bottom_right: BackendCoord,
            style: &S,
            fill: bool,
        ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
            if fill {
                return self.0.draw_rect(upper_left, bottom_right, style, fill);
            }
            rasterizer::draw_rect(self, upper_left, bottom_right, style, fill)
        }
    }

    /// Anti-aliased and thick lines, opaque and translucent fills, circles
    /// and a polygon, as the pictures have them (text: `plot_glyphs`).
    fn scene<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) {
        let blue = RGBColor(0, 114, 178);
        let ink = RGBColor(20, 20, 20);
        area.draw(&Rectangle::new(
            [(30, 20), (200, 120)],
            RGBColor(245, 229, 237).filled(),
        ))
        .unwrap();
        area.draw(&Rectangle::new([(100, 60), (260, 170)], blue.mix(0.5).filled()))
            .unwrap();
        area.draw(&Rectangle::new([(5, 5), (290, 190)], Color::stroke_width(&ink, 1)))
            .unwrap();
        for k in 0..40 {
            let (x, y) = (7 * k, 3 * k + 11);
            area.draw(&PathElement::new(vec![(x, 0), (300 - y, 200)], blue.mix(0.55)))
                .unwrap();
        }
        area.draw(&PathElement::new(
            vec![(10, 150), (80, 30), (290, 90)],
            Color::stroke_width(&RGBColor(213, 94, 0), 3),
        ))
        .unwrap();
        area.draw(&PathElement::new(vec![(0, 100), (299, 100)], ink.mix(0.375)))
            .unwrap();
        area.draw(&Circle::new((150, 100), 9, Color::stroke_width(&ink, 2)))
            .unwrap();
        area.draw(&Circle::new((60, 160), 6, RGBColor(0, 158, 115).filled()))
            .unwrap();
        area.draw(&Polygon::new(
            vec![(200, 20), (280, 40), (230, 80)],
            RGBColor(230, 159, 0).mix(0.75),
        ))
        .unwrap();
    }

    /// The scene drawn on a canvas of `size` keeping its colours as `mode` says.
    fn canvas_scene(size: (u32, u32), mode: Colours) -> Picture {
        crate::report::plots::register_font().unwrap();
        let mut picture = Picture::white(size, mode);
        {
            let root = Canvas::new(&mut picture).into_drawing_area();
            scene(&root);
        }
        picture
    }

    #[test]
    fn the_canvas_draws_what_plotters_bitmap_backend_draws() {
        let size = (300u32, 200u32);
        let ours = canvas_scene(size, Colours::Exact).to_rgb();
        let mut theirs = vec![255u8; ours.len()];
        {
            let root = Reference(BitMapBackend::with_buffer(&mut theirs, size)).into_drawing_area();
            scene(&root);
            root.present().unwrap();
        }
        let drawn = theirs.chunks_exact(3).filter(|p| p != &[255, 255, 255]).count();
        assert!(drawn > 10_000, "the scene covers much of the picture: {drawn}");
        // The bitmap backend blends whole rows with a rule of its own that
        // may round one unit the other way (a channel within 2 after
        // several blends), and its fast path for a horizontal line drawn
        // right to left leaves out the line's two ends (a pixel of the
        // thick circle here), which the canvas draws.
        let far: Vec<usize> = (0..ours.len() / 3)
            .filter(|&i| (0..3).any(|k| ours[3 * i + k].abs_diff(theirs[3 * i + k]) > 2))
            .collect();
        assert!(far.len() <= 2, "pixels far from plotters' own: {far:?}");
        // Outside the translucent rectangle (the row rule), the same bytes
        // but for a few.
        let in_rect = |i: usize| (100..260).contains(&(i / 3 % 300)) && (60..170).contains(&(i / 3 / 300));
        let differing = (0..ours.len()).filter(|&i| !in_rect(i) && ours[i] != theirs[i]).count();
        assert!(
            differing * 200 < ours.len(),
            "{differing} of {} channels differ",
            ours.len()
        );
    }

    #[test]
    fn a_snapped_picture_keeps_256_colours_and_is_the_exact_one_but_for_a_few_pixels() {
        let size = (300u32, 200u32);
        let exact = canvas_scene(size, Colours::Exact);
        let snapped = canvas_scene(size, Colours::Snapped);
        // The scene has more colours than a palette holds (so that this
        // tests the snapping): the exact picture turned to RGB.
        assert!(!exact.is_indexed());
        let Pixels::Indexed { palette, .. } = &snapped.pixels else {
            panic!("a snapped picture stays indexed")
        };
        // The blends filled their part of the palette.
        assert!((BLEND_COLOURS..=MAX_COLOURS).contains(&palette.colours.len()));
        // The opaque colours of the scene are exact; the snapped pixels
        // are blends of anti-aliased edges and overlaps, near the exact
        // colour.
        let (a, b) = (exact.to_rgb(), snapped.to_rgb());
        let distance = |i: usize| -> i32 {
            (0..3)
                .map(|k| (i32::from(a[3 * i + k]) - i32::from(b[3 * i + k])).pow(2))
                .sum()
        };
        let differ: Vec<i32> = (0..a.len() / 3).map(distance).filter(|&d| d > 0).collect();
        assert!(differ.len() * 20 < a.len() / 3, "{} pixels differ", differ.len());
        // At most two alpha levels of ink on white off (2 × 235 / 8 per
        // channel): where many translucent lines cross, a blend over a
        // snapped colour snaps again (the scene's worst is 38).
        let worst = differ.iter().max().copied().unwrap_or(0);
        assert!(
            worst <= 3 * 59 * 59,
            "a pixel {}/channel off",
            f64::from(worst / 3).sqrt()
        );
        for colour in [[0u8, 114, 178], [20, 20, 20], [245, 229, 237], [0, 158, 115]] {
            let kept = (0..a.len() / 3)
                .filter(|&i| a[3 * i..3 * i + 3] == colour)
                .all(|i| b[3 * i..3 * i + 3] == colour);
            assert!(kept, "{colour:?}");
        }
    }

    #[test]
    fn an_opaque_colour_after_the_blends_filled_the_palette_is_exact() {
        let (w, h) = (64u32, 64u32);
        let mut picture = Picture::white((w, h), Colours::Snapped);
        // Blends of many colours at two levels: more than the palette holds.
        for i in 0..(w * h) as usize {
            let colour = (i as u32).wrapping_mul(0x9E37_79B1) & 0xFF_FFFF;
            picture.put(i, colour, 3 + (i % 2) as u8);
        }
        let Pixels::Indexed { palette, .. } = &picture.pixels else {
            panic!("a snapped picture stays indexed")
        };
        assert_eq!(palette.colours.len(), BLEND_COLOURS);
        for (i, colour) in [0x0072B2u32, 0xD55E00, 0x141414].into_iter().enumerate() {
            picture.put(i, colour, OPAQUE);
            assert_eq!(&picture.to_rgb()[3 * i..3 * i + 3], &unpack(colour));
        }
        let path = tempfile::tempdir().unwrap().path().join("full.png");
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        write_png(&path, &picture).unwrap();
        assert_eq!(decode(&path), (png::ColorType::Indexed, picture.to_rgb()));
    }

    #[test]
    fn text_from_cached_glyphs_draws_the_same_pixels_again() {
        crate::report::plots::register_font().unwrap();
        let size = (240u32, 120u32);
        let draw = |mode: Colours| {
            let mut picture = Picture::white(size, mode);
            {
                let root = Canvas::new(&mut picture).into_drawing_area();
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
            picture.to_rgb()
        };
        // Twice from the cache; by the pen of a snapped picture and pixel by
        // pixel on an exact one.
        let first = draw(Colours::Snapped);
        let second = draw(Colours::Snapped);
        assert_eq!(first, second);
        assert_eq!(first, draw(Colours::Exact));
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
