//! Screenshot names and reading a frame back.

use std::path::PathBuf;
use std::time::SystemTime;

use glow::HasContext;

/// `PRESET-YYYYmmdd-HHMMSS.png` (UTC), the preset's name as a slug.
pub fn screenshot_name(preset: &str, at: SystemTime) -> PathBuf {
    let secs = at
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let slug: String = preset
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    let (y, m, d) = civil_date(secs / 86_400);
    let t = secs % 86_400;
    PathBuf::from(format!(
        "{slug}-{y:04}{m:02}{d:02}-{:02}{:02}{:02}.png",
        t / 3600,
        t / 60 % 60,
        t % 60
    ))
}

/// The proleptic Gregorian date of a day count since 1970-01-01
/// (Howard Hinnant's days-to-civil algorithm).
fn civil_date(days: u64) -> (u64, u64, u64) {
    let z = days + 719_468;
    let era = z / 146_097;
    let doe = z % 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + u64::from(m <= 2);
    (y, m, d)
}

/// The default framebuffer's `width`×`height` pixels as RGBA8, rows top
/// down (as image files store them).
pub fn read_default_framebuffer(gl: &glow::Context, width: u32, height: u32) -> Vec<u8> {
    let mut pixels = vec![0u8; width as usize * height as usize * 4];
    // SAFETY: reads the default framebuffer into a buffer of its size.
    unsafe {
        gl.bind_framebuffer(glow::FRAMEBUFFER, None);
        gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
        gl.read_pixels(
            0,
            0,
            width as i32,
            height as i32,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelPackData::Slice(Some(&mut pixels)),
        );
    }
    let row = width as usize * 4;
    if row == 0 {
        return pixels;
    }
    pixels.chunks(row).rev().flatten().copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn names_carry_the_date_and_time() {
        let at = |secs| SystemTime::UNIX_EPOCH + Duration::from_secs(secs);
        assert_eq!(
            screenshot_name("PBR spheres", at(0)),
            PathBuf::from("pbr-spheres-19700101-000000.png")
        );
        // 2024-02-29 13:05:09 UTC: a leap day.
        assert_eq!(
            screenshot_name("flat", at(1_709_211_909)),
            PathBuf::from("flat-20240229-130509.png")
        );
        // 2000-12-31 23:59:59 UTC.
        assert_eq!(
            screenshot_name("x", at(978_307_199)),
            PathBuf::from("x-20001231-235959.png")
        );
    }
}
