//! PNGs as the SVGs rendered by `resvg`: anti-aliased lines and text, with the bundled DejaVu
//! Sans as the only font (no system font is looked up, so every machine draws the same pixels).

use resvg::{tiny_skia, usvg};
use std::sync::{Arc, OnceLock};

pub const FONT: &[u8] = include_bytes!("../../../../assets/DejaVuSans.ttf");

/// The font database: the bundled font, standing for every generic family.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(FONT.to_vec());
            db.set_sans_serif_family("DejaVu Sans");
            db.set_serif_family("DejaVu Sans");
            db.set_monospace_family("DejaVu Sans");
            Arc::new(db)
        })
        .clone()
}

/// `svg` rendered to PNG bytes at `scale` × its own size.
pub fn png(svg: &str, scale: f32) -> Result<Vec<u8>, String> {
    let options = usvg::Options { fontdb: fonts(), font_family: "DejaVu Sans".into(), ..Default::default() };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    let size = tree.size().to_int_size().scale_by(scale).ok_or("the SVG has no size")?;
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).ok_or("the SVG is too large")?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::from_scale(scale, scale), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_diagonal_line_is_anti_aliased_and_text_is_drawn_from_the_bundled_font() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">
            <line x1="0" y1="0" x2="40" y2="13" stroke="black" stroke-width="1"/>
            <text x="2" y="38" font-family="sans-serif" font-size="14">Wy</text></svg>"#;
        let bytes = super::png(svg, 1.0).expect("renders");
        let image = resvg::tiny_skia::Pixmap::decode_png(&bytes).expect("a PNG");
        let greys: std::collections::BTreeSet<u8> =
            image.pixels().iter().map(|p| p.demultiply().red()).collect();
        // Anti-aliasing leaves intermediate greys, not only black and white.
        assert!(greys.iter().filter(|&&g| g > 20 && g < 235).count() > 10, "{greys:?}");
        // The text's rows (below y = 24) are not blank: the font was found.
        let text_dark = (24..40)
            .flat_map(|y| (0..40).map(move |x| (x, y)))
            .filter(|&(x, y)| image.pixel(x, y).is_some_and(|p| p.demultiply().red() < 128))
            .count();
        assert!(text_dark > 10, "{text_dark}");
    }
}
