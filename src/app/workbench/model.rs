//! What [`Workbench::model`] builds: the panels' plain data from the
//! renderer, the reload pipeline, the problems and the folder lists.

use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Origin, Severity};
use crate::glsl::validate::Verdict;
use crate::render::semantic::Semantic;
use crate::ui::{self, ProblemKind};

use super::super::files::same_file;
use super::super::jobs::JobKey;
use super::Workbench;

impl Workbench {
    /// Everything the panels draw, as plain data.
    pub fn model(&self) -> ui::WorkbenchModel {
        let root = self
            .preset
            .source
            .as_ref()
            .and_then(|p| p.parent())
            .map(Path::to_path_buf);
        let problems = self.problem_rows(root.clone());
        let uniforms = self
            .specs
            .iter()
            .enumerate()
            .map(|(pass, specs)| ui::PassUniforms {
                pass: if pass < self.renderer.pass_count() {
                    self.renderer.pass_info(pass).0.as_str().to_string()
                } else {
                    String::new()
                },
                specs: specs.clone(),
                values: self.uniform_values(specs, root.clone()),
                shaders: self.preset.passes.get(pass).map(|p| {
                    [&p.vertex, &p.fragment]
                        .map(|f| f.file_name().unwrap_or_default().to_string_lossy().into())
                }),
            })
            .collect();
        let count = |s: Severity| {
            problems
                .entries
                .iter()
                .filter(|e| e.diagnostic.severity == s)
                .count()
        };
        let status = ui::StatusModel {
            fps: if self.frame_ms > 0.0 {
                1000.0 / self.frame_ms
            } else {
                0.0
            },
            frame_ms: self.frame_ms,
            passes: self
                .renderer
                .pass_gpu_ms()
                .into_iter()
                .map(|(kind, ms)| ui::PassTiming {
                    label: kind.as_str().to_string(),
                    gpu_ms: ms,
                })
                .collect(),
            reload: self.reload_timing.clone(),
            verdicts: self.verdicts(),
            errors: count(Severity::Error),
            warnings: count(Severity::Warning),
        };
        let mut scene = ui::ScenePanelModel::from_scene(self.renderer.scene());
        scene.root = root;
        scene.selected = self.selected;
        scene.drop_slot = self.drop_slot;
        scene.environment = self.environment.as_ref().map(|(path, _)| path.clone());
        scene.image_files = self.files.images.clone();
        scene.model_files = self.files.models.clone();
        scene.path_completions = self.completions.clone();
        ui::WorkbenchModel {
            title: format!("shadelab — {}", self.preset.name),
            toolbar: ui::ToolbarModel {
                split: self.compare.split,
            },
            view: self.view_model(),
            comparison: self.comparison_model(),
            scene_controls: self.scene_controls(),
            problems,
            uniforms,
            scene,
            status,
            probe: self.probe_model(),
            // What the scene waits for; not the problems' texts, the
            // portability rows or the probe (they have their own places).
            loading: self.jobs.pending(|k| {
                !matches!(k, JobKey::Sources | JobKey::Portability(_) | JobKey::Probe)
            }),
        }
    }

    /// Errors and warnings of every kind: the renderer's warnings, the
    /// workbench's failures, then every pass's diagnostics.
    fn problem_rows(&self, root: Option<PathBuf>) -> ui::ErrorPanelModel {
        let mut panel = ui::ErrorPanelModel {
            root,
            ..Default::default()
        };
        // What the renderer passed over has no file line; listed first.
        for w in self.renderer.warnings() {
            panel.entries.push(ui::ErrorEntry::of_kind(
                ProblemKind::Render,
                Diagnostic::warning(Origin::Render, w.clone()),
                None,
            ));
        }
        for p in self.problems.iter() {
            let text = p
                .diagnostic
                .location
                .as_ref()
                .and_then(|l| self.sources.get(&l.file));
            let mut entry =
                ui::ErrorEntry::of_kind(p.kind, p.diagnostic.clone(), text.map(String::as_str));
            entry.file = p.file.clone();
            panel.entries.push(entry);
        }
        // What the export targets lack: warnings at the user's lines.
        for d in self.portable.iter().flatten() {
            let text = d.location.as_ref().and_then(|l| self.sources.get(&l.file));
            panel.entries.push(ui::ErrorEntry::of_kind(
                ProblemKind::Portable,
                d.clone(),
                text.map(String::as_str),
            ));
        }
        if let Some(reload) = &self.reload {
            for status in reload.statuses() {
                panel.stale |= !status.current;
                panel.placeholder |= status.placeholder;
                for d in status
                    .diagnostics
                    .iter()
                    .filter(|d| d.severity != Severity::Note)
                {
                    // Excerpts come from texts a loader thread read.
                    let text = d.location.as_ref().and_then(|l| self.sources.get(&l.file));
                    panel
                        .entries
                        .push(ui::ErrorEntry::new(d.clone(), text.map(String::as_str)));
                }
            }
        }
        panel
    }

    fn uniform_values(
        &self,
        specs: &[ui::ControlSpec],
        root: Option<PathBuf>,
    ) -> ui::UniformValues {
        let mut v = ui::UniformValues::resolve(
            specs,
            self.renderer.overrides(),
            &self.material_values(specs),
            self.renderer.preset_uniforms(),
        );
        v.overridden.extend(self.edited_in_scope(specs));
        v.scope = self.scope_label();
        v.root = root;
        v.image_files = self.files.images.clone();
        v.can_save = self.preset.source.is_some();
        // What the engine feeds, shown as the last frame fed it; a
        // per-object value (the world and normal matrices) is the selected
        // node's, and differs per object when none is selected.
        for semantic in Semantic::ALL {
            let name = semantic.name();
            if v.overridden.contains(name) || !specs.iter().any(|s| s.name == name) {
                continue;
            }
            v.sources.insert(name.to_string(), ui::ValueSource::Engine);
            match self.renderer.fed_value(semantic, self.selected) {
                Some(value) => v.current.insert(name.to_string(), value),
                None => v.current.remove(name),
            };
        }
        v
    }

    /// naga's verdict per pass, of the latest build as the banner speaks
    /// of it, not of the program still drawing.
    fn verdicts(&self) -> Vec<ui::PassVerdict> {
        (0..self.renderer.pass_count())
            .map(|i| {
                let (kind, ..) = self.renderer.pass_info(i);
                let mut verdict = ui::PassVerdict::of(kind.as_str(), self.renderer.program(i));
                if let Some(status) = self.reload.as_ref().and_then(|r| r.statuses().get(i))
                    && !status.current
                {
                    let failed_in = |path: &Path| {
                        status.diagnostics.iter().any(|d| {
                            d.is_error() && d.location.as_ref().is_some_and(|l| l.file == path)
                        })
                    };
                    let vertex = failed_in(&status.vertex);
                    if vertex {
                        verdict.vertex = Verdict::Error;
                    }
                    if !vertex || failed_in(&status.fragment) {
                        verdict.fragment = Verdict::Error;
                    }
                }
                verdict
            })
            .collect()
    }

    fn scene_controls(&self) -> ui::SceneControlsModel {
        let light = self.renderer.light;
        let name = |p: &PathBuf, stem: bool| {
            let part = if stem { p.file_stem() } else { p.file_name() };
            part.unwrap_or_default().to_string_lossy().into_owned()
        };
        // The model picker shows the model in the scene when it is one of its files.
        let current_model = match self.preset.objects.as_slice() {
            [object] => match &object.shape {
                crate::preset::Shape::Model { path } => {
                    self.files.models.iter().position(|m| same_file(m, path))
                }
                _ => None,
            },
            _ => None,
        };
        ui::SceneControlsModel {
            presets: self.files.presets.iter().map(|p| name(p, true)).collect(),
            current_preset: self
                .files
                .presets
                .iter()
                .position(|p| Some(p) == self.preset.source.as_ref()),
            models: self.files.models.iter().map(|p| name(p, false)).collect(),
            current_model,
            light: ui::LightModel::from_direction(light.direction, light.color, light.intensity),
        }
    }
}
