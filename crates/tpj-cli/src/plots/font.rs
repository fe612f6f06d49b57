//! The font of the plots' text, embedded so that PNGs render the same on a machine
//! without fonts: DejaVu Sans (`assets/fonts/`, with its license).

use plotters::style::{FontStyle, register_font};

use super::figure::FONT;

const DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Makes the embedded font the [`FONT`] family of every backend.
pub fn register() {
    let parsed = register_font(FONT, FontStyle::Normal, DEJAVU_SANS).is_ok();
    assert!(parsed, "the embedded DejaVu Sans parses");
}
