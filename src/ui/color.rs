//! The colour control: a swatch button and its picker popup.
//!
//! Our own, rather than egui's: egui 0.37's picker draws a clipboard emoji
//! that its bundled fonts lack (a missing-glyph box), and it shows the
//! stored value only as sRGB bytes, while a shader author reasons in the
//! linear floats the uniform receives (and may want them above 1).
//!
//! The value is linear, as the uniform takes it. The square and the hue bar
//! edit it in gamma-space HSV (perceptually even); the fields show the same
//! colour as sRGB bytes, as linear floats and as hex.

use egui::ecolor::{HsvaGamma, Rgba};

use super::controls::srgb_hex;
use egui::{
    Color32, DragValue, Id, Mesh, Popup, PopupCloseBehavior, Pos2, Rect, Response, Sense, Shape,
    Stroke, StrokeKind, Ui, Vec2,
};

/// Cells per side of the painted gradients: a multiple of 6 reaches the
/// six peak hues exactly.
const GRADIENT_CELLS: usize = 24;
const SQUARE_SIDE: f32 = 200.0;
const BAR_HEIGHT: f32 = 16.0;

/// A swatch button that opens the picker; `linear` holds 3 or 4 linear
/// components (the 4th is straight alpha). The response is marked changed
/// when the picker edited the value.
pub fn color_edit(ui: &mut Ui, linear: &mut [f32]) -> Response {
    let popup_id = ui.auto_id_with("color-popup");
    let open = Popup::is_id_open(ui.ctx(), popup_id);
    let mut button = swatch_button(ui, linear, open);
    Popup::menu(&button)
        .id(popup_id)
        .close_behavior(PopupCloseBehavior::CloseOnClickOutside)
        .show(|ui| {
            if picker(ui, popup_id, linear) {
                button.mark_changed();
            }
        });
    button
}

fn swatch_button(ui: &mut Ui, linear: &[f32], open: bool) -> Response {
    let size = ui.spacing().interact_size;
    let (rect, response) = ui.allocate_exact_size(size, Sense::click());
    if ui.is_rect_visible(rect) {
        let visuals = if open {
            &ui.visuals().widgets.open
        } else {
            ui.style().interact(&response)
        };
        let rect = rect.expand(visuals.expansion);
        ui.painter()
            .rect_filled(rect, visuals.corner_radius, opaque(linear));
        ui.painter().rect_stroke(
            rect,
            visuals.corner_radius,
            visuals.bg_stroke,
            StrokeKind::Inside,
        );
    }
    response.on_hover_text("Click to edit the colour")
}

/// The popup's contents. Returns whether the value changed.
fn picker(ui: &mut Ui, id: Id, linear: &mut [f32]) -> bool {
    let before = linear.to_vec();
    // Hue and saturation are lost at grey and black: keep the last HSV the
    // user dragged, as long as it still names the current colour.
    let hsv_id = id.with("hsv");
    let stored: Option<HsvaGamma> = ui.data(|d| d.get_temp(hsv_id));
    let mut hsv = match stored {
        Some(hsv) if rgb_of(hsv) == clamped_rgb(linear) => hsv,
        _ => HsvaGamma::from(Rgba::from_rgb(
            clamped(linear, 0),
            clamped(linear, 1),
            clamped(linear, 2),
        )),
    };

    let mut dragged = false;
    ui.horizontal(|ui| {
        ui.vertical(|ui| {
            dragged |= saturation_value_square(ui, &mut hsv);
            dragged |= hue_bar(ui, &mut hsv);
        });
        ui.vertical(|ui| {
            let at = ui.spacing().item_spacing;
            ui.spacing_mut().item_spacing = Vec2::new(at.x, 2.0);
            ui.label("sRGB");
            dragged_bytes(ui, linear);
            ui.label("linear");
            for (i, name) in ["r", "g", "b", "a"].iter().enumerate().take(linear.len()) {
                ui.horizontal(|ui| {
                    ui.monospace(*name);
                    // Linear light may go past 1 (an emitter, a light's
                    // colour times its power); alpha may not.
                    let top = if i == 3 { 1.0 } else { f32::INFINITY };
                    ui.add(
                        DragValue::new(&mut linear[i])
                            .speed(0.005)
                            .range(0.0..=top)
                            .max_decimals(4),
                    );
                });
            }
            ui.label("hex");
            hex_field(ui, id, linear);
        });
    });
    if dragged {
        let [r, g, b] = rgb_of(hsv);
        linear[..3].copy_from_slice(&[r, g, b]);
        ui.data_mut(|d| d.insert_temp(hsv_id, hsv));
    }
    linear != before.as_slice()
}

fn saturation_value_square(ui: &mut Ui, hsv: &mut HsvaGamma) -> bool {
    let (rect, response) =
        ui.allocate_exact_size(Vec2::splat(SQUARE_SIDE), Sense::click_and_drag());
    let hue = hsv.h;
    gradient(ui, rect, |x, y| {
        HsvaGamma {
            h: hue,
            s: x,
            v: 1.0 - y,
            a: 1.0,
        }
        .into()
    });
    let mut changed = false;
    if let Some(p) = response.interact_pointer_pos() {
        hsv.s = fraction(p.x, rect.left(), rect.right());
        hsv.v = 1.0 - fraction(p.y, rect.top(), rect.bottom());
        changed = true;
    }
    let at = Pos2::new(
        rect.left() + hsv.s * rect.width(),
        rect.bottom() - hsv.v * rect.height(),
    );
    ui.painter()
        .circle_stroke(at, 5.0, Stroke::new(1.5, contrast(hsv.v)));
    changed
}

fn hue_bar(ui: &mut Ui, hsv: &mut HsvaGamma) -> bool {
    let size = Vec2::new(SQUARE_SIDE, BAR_HEIGHT);
    let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
    gradient(ui, rect, |x, _| {
        HsvaGamma {
            h: x,
            s: 1.0,
            v: 1.0,
            a: 1.0,
        }
        .into()
    });
    let mut changed = false;
    if let Some(p) = response.interact_pointer_pos() {
        hsv.h = fraction(p.x, rect.left(), rect.right());
        changed = true;
    }
    let x = rect.left() + hsv.h * rect.width();
    ui.painter().line_segment(
        [Pos2::new(x, rect.top()), Pos2::new(x, rect.bottom())],
        Stroke::new(2.0, Color32::BLACK),
    );
    changed
}

/// The colour as sRGB bytes, each draggable (alpha stays linear: it is not
/// encoded).
fn dragged_bytes(ui: &mut Ui, linear: &mut [f32]) {
    ui.horizontal(|ui| {
        for (i, name) in ["R", "G", "B"].iter().enumerate() {
            let mut byte = ecolor_byte(clamped(linear, i));
            let drag = DragValue::new(&mut byte)
                .speed(0.5)
                .prefix(format!("{name} "))
                .range(0..=255);
            if ui.add(drag).changed() {
                linear[i] = egui::ecolor::linear_f32_from_gamma_u8(byte);
            }
        }
    });
}

/// `#rrggbb` (sRGB) to read and to type; applied on Enter or when left.
fn hex_field(ui: &mut Ui, id: Id, linear: &mut [f32]) {
    let text_id = id.with("hex");
    let shown = srgb_hex(linear);
    let mut text: String = ui.data(|d| d.get_temp(text_id)).unwrap_or(shown.clone());
    let response = ui.add(egui::TextEdit::singleline(&mut text).desired_width(70.0));
    if response.has_focus() {
        ui.data_mut(|d| d.insert_temp(text_id, text));
    } else {
        if response.lost_focus()
            && let Some(rgb) = parse_hex(&text)
        {
            linear[..3].copy_from_slice(&rgb);
        }
        ui.data_mut(|d| d.remove::<String>(text_id));
    }
}

/// Paints `color_at(x, y)` (x, y in 0..=1 from the top left) as a mesh of
/// vertex colours.
fn gradient(ui: &Ui, rect: Rect, color_at: impl Fn(f32, f32) -> Color32) {
    let mut mesh = Mesh::default();
    let n = GRADIENT_CELLS;
    for yi in 0..=n {
        for xi in 0..=n {
            let (x, y) = (xi as f32 / n as f32, yi as f32 / n as f32);
            let pos = Pos2::new(
                rect.left() + x * rect.width(),
                rect.top() + y * rect.height(),
            );
            mesh.colored_vertex(pos, color_at(x, y));
        }
    }
    let row = n as u32 + 1;
    for yi in 0..n as u32 {
        for xi in 0..n as u32 {
            let i = yi * row + xi;
            mesh.add_triangle(i, i + 1, i + row);
            mesh.add_triangle(i + 1, i + row + 1, i + row);
        }
    }
    ui.painter().add(Shape::mesh(mesh));
}

fn fraction(v: f32, lo: f32, hi: f32) -> f32 {
    ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
}

fn contrast(value: f32) -> Color32 {
    if value > 0.5 {
        Color32::BLACK
    } else {
        Color32::WHITE
    }
}

fn clamped(linear: &[f32], i: usize) -> f32 {
    linear.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0)
}

fn clamped_rgb(linear: &[f32]) -> [f32; 3] {
    [clamped(linear, 0), clamped(linear, 1), clamped(linear, 2)]
}

fn rgb_of(hsv: HsvaGamma) -> [f32; 3] {
    let rgba = Rgba::from(hsv);
    [rgba.r(), rgba.g(), rgba.b()]
}

fn ecolor_byte(linear: f32) -> u8 {
    egui::ecolor::gamma_u8_from_linear_f32(linear)
}

fn opaque(linear: &[f32]) -> Color32 {
    let [r, g, b] = clamped_rgb(linear);
    Color32::from_rgb(ecolor_byte(r), ecolor_byte(g), ecolor_byte(b))
}

/// `#rrggbb` or `rrggbb`, as sRGB, to linear.
fn parse_hex(text: &str) -> Option<[f32; 3]> {
    let digits = text.trim().trim_start_matches('#');
    if digits.len() != 6 || !digits.is_ascii() {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&digits[i..i + 2], 16).ok();
    Some([
        egui::ecolor::linear_f32_from_gamma_u8(byte(0)?),
        egui::ecolor::linear_f32_from_gamma_u8(byte(2)?),
        egui::ecolor::linear_f32_from_gamma_u8(byte(4)?),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trips_through_linear() {
        let linear = parse_hex("#ffbc7c").expect("valid hex");
        assert_eq!(srgb_hex(&linear), "#ffbc7c");
        assert_eq!(parse_hex("ffbc7c"), Some(linear));
        for bad in ["#ffbc7", "#ffbc7cc", "#gg0000", "#ééé"] {
            assert_eq!(parse_hex(bad), None, "{bad}");
        }
    }

    #[test]
    fn the_swatch_of_an_hdr_value_is_its_clamped_colour() {
        assert_eq!(opaque(&[4.0, 0.0, 0.0]), Color32::RED);
        assert_eq!(srgb_hex(&[4.0, 1.0, -1.0]), "#ffff00");
    }
}
