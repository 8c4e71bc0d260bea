//! The comparison view: 2 to 4 panes side by side, or a wipe between two,
//! each pane the same scene, camera and light under another preset's
//! lighting model (its passes and `[uniforms]`). A pane's preset and
//! shaders are read and judged on a loader job; its programs are linked
//! and its renderer built on the frame thread when the job comes back.

use std::path::{Path, PathBuf};

use crate::diag::Diagnostic;
use crate::gl::Framebuffer;
use crate::glsl::source::{FsLoader, Rooted};
use crate::preset::Preset;
use crate::render::Renderer;
use crate::render::program::{self, PassProgram, Prepared, ProgramError};
use crate::ui::{self, ProblemKind, SplitView};

use super::super::files::same_file;
use super::super::jobs::JobKey;
use super::super::problems::Problem;
use super::{JobDone, Workbench};

/// The preset files a new pane shows first, in this order, after the open
/// preset itself: the shipped lighting models from simplest up.
const DEFAULT_PANES: &[&str] = &["flat", "blinn_phong", "pbr"];

/// What a pane shows.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum PaneSource {
    /// The open preset, drawn by the workbench's own renderer.
    Open,
    /// Another preset file's lighting model.
    File(PathBuf),
}

/// One pane of the comparison.
pub(super) struct Pane {
    source: PaneSource,
    /// The lighting model the pane's renderer draws: its preset as read.
    look: Option<Look>,
    /// `None` for [`PaneSource::Open`], while the first load runs, or
    /// when it failed.
    renderer: Option<Renderer>,
    /// A load for this pane is in flight.
    loading: bool,
}

/// A pane preset's part in the pane: what it is called and draws with.
#[derive(Clone)]
struct Look {
    label: String,
    passes: Vec<crate::preset::Pass>,
    uniforms: crate::preset::Uniforms,
}

/// A pane's load as a loader thread finished it: its preset and each
/// pass's program judged (without GL), or why not.
pub(super) struct PaneLoad {
    pane: usize,
    source: PathBuf,
    loaded: Result<(Box<Preset>, Vec<JudgedPass>), Box<Problem>>,
}

/// One pass's program judged without GL, or why it cannot be built.
type JudgedPass = Result<Prepared, ProgramError>;

/// The comparison's state.
pub(super) struct Comparison {
    pub(super) split: SplitView,
    panes: Vec<Pane>,
    /// The wipe's line: a fraction of the view's width from its left.
    divider: f32,
}

impl Comparison {
    pub(super) fn new() -> Comparison {
        Comparison {
            split: SplitView::Single,
            panes: Vec::new(),
            divider: 0.5,
        }
    }

    /// The panes' own renderers (not the open preset's).
    pub(super) fn renderers_mut(&mut self) -> impl Iterator<Item = &mut Renderer> {
        self.panes.iter_mut().filter_map(|p| p.renderer.as_mut())
    }
}

impl Workbench {
    /// Shows one view, 2 to 4 panes or a wipe. Panes kept keep what they
    /// show; new ones start loading the next default lighting model.
    pub(super) fn set_split(&mut self, split: SplitView) {
        self.compare.split = split;
        let count = if split == SplitView::Single {
            0
        } else {
            split.count()
        };
        // Loads for the panes dropped are stale.
        for pane in count..self.compare.panes.len() {
            self.jobs.supersede(JobKey::Pane(pane));
        }
        self.compare.panes.truncate(count);
        while self.compare.panes.len() < count {
            let source = self.default_pane_source();
            let pane = self.compare.panes.len();
            self.compare.panes.push(Pane {
                source: PaneSource::Open,
                look: None,
                renderer: None,
                loading: false,
            });
            self.show_in_pane(pane, source);
        }
        if count == 0 {
            self.problems.solved_all(ProblemKind::SplitView);
        }
    }

    /// Shows the preset at `index` of the folder's list in a pane.
    pub(super) fn set_pane_preset(&mut self, pane: usize, index: usize) {
        let Some(path) = self.files.presets.get(index).cloned() else {
            return;
        };
        if pane >= self.compare.panes.len() {
            return;
        }
        let source = if self.is_open_preset(&path) {
            PaneSource::Open
        } else {
            PaneSource::File(path)
        };
        self.show_in_pane(pane, source);
    }

    pub(super) fn set_wipe_divider(&mut self, fraction: f32) {
        if fraction.is_finite() {
            self.compare.divider = fraction.clamp(0.0, 1.0);
        }
    }

    /// The next default pane: the open preset, then the shipped lighting
    /// models, then the folder's other presets, each shown once.
    fn default_pane_source(&self) -> PaneSource {
        let shown = |path: &Path| {
            self.compare
                .panes
                .iter()
                .any(|p| matches!(&p.source, PaneSource::File(f) if same_file(f, path)))
        };
        if !self
            .compare
            .panes
            .iter()
            .any(|p| p.source == PaneSource::Open)
        {
            return PaneSource::Open;
        }
        let stem_rank = |path: &PathBuf| {
            let stem = path.file_stem().unwrap_or_default().to_string_lossy();
            DEFAULT_PANES
                .iter()
                .position(|d| *d == stem)
                .unwrap_or(DEFAULT_PANES.len())
        };
        let mut candidates: Vec<&PathBuf> = self.files.presets.iter().collect();
        candidates.sort_by_key(|p| stem_rank(p));
        candidates
            .into_iter()
            .find(|p| !self.is_open_preset(p) && !shown(p))
            .map_or(PaneSource::Open, |p| PaneSource::File(p.clone()))
    }

    fn is_open_preset(&self, path: &Path) -> bool {
        self.preset
            .source
            .as_deref()
            .is_some_and(|open| same_file(open, path))
    }

    /// Points a pane at `source`; another preset's file is read and its
    /// shaders judged on a loader job (the pane keeps what it drew until
    /// the job comes back good).
    fn show_in_pane(&mut self, pane: usize, source: PaneSource) {
        let path = match &source {
            PaneSource::Open => {
                self.jobs.supersede(JobKey::Pane(pane));
                let p = &mut self.compare.panes[pane];
                p.source = source;
                p.renderer = None;
                p.look = None;
                p.loading = false;
                self.problems
                    .solved(ProblemKind::SplitView, &pane_subject(pane));
                return;
            }
            PaneSource::File(path) => path.clone(),
        };
        self.compare.panes[pane].loading = true;
        self.compare.panes[pane].source = source;
        let include_roots = self.preset.extra_include_roots.clone();
        self.spawn(Some(JobKey::Pane(pane)), move || {
            JobDone::Pane(load_pane(pane, path, include_roots))
        });
    }

    /// Links a pane's programs and builds its renderer over the current
    /// scene; a failure keeps what the pane drew before and is a row.
    pub(super) fn finish_pane(&mut self, load: PaneLoad) {
        let PaneLoad {
            pane,
            source,
            loaded,
        } = load;
        let Some(slot) = self.compare.panes.get_mut(pane) else {
            return;
        };
        slot.loading = false;
        let subject = pane_subject(pane);
        let (preset, prepared) = match loaded {
            Ok(loaded) => loaded,
            Err(problem) => {
                self.problems.report(problem.about(subject));
                return;
            }
        };
        let mut programs = Vec::new();
        for prepared in prepared {
            match prepared.and_then(|p| program::link(&self.gl, p)) {
                Ok(p) => programs.push(p),
                Err(error) => {
                    self.problems
                        .report(program_problem(pane, &source, error.diagnostics));
                    return;
                }
            }
        }
        let look = Look {
            label: pane_label(&preset.name, &preset),
            passes: preset.passes.clone(),
            uniforms: preset.uniforms.clone(),
        };
        match self.pane_renderer(&look, programs) {
            Ok(renderer) => {
                let slot = &mut self.compare.panes[pane];
                slot.renderer = Some(renderer);
                slot.look = Some(look);
                self.problems.solved(ProblemKind::SplitView, &subject);
            }
            Err(e) => self.problems.report(
                Problem::new(ProblemKind::SplitView, format!("{}: {e}", source.display()))
                    .about(subject)
                    .in_file(&source),
            ),
        }
    }

    /// A renderer of `look`'s passes over the open preset's scene, with
    /// the user's tweaks and material edits.
    fn pane_renderer(
        &self,
        look: &Look,
        programs: Vec<PassProgram>,
    ) -> Result<Renderer, crate::render::RenderError> {
        let mut preset = self.preset.clone();
        preset.passes = look.passes.clone();
        preset.uniforms = look.uniforms.clone();
        let colour = self.renderer.colour_uniform();
        let mut renderer = Renderer::pane(&self.renderer, &preset, programs, colour)?;
        renderer.set_profiling(false);
        self.store.apply(&mut renderer);
        super::scope::apply_material_edits(&self.material_edits, &mut renderer);
        Ok(renderer)
    }

    /// The scene was swapped: every pane's renderer is rebuilt over the new
    /// one with the programs it already has.
    pub(super) fn rebuild_panes(&mut self) {
        for pane in 0..self.compare.panes.len() {
            let slot = &mut self.compare.panes[pane];
            let (Some(old), Some(look)) = (slot.renderer.take(), slot.look.clone()) else {
                continue;
            };
            match self.pane_renderer(&look, old.into_programs()) {
                Ok(r) => self.compare.panes[pane].renderer = Some(r),
                Err(e) => self.problems.report(
                    Problem::new(ProblemKind::SplitView, e.to_string()).about(pane_subject(pane)),
                ),
            }
        }
    }

    /// Draws the comparison into `rect` of `target`: false for a single view.
    /// The view (`[x, y, width, height]`, GL's y up) that shows the point
    /// `at` of `rect`: its pane in a side-by-side split, else all of it.
    pub(super) fn view_under(&self, rect: [i32; 4], at: [f32; 2]) -> Option<[f32; 4]> {
        let [x, y, width, height] = rect.map(|v| v as f32);
        let inside = |left: f32, span: f32| {
            (left..left + span).contains(&at[0]) && (y..y + height).contains(&at[1])
        };
        let split = self.compare.split;
        if split == SplitView::Single || self.compare.panes.is_empty() {
            return inside(x, width).then_some([x, y, width, height]);
        }
        split
            .pane_columns(x, width)
            .into_iter()
            .take(self.compare.panes.len())
            .find(|&[left, span]| inside(left, span))
            .map(|[left, span]| [left, y, span, height])
    }

    pub(super) fn draw_comparison(&mut self, target: Option<&Framebuffer>, rect: [i32; 4]) -> bool {
        let split = self.compare.split;
        if split == SplitView::Single || self.compare.panes.is_empty() {
            return false;
        }
        let [x, y, width, height] = rect;
        let columns = split.pane_columns(x as f32, width as f32);
        let divider = x + (width as f32 * self.compare.divider).round() as i32;
        let (camera, light) = (self.renderer.camera, self.renderer.light);
        for (pane, [left, span]) in columns
            .into_iter()
            .enumerate()
            .take(self.compare.panes.len())
        {
            let view = [left as i32, y, span as i32, height];
            // A wipe's two sides share the view, each clipped to its side.
            let clip = match (split, pane) {
                (SplitView::Wipe, 0) => [x, y, divider - x, height],
                (SplitView::Wipe, _) => [divider, y, x + width - divider, height],
                _ => view,
            };
            let renderer = if self.compare.panes[pane].source == PaneSource::Open {
                &mut self.renderer
            } else if let Some(own) = self.compare.panes[pane].renderer.as_mut() {
                own
            } else {
                // Still loading (or failed): the pane's own background.
                self.renderer.state.invalidate();
                clear_rect(&mut self.renderer, target, clip);
                continue;
            };
            renderer.camera = camera;
            renderer.light = light;
            // Each renderer caches GL state; another one just changed it.
            renderer.state.invalidate();
            if clip[2] > 0 {
                renderer.render_clipped(target, view, clip);
            }
        }
        true
    }

    /// The comparison for the overlay: each pane's label and preset.
    pub(super) fn comparison_model(&self) -> ui::ComparisonModel {
        let open_label = pane_label(&self.preset.name, &self.preset);
        let panes = self
            .compare
            .panes
            .iter()
            .map(|p| {
                let (label, path) = match &p.source {
                    PaneSource::Open => (open_label.clone(), self.preset.source.clone()),
                    PaneSource::File(path) => (
                        match &p.look {
                            Some(look) => look.label.clone(),
                            None => path
                                .file_stem()
                                .unwrap_or_default()
                                .to_string_lossy()
                                .into_owned(),
                        },
                        Some(path.clone()),
                    ),
                };
                ui::PaneModel {
                    label,
                    preset: path.and_then(|path| {
                        self.files.presets.iter().position(|p| same_file(p, &path))
                    }),
                    loading: p.loading,
                }
            })
            .collect();
        ui::ComparisonModel {
            split: self.compare.split,
            panes,
            divider: self.compare.divider,
            presets: self
                .files
                .presets
                .iter()
                .map(|p| {
                    p.file_stem()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned()
                })
                .collect(),
        }
    }
}

/// One row for a pane whose program did not build: its first error (its
/// file and line, to copy and open), the others as notes.
fn program_problem(pane: usize, source: &Path, diagnostics: Vec<Diagnostic>) -> Problem {
    let mut errors = diagnostics.into_iter().filter(|d| d.is_error());
    let subject = pane_subject(pane);
    let preset = source.file_name().unwrap_or_default().to_string_lossy();
    let Some(mut first) = errors.next() else {
        return Problem::new(
            ProblemKind::SplitView,
            format!("{subject} ({preset}): its program did not build"),
        )
        .about(subject)
        .in_file(source);
    };
    first.message = format!("{subject} ({preset}): {}", first.message);
    first.notes.extend(errors.map(|d| d.to_string()));
    Problem {
        kind: ProblemKind::SplitView,
        subject,
        diagnostic: first,
        file: None,
    }
}

fn pane_subject(pane: usize) -> String {
    format!("pane {}", pane + 1)
}

/// "PBR sphere grid · pbr.frag": the preset and its lighting model (the
/// forward pass's fragment shader).
fn pane_label(name: &str, preset: &Preset) -> String {
    let model = preset
        .passes
        .iter()
        .find(|p| p.kind == crate::preset::PassKind::Forward)
        .and_then(|p| p.fragment.file_name())
        .map(|f| f.to_string_lossy().into_owned());
    match model {
        Some(model) => format!("{name} · {model}"),
        None => name.to_string(),
    }
}

/// A loader thread's work: the pane's preset read and each pass judged.
fn load_pane(pane: usize, source: PathBuf, include_roots: Vec<PathBuf>) -> PaneLoad {
    let loaded = Preset::load(&source)
        .map_err(|e| Box::new(Problem::preset(&e)))
        .map(|mut preset| {
            preset.extra_include_roots = include_roots;
            let roots = preset.include_roots();
            let mut loader = FsLoader;
            let mut loader = Rooted {
                loader: &mut loader,
                roots: &roots,
            };
            let prepared = preset
                .passes
                .iter()
                .map(|p| program::prepare(&p.vertex, &p.fragment, &mut loader))
                .collect();
            (Box::new(preset), prepared)
        });
    PaneLoad {
        pane,
        source,
        loaded,
    }
}

/// Clears `clip` to the view's background (a pane with nothing to draw yet).
fn clear_rect(renderer: &mut Renderer, target: Option<&Framebuffer>, clip: [i32; 4]) {
    let state = &mut renderer.state;
    state.bind_framebuffer(target);
    state.clear_color(0.05, 0.05, 0.06, 1.0);
    state.set_scissor(Some(clip));
    state.clear(true, true);
    state.set_scissor(None);
}
