//! The view's own state: the panels shown or not, fullscreen, the
//! `time`/`frame` clock (paused, scrubbed), the pointer for the `mouse`
//! uniform, screenshots of the window and the toast that names them. The
//! window maps keys to the actions and does what the state asks of it
//! (fullscreen, reading its framebuffer); the state is here.

use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

use crate::render::image_file::ImageTarget;
use crate::scene::pick::{Ray, pick};
use crate::ui;

use super::super::capture::screenshot_name;
use super::{JobDone, Workbench};

/// How long a toast stays.
const TOAST_FOR: Duration = Duration::from_secs(4);

pub(super) struct ViewState {
    pub(super) ui_hidden: bool,
    pub(super) fullscreen: bool,
    paused: bool,
    /// Seconds on the clock, and frames counted while it runs.
    time: f32,
    frame: u64,
    /// When the clock last advanced.
    ticked: Option<Instant>,
    mouse: [f32; 4],
    toast: Option<(String, Instant)>,
    /// Shift+F12 asked for the window: where its image goes.
    window_capture: Option<PathBuf>,
    /// Text for the window's clipboard (an export copied).
    pub(super) clipboard: Option<String>,
    /// The last screenshot's path and how many had it (within a second).
    last_name: Option<(PathBuf, u32)>,
}

impl ViewState {
    pub(super) fn new() -> ViewState {
        ViewState {
            ui_hidden: false,
            fullscreen: false,
            paused: false,
            time: 0.0,
            frame: 0,
            ticked: None,
            mouse: [0.0; 4],
            toast: None,
            window_capture: None,
            clipboard: None,
            last_name: None,
        }
    }

    /// Advances the clock to `now` unless it is paused.
    fn tick(&mut self, now: Instant) {
        if !self.paused {
            if let Some(last) = self.ticked {
                self.time += (now - last).as_secs_f32();
            }
            self.frame += 1;
        }
        self.ticked = Some(now);
    }

    pub(super) fn toast(&mut self, text: String) {
        self.toast = Some((text, Instant::now()));
    }
}

impl Workbench {
    /// The view's actions: none of them draws or touches files here.
    pub(super) fn apply_view(&mut self, action: ui::UiAction) {
        let view = &mut self.view;
        match action {
            ui::UiAction::ToggleUi => {
                view.ui_hidden = !view.ui_hidden;
                if view.ui_hidden {
                    view.toast("UI hidden: Tab shows it".into());
                }
            }
            ui::UiAction::ToggleFullscreen => view.fullscreen = !view.fullscreen,
            ui::UiAction::SetTimePaused(paused) => view.paused = paused,
            ui::UiAction::ScrubTime(seconds) if seconds.is_finite() => view.time = seconds.max(0.0),
            ui::UiAction::Pointer {
                position,
                left,
                right,
            } => {
                let [x, y, ..] = self.viewport;
                let button = |down: bool| if down { 1.0 } else { 0.0 };
                view.mouse = [
                    position[0] - x as f32,
                    position[1] - y as f32,
                    button(left),
                    button(right),
                ];
            }
            ui::UiAction::VsyncSet { on, refused } => view.toast(match refused {
                None if on => "Vsync on (V)".into(),
                None => "Vsync off: frames as fast as they come (V)".into(),
                Some(why) => format!("The driver refused to switch vsync: {why}"),
            }),
            ui::UiAction::ScreenshotWithUi => {
                self.view.window_capture = Some(self.next_screenshot_path())
            }
            _ => {}
        }
    }

    /// The object drawn at `position` (window pixels, y up) of the last
    /// frame's view: every pane shows the same scene through the same
    /// camera, framed for the pane's own aspect.
    pub(super) fn node_at(&self, position: [f32; 2]) -> Option<usize> {
        let [x, y, width, height] = self.view_under(self.viewport, position)?;
        if width < 1.0 || height < 1.0 {
            return None;
        }
        let ndc = [
            2.0 * (position[0] - x) / width - 1.0,
            2.0 * (position[1] - y) / height - 1.0,
        ];
        let camera = &self.renderer.camera;
        let ray = Ray::through_ndc(&camera.view_projection(width / height), ndc)?;
        pick(self.renderer.scene(), ray)
    }

    /// `preset-YYYYmmdd-HHMMSS.png` in the screenshot folder; a second one
    /// within the same second gets `-2`, `-3`, … rather than replacing it.
    pub(super) fn next_screenshot_path(&mut self) -> PathBuf {
        let path = self
            .screenshot_dir
            .join(screenshot_name(&self.preset.name, SystemTime::now()));
        let repeat = match &mut self.view.last_name {
            Some((last, count)) if *last == path => {
                *count += 1;
                *count
            }
            last => {
                *last = Some((path.clone(), 1));
                1
            }
        };
        if repeat == 1 {
            return path;
        }
        let stem = path.file_stem().unwrap_or_default().to_string_lossy();
        path.with_file_name(format!("{stem}-{repeat}.png"))
    }

    /// Before a frame: the clock ticks and every renderer gets it and the pointer.
    pub(super) fn feed_view(&mut self) {
        let now = Instant::now();
        self.view.tick(now);
        if self
            .view
            .toast
            .as_ref()
            .is_some_and(|(_, since)| now - *since > TOAST_FOR)
        {
            self.view.toast = None;
        }
        let (clock, mouse) = (Some((self.view.time, self.view.frame)), self.view.mouse);
        for r in self.renderers_mut() {
            r.clock = clock;
            r.mouse = mouse;
        }
    }

    /// Where the window should write its next painted frame, UI included
    /// (Shift+F12), once: it reads its framebuffer after painting and
    /// hands the pixels to [`Workbench::save_window_capture`].
    pub fn take_window_capture(&mut self) -> Option<PathBuf> {
        self.view.window_capture.take()
    }

    /// Text the user asked to copy (an export to the clipboard), for the
    /// window to put on its clipboard.
    pub fn take_clipboard(&mut self) -> Option<String> {
        self.view.clipboard.take()
    }

    /// Writes a window capture (top-down RGBA8) on a loader thread.
    pub fn save_window_capture(&mut self, path: PathBuf, rgba: Vec<u8>, width: u32, height: u32) {
        self.spawn(None, move || {
            let written = ImageTarget::parse(&path).and_then(|t| t.write(&rgba, width, height));
            JobDone::Screenshot { path, written }
        });
    }

    pub(super) fn view_model(&self) -> ui::ViewModel {
        ui::ViewModel {
            ui_hidden: self.view.ui_hidden,
            fullscreen: self.view.fullscreen,
            paused: self.view.paused,
            time: self.view.time,
            toast: self.view.toast.as_ref().map(|(text, _)| text.clone()),
        }
    }
}
