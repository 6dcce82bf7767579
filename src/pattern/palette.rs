//! Named palettes and `#rrggbb` colours, shared by the spec's validation
//! and the colour map.

/// Named palettes, shell ground colour first, darkest pigment last.
const PALETTES: &[(&str, &[&str])] = &[
    ("sepia", &["#f6efe2", "#c9a27a", "#3b2412"]),
    ("porphyria", &["#efdcc2", "#c68b5e", "#7a3b2a", "#3a1610"]),
    ("conus", &["#fbf7ef", "#d9a066", "#8a4a1e", "#2a1608"]),
    ("bankivia", &["#f4ead2", "#e0a0a8", "#a8324e", "#1c1010"]),
    ("tiger", &["#f7e0b0", "#d08a3a", "#7a2d10", "#1a0c05"]),
    ("lilac", &["#f2ecf2", "#b79ab7", "#6e3f6e", "#2e142e"]),
    ("olive", &["#f3efd6", "#b5a760", "#5c5422", "#1f1c0a"]),
    ("grey", &["#ffffff", "#000000"]),
    ("night", &["#000000", "#ffffff"]),
];

pub fn palette_names() -> Vec<&'static str> {
    PALETTES.iter().map(|(n, _)| *n).collect()
}

/// The stops of a named palette.
pub fn named_palette(name: &str) -> Option<Vec<[u8; 3]>> {
    PALETTES.iter().find(|(n, _)| *n == name).map(|(_, stops)| {
        stops
            .iter()
            .map(|s| parse_hex(s).expect("built-in palette"))
            .collect()
    })
}

/// `#rrggbb` (or `rrggbb`) to bytes.
pub fn parse_hex(s: &str) -> std::result::Result<[u8; 3], String> {
    let h = s.strip_prefix('#').unwrap_or(s);
    if h.len() != 6 || !h.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(format!("`{s}` is not a colour of the form #rrggbb"));
    }
    let byte = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).map_err(|e| e.to_string());
    Ok([byte(0)?, byte(2)?, byte(4)?])
}
