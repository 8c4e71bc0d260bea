//! Hostile input to the command line, files side (issue 8): writes never
//! destroy a file, `check DIR` survives link loops and FIFOs, a broken
//! manifest is an error of the manifest, and `--set` / `[uniforms]` values
//! that set nothing say so.
//!
//! Every input is made here, in a fresh folder under the system's temporary
//! folder. Every run of the binary has a time limit, so a regression that
//! hangs (a link loop, a FIFO opened) fails instead of stalling CI. The
//! render tests need headless GL (Mesa llvmpipe through EGL), as
//! tests/render_cli.rs does.

use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

mod watchdog;

/// How long any one run may take before it counts as a hang.
const LIMIT: Duration = Duration::from_secs(30);

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A folder of its own for one test, removed when the test ends.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Scratch {
        static N: AtomicU32 = AtomicU32::new(0);
        let dir = std::env::temp_dir().join(format!(
            "shadelab-hostile-{}-{}-{test}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn write(&self, name: &str, text: impl AsRef<[u8]>) -> PathBuf {
        let p = self.path(name);
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent).unwrap();
        }
        fs::write(&p, text).unwrap();
        p
    }

    /// Every name in the folder (no recursion), sorted.
    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

struct Run {
    code: Option<i32>,
    stdout: Vec<u8>,
    stderr: String,
}

impl Run {
    /// Asserts the exit status, and that stderr holds every one of `words`.
    fn expect(&self, code: i32, words: &[&str]) {
        assert_eq!(self.code, Some(code), "{}\n{}", self.out(), self.stderr);
        for w in words {
            assert!(
                self.stderr.contains(w),
                "want {w:?} in stderr: {}",
                self.stderr
            );
        }
    }

    fn out(&self) -> String {
        String::from_utf8_lossy(&self.stdout).into_owned()
    }

    /// The `warning:` lines of stderr.
    fn warnings(&self) -> Vec<&str> {
        self.stderr
            .lines()
            .filter(|l| l.contains("warning: "))
            .collect()
    }
}

/// Runs shadelab with `args` in `cwd`, killed and failed past [`LIMIT`].
fn shadelab<S: AsRef<OsStr>>(cwd: &Scratch, args: &[S]) -> Run {
    let mut command = watchdog::shadelab();
    command.args(args).current_dir(&cwd.0);
    let out = watchdog::run(command, LIMIT);
    Run {
        code: out.status.code(),
        stdout: out.stdout,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

const VALID_FRAG: &str = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";

// ---- writing files ----

/// The shipped flat preset, by absolute path.
fn flat() -> String {
    root().join("presets/flat.toml").display().to_string()
}

fn render(dir: &Scratch, output: &str, extra: &[&str]) -> Run {
    let flat = flat();
    let mut args = vec!["render", &flat, "--size", "32x24", "-o", output];
    args.extend(extra);
    shadelab(dir, &args)
}

#[test]
fn render_over_an_existing_jpg_writes_a_jpeg() {
    let dir = Scratch::new("jpg");
    let out = dir.write("existing.jpg", b"the user's photo");
    let r = render(&dir, "existing.jpg", &[]);
    r.expect(0, &[]);
    let img = image::open(&out).expect("a JPEG that reads back");
    assert_eq!((img.width(), img.height()), (32, 24));
    let r = render(&dir, "upper.JPEG", &[]);
    r.expect(0, &[]);
    assert!(image::open(dir.path("upper.JPEG")).is_ok());
    assert_eq!(dir.names(), ["existing.jpg", "upper.JPEG"]);
}

#[test]
fn an_unknown_or_missing_extension_is_refused_before_touching_the_path() {
    let dir = Scratch::new("ext");
    let gif = dir.write("keep.gif", b"precious");
    let r = render(&dir, "keep.gif", &[]);
    r.expect(2, &["keep.gif", ".png, .jpg or .jpeg"]);
    assert_eq!(fs::read(&gif).unwrap(), b"precious");
    let r = render(&dir, "noext", &[]);
    r.expect(2, &["no extension"]);
    assert_eq!(dir.names(), ["keep.gif"]);
}

#[test]
fn a_folder_in_the_way_is_reported_and_kept() {
    let dir = Scratch::new("folder");
    dir.write("shot.png/inside.txt", b"x");
    let r = render(&dir, "shot.png", &[]);
    r.expect(2, &["shot.png", "folder"]);
    assert_eq!(fs::read(dir.path("shot.png/inside.txt")).unwrap(), b"x");
    assert_eq!(dir.names(), ["shot.png"], "no temporary file is left");
}

#[test]
fn a_symlinked_output_stays_a_link_to_the_new_image() {
    let dir = Scratch::new("link");
    let real = dir.write("real.png", b"old");
    std::os::unix::fs::symlink(&real, dir.path("link.png")).unwrap();
    let r = render(&dir, "link.png", &[]);
    r.expect(0, &[]);
    let link = fs::symlink_metadata(dir.path("link.png")).unwrap();
    assert!(link.file_type().is_symlink());
    assert!(image::open(&real).is_ok());
    assert_eq!(dir.names(), ["link.png", "real.png"]);
}

#[test]
fn dash_writes_png_to_stdout() {
    let dir = Scratch::new("stdout");
    let r = render(&dir, "-", &[]);
    r.expect(0, &[]);
    let img = image::load_from_memory_with_format(&r.stdout, image::ImageFormat::Png)
        .expect("stdout holds a PNG and nothing else");
    assert_eq!((img.width(), img.height()), (32, 24));
    assert!(dir.names().is_empty(), "no file named `-`");
}

#[test]
fn dev_full_reports_the_write_error() {
    if !Path::new("/dev/full").exists() {
        eprintln!("SKIPPED: no /dev/full");
        return;
    }
    let dir = Scratch::new("full");
    let r = render(&dir, "/dev/full", &[]);
    r.expect(2, &["/dev/full", "No space left"]);
    // A device is written in place, never replaced by a rename.
    let meta = fs::metadata("/dev/full").unwrap();
    assert!(std::os::unix::fs::FileTypeExt::is_char_device(
        &meta.file_type()
    ));
}

#[test]
fn a_bad_screenshot_path_is_refused_before_the_window_opens() {
    let dir = Scratch::new("shot");
    let r = shadelab(
        &dir,
        &[
            OsStr::new(&flat()),
            OsStr::new("--exit-after-frames"),
            OsStr::new("1"),
            OsStr::new("--screenshot"),
            OsStr::new("shot.bmp"),
        ],
    );
    r.expect(2, &["shot.bmp"]);
}

// ---- check DIR ----

/// `check tree` in `dir`, which must pass.
fn check_tree(dir: &Scratch) -> Run {
    let r = shadelab(dir, &["check", "tree"]);
    r.expect(0, &[]);
    r
}

/// Exactly one warning line, holding every one of `words`.
fn assert_one_warning(r: &Run, words: &[&str]) {
    let w = r.warnings();
    assert!(
        w.len() == 1 && words.iter().all(|word| w[0].contains(word)),
        "want one warning with {words:?}: {w:?}"
    );
}

fn ok_lines(r: &Run, name: &str) -> usize {
    r.out()
        .lines()
        .filter(|l| l.ends_with(&format!("{name}: ok")))
        .count()
}

#[test]
fn a_link_up_the_tree_is_a_loop_checked_once() {
    let dir = Scratch::new("uplink");
    dir.write("tree/a.frag", VALID_FRAG);
    fs::create_dir_all(dir.path("tree/sub")).unwrap();
    std::os::unix::fs::symlink("..", dir.path("tree/sub/up")).unwrap();
    let r = check_tree(&dir);
    assert_eq!(ok_lines(&r, "a.frag"), 1, "{}", r.out());
    assert_one_warning(&r, &["sub/up", "loop"]);
}

#[test]
fn two_links_up_the_tree_end() {
    let dir = Scratch::new("twolinks");
    dir.write("tree/a.frag", VALID_FRAG);
    dir.write(
        "tree/x/b.vert",
        "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n",
    );
    std::os::unix::fs::symlink("..", dir.path("tree/x/up")).unwrap();
    fs::create_dir_all(dir.path("tree/y")).unwrap();
    std::os::unix::fs::symlink("../x", dir.path("tree/y/side")).unwrap();
    std::os::unix::fs::symlink("../..", dir.path("tree/y/up2")).unwrap();
    let r = check_tree(&dir);
    assert_eq!(ok_lines(&r, "a.frag"), 1, "{}", r.out());
    assert_eq!(ok_lines(&r, "b.vert"), 1, "{}", r.out());
    assert_eq!(r.out().lines().count(), 2, "{}", r.out());
}

#[test]
fn a_file_reached_through_a_link_is_checked_once() {
    let dir = Scratch::new("samefile");
    dir.write("tree/real/a.frag", VALID_FRAG);
    std::os::unix::fs::symlink("real", dir.path("tree/alias")).unwrap();
    std::os::unix::fs::symlink("real/a.frag", dir.path("tree/b.frag")).unwrap();
    let r = shadelab(&dir, &["check", "tree", "tree/real/a.frag"]);
    r.expect(0, &[]);
    assert_eq!(r.out().lines().count(), 1, "{}", r.out());
}

fn mkfifo(path: &Path) -> bool {
    Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn a_fifo_named_like_a_shader_is_skipped_with_a_warning() {
    let dir = Scratch::new("fifo");
    dir.write("tree/a.frag", VALID_FRAG);
    if !mkfifo(&dir.path("tree/x.frag")) {
        eprintln!("SKIPPED: mkfifo failed");
        return;
    }
    let r = check_tree(&dir);
    assert_eq!(ok_lines(&r, "a.frag"), 1, "{}", r.out());
    assert_one_warning(&r, &["x.frag", "FIFO"]);
    // Named on the command line, it is refused the same way, unopened.
    let r = shadelab(&dir, &["check", "tree/x.frag"]);
    r.expect(2, &["x.frag", "FIFO"]);
}

// ---- check --manifest ----

const HEADER: &str = "path\tstage\tglsl_version\texpect_result\tcheck_link\n";

#[test]
fn a_manifest_of_missing_files_is_an_error_not_agreement() {
    let dir = Scratch::new("missing");
    dir.write(
        "m.tsv",
        format!("{HEADER}gone.frag\tfrag\t3.30\tfail\tfalse\nalso.vert\tvert\t330\tfail\tfalse\n"),
    );
    let r = shadelab(&dir, &["check", "--manifest", "m.tsv"]);
    r.expect(2, &["m.tsv:2:", "gone.frag", "no such file"]);
    assert!(!r.out().contains("agreement"), "{}", r.out());
}

#[test]
fn a_fifo_case_is_refused_unopened() {
    let dir = Scratch::new("fifocase");
    if !mkfifo(&dir.path("pipe.frag")) {
        eprintln!("SKIPPED: mkfifo failed");
        return;
    }
    dir.write(
        "m.tsv",
        format!("{HEADER}pipe.frag\tfrag\t330\tpass\tfalse\n"),
    );
    let r = shadelab(&dir, &["check", "--manifest", "m.tsv"]);
    r.expect(2, &["m.tsv:2:", "not a regular file"]);
}

#[test]
fn bad_manifest_fields_name_their_row_and_column() {
    let dir = Scratch::new("fields");
    dir.write("ok.frag", VALID_FRAG);
    for (row, want) in [
        (
            "ok.frag\tfrag\tabc\tpass\tfalse",
            "m.tsv:2: column 3 (glsl_version): `abc`",
        ),
        (
            "ok.frag\tpixel\t330\tpass\tfalse",
            "m.tsv:2: column 2 (stage): `pixel`",
        ),
        (
            "ok.frag\tfrag\t330\tmaybe\tfalse",
            "m.tsv:2: column 4 (expect_result): `maybe`",
        ),
        (
            "ok.frag\tfrag\t1.\tpass\tfalse",
            "m.tsv:2: column 3 (glsl_version): `1.`",
        ),
    ] {
        dir.write("m.tsv", format!("{HEADER}{row}\n"));
        let r = shadelab(&dir, &["check", "--manifest", "m.tsv"]);
        assert_eq!(r.code, Some(2), "{row}: {}", r.stderr);
        assert!(r.stderr.contains(want), "{row}: {}", r.stderr);
    }
    // The good row runs.
    dir.write(
        "m.tsv",
        format!("{HEADER}ok.frag\tfrag\t1.30\tpass\tfalse\n"),
    );
    let r = shadelab(&dir, &["check", "--manifest", "m.tsv"]);
    r.expect(0, &[]);
    assert!(r.out().contains("agreement 100.0%"), "{}", r.out());
}

// ---- values that set nothing ----

/// A preset in `dir` with a fragment shader that declares a ranged float,
/// a sampler, a vec3 and an engine-fed uniform, plus `uniforms` as its
/// `[uniforms]` table.
fn value_preset(dir: &Scratch, uniforms: &str) -> String {
    dir.write(
        "v.frag",
        "#version 330 core\n\
         in vec3 worldPos;\nin mat3 TBN;\nin vec2 texCoord;\n\
         uniform float gain; // @range(0, 2)\n\
         uniform sampler2D albedoMap;\n\
         uniform vec3 tint;\n\
         uniform float lightIntensity;\n\
         out vec4 c;\n\
         void main() { c = vec4(tint * gain * lightIntensity, 1.0) + texture(albedoMap, texCoord); }\n",
    );
    let vert = root().join("shaders/common.vert");
    dir.write(
        "v.toml",
        format!(
            "name = \"v\"\n[[pass]]\nkind = \"forward\"\nvertex = {:?}\nfragment = \"v.frag\"\n\
             [[object]]\nshape = \"sphere\"\n[uniforms]\n{uniforms}",
            vert.to_str().unwrap()
        ),
    );
    "v.toml".into()
}

fn render_preset(dir: &Scratch, preset: &str, sets: &[&str]) -> Run {
    let mut args = vec!["render", preset, "--size", "16x16", "-o", "v.png"];
    for s in sets {
        args.extend(["--set", s]);
    }
    shadelab(dir, &args)
}

#[test]
fn set_values_that_set_nothing_are_named() {
    let dir = Scratch::new("set");
    let preset = value_preset(&dir, "");
    let r = render_preset(
        &dir,
        &preset,
        &[
            "nosuch=1",
            "tint=1,2",
            "albedoMap=1",
            "lightIntensity=5",
            "gain=-5",
            "tint=0.5",
        ],
    );
    r.expect(0, &[]);
    let w = r.warnings();
    let has = |key: &str, why: &str| w.iter().any(|l| l.contains(key) && l.contains(why));
    // The last `--set tint` wins, and fits: no word about tint.
    assert!(!w.iter().any(|l| l.contains("tint")), "{w:?}");
    assert!(has("--set nosuch", "no shader"), "{w:?}");
    assert!(has("--set albedoMap", "sampler"), "{w:?}");
    assert!(has("--set lightIntensity", "fed by the engine"), "{w:?}");
    assert!(has("--set gain", "outside @range(0, 2)"), "{w:?}");
    assert_eq!(w.len(), 4, "{w:?}");
    assert!(w.iter().all(|l| l.lines().count() == 1));

    let r = render_preset(&dir, &preset, &["tint=1,2"]);
    assert!(
        r.warnings()
            .iter()
            .any(|l| l.contains("--set tint") && l.contains("takes 3 numbers, got 2")),
        "{}",
        r.stderr
    );
}

#[test]
fn set_refuses_non_finite_numbers() {
    let dir = Scratch::new("nan");
    let preset = value_preset(&dir, "");
    for bad in [
        "gain=nan",
        "gain=inf",
        "gain=-inf",
        "gain=1e39",
        "tint=1,NaN,0",
    ] {
        let r = render_preset(&dir, &preset, &[bad]);
        assert_eq!(r.code, Some(2), "{bad}: {}", r.stderr);
        assert!(
            r.stderr.contains("not a finite number"),
            "{bad}: {}",
            r.stderr
        );
        assert!(!dir.path("v.png").exists(), "{bad}: nothing rendered");
    }
}

#[test]
fn preset_uniforms_that_set_nothing_are_named() {
    let dir = Scratch::new("uniforms");
    let preset = value_preset(
        &dir,
        "lightIntensity = 3.0\nalbedoMap = 1.0\nnosuch = 1.0\ntint = [1.0, 2.0]\ngain = 1.0\n",
    );
    let r = render_preset(&dir, &preset, &[]);
    r.expect(0, &[]);
    let w = r.warnings();
    for key in ["lightIntensity", "albedoMap", "nosuch", "tint"] {
        let key = format!("v.toml: `uniforms.{key}`");
        assert!(w.iter().any(|l| l.contains(&key)), "{key}: {w:?}");
    }
    assert_eq!(w.len(), 4, "gain is used as given: {w:?}");
}

#[test]
fn shipped_presets_render_without_a_warning() {
    let dir = Scratch::new("shipped");
    let mut presets: Vec<PathBuf> = fs::read_dir(root().join("presets"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    presets.sort();
    assert!(presets.len() >= 5, "{presets:?}");
    for preset in presets {
        let preset = preset.to_str().unwrap();
        let r = shadelab(&dir, &["render", preset, "--size", "16x16", "-o", "s.png"]);
        r.expect(0, &[]);
        assert!(r.warnings().is_empty(), "{preset}: {}", r.stderr);
    }
}

// ---- scene files ----

/// A preset in `dir` drawing `m.obj` (written from `obj`) with the shipped
/// flat shaders; `extra` is appended (an `[environment]`, say).
fn model_preset(dir: &Scratch, obj: &[u8], extra: &str) -> String {
    dir.write("m.obj", obj);
    let shader = |name: &str| root().join("shaders").join(name).display().to_string();
    dir.write(
        "m.toml",
        format!(
            "name = \"m\"\n[[pass]]\nkind = \"forward\"\nvertex = {:?}\nfragment = {:?}\n\
             [[object]]\nshape = \"model\"\nmodel = \"m.obj\"\n{extra}",
            shader("common.vert"),
            shader("flat.frag")
        ),
    );
    "m.toml".into()
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

#[test]
fn obj_garbage_says_what_is_wrong() {
    let dir = Scratch::new("objbin");
    let preset = model_preset(&dir, b"v 0 0 0\n\xff\xfe\x00\x01 binary\n", "");
    let r = render_preset(&dir, &preset, &[]);
    r.expect(1, &["m.obj", "line 2", "not UTF-8 text"]);
}

#[test]
fn a_nan_vertex_is_an_error_at_its_line() {
    let dir = Scratch::new("objnan");
    for bad in ["nan", "inf", "1e39"] {
        let obj = format!("v 0 0 0\nv {bad} 0 0\nv 0 1 0\nf 1 2 3\n");
        let preset = model_preset(&dir, obj.as_bytes(), "");
        let r = render_preset(&dir, &preset, &[]);
        r.expect(1, &["m.obj: line 2", bad, "not a finite number"]);
    }
}

#[test]
fn a_missing_mtl_warns_like_a_missing_texture() {
    let dir = Scratch::new("nomtl");
    let obj = format!("mtllib gone.mtl\n{TRIANGLE}");
    let preset = model_preset(&dir, obj.as_bytes(), "");
    let r = render_preset(&dir, &preset, &[]);
    r.expect(0, &[]);
    assert_one_warning(&r, &["gone.mtl", "not found"]);
    assert_eq!(r.stderr.lines().count(), 1, "said once: {}", r.stderr);
    assert!(image::open(dir.path("v.png")).is_ok());
}

/// The start of a PNG that claims `side`×`side` RGB pixels: enough for a
/// decoder to weigh it (and refuse it) without megabytes of data.
fn png_header(side: u32) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(side.to_be_bytes());
    ihdr.extend(side.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]); // 8-bit RGB, no interlace
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(crc32(&ihdr).to_be_bytes());
    png
}

#[test]
fn an_environment_that_does_not_decode_warns_like_a_texture() {
    let dir = Scratch::new("env");
    for image in [b"not a png at all".to_vec(), png_header(16384)] {
        dir.write("sky.png", image);
        let preset = model_preset(
            &dir,
            TRIANGLE.as_bytes(),
            "[environment]\nkind = \"file\"\npath = \"sky.png\"\n",
        );
        let r = render_preset(&dir, &preset, &[]);
        r.expect(0, &[]);
        assert_one_warning(&r, &["sky.png", "black environment"]);
    }
}

#[test]
fn a_fov_that_rounds_to_180_says_so() {
    let dir = Scratch::new("fov");
    let preset = model_preset(&dir, TRIANGLE.as_bytes(), "[camera]\nfov = 179.9999999\n");
    let r = render_preset(&dir, &preset, &[]);
    r.expect(
        2,
        &["camera.fov", "found 180 (after rounding to a 32-bit float"],
    );
}

#[test]
fn a_symlink_loop_is_named_as_one() {
    let dir = Scratch::new("selflink");
    dir.write("tree/a.frag", VALID_FRAG);
    std::os::unix::fs::symlink("loop.frag", dir.path("tree/loop.frag")).unwrap();
    // Named: an error that says what it is, not "no such file".
    let r = shadelab(&dir, &["check", "tree/loop.frag"]);
    r.expect(2, &["tree/loop.frag", "a symlink loop"]);
    // Met in a folder: a warning, and the rest is checked.
    let r = check_tree(&dir);
    assert_eq!(ok_lines(&r, "a.frag"), 1, "{}", r.out());
    assert_one_warning(&r, &["loop.frag", "a symlink loop"]);
}
