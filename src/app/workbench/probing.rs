//! The pixel probe in the workbench: Ctrl+click in the view probes the
//! pixel under the pointer. The object pass's shaders are judged on a
//! loader thread (they are read from disk); the frame is then drawn
//! offscreen at the view's size and the pixel probed on the frame thread
//! (GL: the textures are read back). It reruns with the cached judgement on
//! every tweak, and is judged again on every reload, until the panel closes.

use std::sync::Arc;

use super::{JobDone, Workbench};
use crate::app::jobs::JobKey;
use crate::gl::{Framebuffer, TextureFormat};
use crate::render::probe::{FrameProbe, PixelReport, ProbeStages, judge_stages};
use crate::ui;

/// What the probe panel shows, and what it needs to run again.
pub(super) struct Probing {
    /// From the top left of the view.
    pixel: [u32; 2],
    /// The view's size when it was asked.
    size: [u32; 2],
    stages: Option<Result<Arc<ProbeStages>, String>>,
    report: Option<PixelReport>,
}

impl Workbench {
    /// Starts probing the pixel at `position` (window pixels, y up).
    pub(super) fn probe_at(&mut self, position: [f32; 2]) {
        let Some([x, y, width, height]) = self.view_under(self.viewport, position) else {
            return;
        };
        if width < 1.0 || height < 1.0 {
            return;
        }
        let size = [width as u32, height as u32];
        let column = ((position[0] - x).floor() as u32).min(size[0] - 1);
        let row_up = ((position[1] - y).floor() as u32).min(size[1] - 1);
        self.probe = Some(Probing {
            pixel: [column, size[1] - 1 - row_up],
            size,
            stages: None,
            report: None,
        });
        self.request_probe_stages();
    }

    /// Judges the object pass's shaders for the probe, on a loader thread.
    pub(super) fn request_probe_stages(&mut self) {
        if self.probe.is_none() {
            return;
        }
        let Some(pass) = self.renderer.object_pass() else {
            if let Some(p) = &mut self.probe {
                p.stages = Some(Err("no pass draws the scene's objects".into()));
            }
            return;
        };
        let (_, vertex, fragment) = self.renderer.pass_info(pass);
        let (vertex, fragment) = (vertex.to_path_buf(), fragment.to_path_buf());
        let roots = self.preset.include_roots();
        self.spawn(Some(JobKey::Probe), move || {
            JobDone::ProbeStages(judge_stages(&vertex, &fragment, &roots).map(Arc::new))
        });
    }

    pub(super) fn probe_stages_judged(&mut self, stages: Result<Arc<ProbeStages>, String>) {
        if let Some(p) = &mut self.probe {
            p.stages = Some(stages);
            self.rerun_probe();
        }
    }

    /// Probes the pixel again on a fresh offscreen frame (after a tweak).
    pub(super) fn rerun_probe(&mut self) {
        let Some(probe) = &self.probe else {
            return;
        };
        let Some(stages) = probe.stages.clone() else {
            return;
        };
        let (pixel, [w, h]) = (probe.pixel, probe.size);
        let report = match Framebuffer::color_depth(&self.gl, w, h, TextureFormat::Rgba8) {
            Ok(target) => {
                FrameProbe::with_stages(&mut self.renderer, &self.gl, &target, stages).at(pixel)
            }
            Err(e) => PixelReport {
                pixel,
                not_modelled: vec![format!("no offscreen target: {e}")],
                ..PixelReport::default()
            },
        };
        if let Some(p) = &mut self.probe {
            p.report = Some(report);
        }
    }

    /// The probe panel's model, while it is open.
    pub(super) fn probe_model(&self) -> Option<ui::ProbePanelModel> {
        let p = self.probe.as_ref()?;
        Some(ui::ProbePanelModel {
            pixel: p.pixel,
            pending: p.report.is_none() && !matches!(p.stages, Some(Err(_))),
            report: p.report.clone(),
            error: match &p.stages {
                Some(Err(e)) => Some(e.clone()),
                _ => None,
            },
        })
    }
}
