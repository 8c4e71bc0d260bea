//! naga's verdict on a bridged shader, mapped back to the user's lines.
//!
//! The stages run in order: bridge → lint → naga parse → naga validate. Each
//! reports [`Diagnostic`]s; none of them panics on user input (naga itself is
//! run under `catch_unwind`, and a panic there becomes an internal error).

use std::cell::RefCell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::mpsc;

use naga::front::glsl::{Frontend, Options};
use naga::valid::{Capabilities, ValidationFlags, Validator};

use super::bridge::{self, Bridged};
use super::check;
use super::limits;
use super::lint;
use super::naga_message::{self, Class};
use super::preprocess::{self, GiveUp};
use super::source::Expanded;
use super::syntax;
use super::token;
use crate::diag::{Diagnostic, Location, Origin, Severity};
use crate::stage::Stage;

/// naga's judgement of one shader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Ok,
    /// naga cannot model something the shader uses; the driver decides.
    Unchecked,
    Error,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Ok => "ok",
            Verdict::Unchecked => "unchecked",
            Verdict::Error => "error",
        }
    }
}

/// Everything the naga path learned about a shader.
pub struct Validation {
    pub verdict: Verdict,
    pub diagnostics: Vec<Diagnostic>,
    pub bridged: Bridged,
    /// The expanded text's tokens, shared by every later pass (reflection).
    pub tokens: Vec<token::Token>,
    /// The validated module, when naga accepted it.
    pub module: Option<naga::Module>,
    /// Why the verdict is `unchecked` (empty otherwise).
    pub unchecked: Vec<Unchecked>,
    /// Uniform blocks whose layout naga's std140 rules cannot give as GL
    /// does: naga checked the rest of the shader with them as plain
    /// variables (the verdict may be `ok`; `module` is `None`), and their
    /// layout is the driver's to judge. Export refuses such a shader.
    pub layouts_left_to_driver: Vec<Unchecked>,
    /// The global uniforms as the checker read them from the syntax tree
    /// (array lengths, constant initialisers); `None` when the tree could
    /// not be built (the preprocessor or the parser gave up).
    pub declared: Option<Vec<check::DeclaredUniform>>,
}

/// One reason a shader is `unchecked`: what naga cannot judge, and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unchecked {
    /// What naga cannot check, in GLSL words (`` `samplerBuffer` ``, "the
    /// extension `GL_ARB_shading_language_420pack`").
    pub what: String,
    pub location: Option<Location>,
}

impl Validation {
    /// Why the verdict is `unchecked`, one construct per entry.
    pub fn unchecked_reasons(&self) -> Vec<String> {
        self.unchecked
            .iter()
            .map(|u| match &u.location {
                Some(l) => format!("{} (line {})", u.what, l.line),
                None => u.what.clone(),
            })
            .collect()
    }
}

/// What naga cannot check when its std140 rules refuse a uniform block.
const BLOCK_LAYOUT: &str = "this uniform block's layout (naga's std140 rules differ from GL's)";

/// Records that naga cannot check `what`: a warning for the user, and the
/// typed reason for the UI.
fn cannot_check(
    diagnostics: &mut Vec<Diagnostic>,
    why: &mut Vec<Unchecked>,
    what: String,
    location: Option<Location>,
) {
    let mut d = Diagnostic::warning(
        Origin::Naga,
        format!("naga cannot check {what}; this shader is unchecked and the driver decides"),
    );
    if let Some(l) = &location {
        d = d.at(l.clone());
    }
    diagnostics.push(d);
    why.push(Unchecked { what, location });
}

/// Bridges, lints and validates an expanded shader.
///
/// The source is measured against the [`limits`] before anything that
/// recurses reads it. naga and our own parser and checker recurse once per
/// level (our frames are larger in a debug build than naga's in release),
/// so every judge runs only on a stack sized for the deepest source the
/// limits let through, whichever thread calls this: on the calling thread
/// inside [`with_judge_stack`] (what `check`, `render` and the reload
/// worker do), else on a judge thread that each calling thread keeps for
/// later calls (a test, a library user). A panic in any judge becomes an
/// internal error on this shader.
pub fn validate(expanded: &Expanded, stage: Stage) -> Validation {
    if ON_JUDGE_STACK.get() {
        judged_here(expanded, stage)
    } else {
        judged_beside(expanded, stage)
            .unwrap_or_else(|| internal_error(expanded, stage, "no thread to judge it on"))
    }
}

fn judged_here(expanded: &Expanded, stage: Stage) -> Validation {
    panic::catch_unwind(AssertUnwindSafe(|| judge(expanded, stage)))
        .unwrap_or_else(|_| internal_error(expanded, stage, "a judge panicked on this shader"))
}

/// Reads a shader file from disk (its includes beside it or under
/// `include_roots`), expands it and judges it: what `export`, the
/// portability rows and the probe each need from a file.
pub fn validate_file(
    path: &std::path::Path,
    stage: Stage,
    include_roots: &[std::path::PathBuf],
) -> Result<(Expanded, Validation), super::source::IncludeError> {
    let mut loader = super::source::Rooted {
        loader: &mut super::source::FsLoader,
        roots: include_roots,
    };
    let expanded = super::source::expand(path, &mut loader)?;
    let validation = validate(&expanded, stage);
    Ok((expanded, validation))
}

/// The size of expanded source from which, on a judge stack, the lint and
/// the checker run on a second thread beside naga (measured: the thread
/// pays off on the 5 and 9 KiB shipped shaders, not on the 1–2 KiB ones).
const PARALLEL_FROM_BYTES: usize = 4096;

thread_local! {
    /// Whether this thread's stack holds naga within the limits.
    static ON_JUDGE_STACK: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `work` on a thread with a [`limits::JUDGE_STACK_BYTES`] stack, where
/// [`validate`] runs naga in place: the fast path for a thread that judges
/// many shaders (`check`, `render`, the reload worker). `Err` when no such
/// thread can be started.
pub fn with_judge_stack<R: Send>(work: impl FnOnce() -> R + Send) -> std::io::Result<R> {
    std::thread::scope(|scope| {
        let handle = std::thread::Builder::new()
            .name("shadelab-judge".into())
            .stack_size(limits::JUDGE_STACK_BYTES)
            .spawn_scoped(scope, || {
                ON_JUDGE_STACK.set(true);
                work()
            })?;
        Ok(handle.join().unwrap_or_else(|p| panic::resume_unwind(p)))
    })
}

/// Spawns a long-lived thread with a [`limits::JUDGE_STACK_BYTES`] stack on
/// which [`validate`] runs naga in place (the reload worker).
pub fn spawn_judge_thread<T: Send + 'static>(
    name: &str,
    work: impl FnOnce() -> T + Send + 'static,
) -> std::io::Result<std::thread::JoinHandle<T>> {
    std::thread::Builder::new()
        .name(name.into())
        .stack_size(limits::JUDGE_STACK_BYTES)
        .spawn(move || {
            ON_JUDGE_STACK.set(true);
            work()
        })
}

/// A shader sent to a judge thread, and where its verdict goes.
struct JudgeJob {
    expanded: Expanded,
    stage: Stage,
    reply: mpsc::Sender<Validation>,
}

thread_local! {
    /// This thread's judge thread (see [`validate`]).
    static JUDGE: RefCell<Option<mpsc::Sender<JudgeJob>>> = const { RefCell::new(None) };
}

/// A long-lived worker on a [`limits::JUDGE_STACK_BYTES`] stack; it ends
/// when its sender is dropped (with the thread that owns it).
fn start_thread<J: Send + 'static>(
    name: &str,
    work: fn(mpsc::Receiver<J>),
) -> std::io::Result<mpsc::Sender<J>> {
    let (jobs, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name(name.into())
        .stack_size(limits::JUDGE_STACK_BYTES)
        .spawn(move || work(rx))?;
    Ok(jobs)
}

fn judge_loop(jobs: mpsc::Receiver<JudgeJob>) {
    ON_JUDGE_STACK.set(true);
    for job in jobs {
        let _ = job.reply.send(judged_here(&job.expanded, job.stage));
    }
}

/// The verdict from this thread's judge thread, started on first use;
/// `None` when there is none to be had. A thread that died is dropped, and
/// a new one serves the next call.
fn judged_beside(expanded: &Expanded, stage: Stage) -> Option<Validation> {
    let (reply, answer) = mpsc::channel();
    let job = JudgeJob {
        expanded: expanded.clone(),
        stage,
        reply,
    };
    JUDGE.with(|judge| {
        let mut judge = judge.borrow_mut();
        if judge.is_none() {
            *judge = start_thread("shadelab-judge", judge_loop).ok();
        }
        let sent = judge.as_ref()?.send(job).ok();
        if sent.is_none() {
            judge.take();
        }
        sent
    })?;
    let verdict = answer.recv().ok();
    if verdict.is_none() {
        JUDGE.with(|judge| judge.borrow_mut().take());
    }
    verdict
}

/// A source past the limits: one error, and nothing else reads it (naga
/// would overflow its stack, and our passes need not be ready for it).
fn past_the_limits(
    expanded: &Expanded,
    stage: Stage,
    tokens: Vec<token::Token>,
    b: limits::Breach,
) -> Validation {
    let d = Diagnostic::error(Origin::Check, b.message()).at(locate(expanded, b.line, b.column));
    Validation {
        verdict: Verdict::Error,
        diagnostics: vec![d],
        bridged: bridge::bridge_tokens(&expanded.text, &[], stage, &syntax::Parsed::empty()),
        tokens,
        module: None,
        unchecked: Vec::new(),
        layouts_left_to_driver: Vec::new(),
        declared: None,
    }
}

/// A shader no judge could finish: an error, so that nothing runs unjudged.
fn internal_error(expanded: &Expanded, stage: Stage, why: &str) -> Validation {
    let tokens = token::tokenize(&expanded.text);
    let bridged = bridge::bridge_tokens(&expanded.text, &[], stage, &syntax::Parsed::empty());
    let d = Diagnostic::error(
        Origin::Internal,
        format!("internal error: {why}; please report it"),
    )
    .at(locate(expanded, 1, 1));
    Validation {
        verdict: Verdict::Error,
        diagnostics: vec![d],
        bridged,
        tokens,
        module: None,
        unchecked: Vec::new(),
        layouts_left_to_driver: Vec::new(),
        declared: None,
    }
}

fn judge(expanded: &Expanded, stage: Stage) -> Validation {
    let tokens = token::tokenize(&expanded.text);
    // The user's own tokens (directives included: naga's preprocessor
    // recurses on `#if` expressions) first, before the bridge reads them.
    let raw = limits::measure(
        tokens
            .iter()
            .filter(|t| !t.is_trivia())
            .map(|t| (t.text(&expanded.text), t.line, t.column)),
    );
    if let Some(b) = raw.filter(limits::Breach::is_error) {
        return past_the_limits(expanded, stage, tokens, b);
    }
    // One preprocessing, read by the limits (what macros expand to), and
    // one syntax tree of it, read by the bridge and the checker.
    let predefined = bridge::predefined_macros(bridge::find_version(&expanded.text, &tokens));
    let pp = preprocess::preprocess(&expanded.text, &tokens, &predefined);
    let breach = match &pp {
        Ok(pp) => limits::measure(pp.iter().map(|t| (t.text.as_ref(), t.line, t.column))),
        Err(GiveUp::Budget { line, column }) => Some(limits::Breach {
            what: limits::Exceeded::ExpandedTokens,
            line: *line,
            column: *column,
        }),
        // The preprocessor gave up on something it does not follow: the
        // user's own tokens stand.
        Err(_) => raw,
    };
    if let Some(b) = breach.filter(limits::Breach::is_error) {
        return past_the_limits(expanded, stage, tokens, b);
    }
    let too_long_for_naga = breach;
    // Where the preprocessor gave up, the bridge reads the tokens as
    // written (both sides of an `#if`) and the checker stays silent.
    let expanded_ok = pp.is_ok();
    let pp = pp.unwrap_or_else(|_| preprocess::verbatim(&expanded.text, &tokens));
    let parsed = syntax::parse_recovering(&pp);
    let bridged = bridge::bridge_tokens(&expanded.text, &tokens, stage, &parsed);
    let can_parse =
        bridged.version.is_some() && stage != Stage::Geometry && too_long_for_naga.is_none();
    // naga's parse and validation (over half of a check) and our own judges
    // need only the bridged text and the tokens: they run side by side, so
    // a save is judged in the time of the longer one.
    let ours = || {
        (
            lint::lint(
                expanded,
                &tokens,
                expanded_ok.then_some(&parsed),
                &bridged,
                stage,
            ),
            check::diagnostics(expanded, expanded_ok.then_some(&parsed), &bridged, stage),
        )
    };
    // naga here, where its front end and the allocator are warm; ours
    // beside it on a scoped thread of the same stack, from a few KiB
    // (below, starting the thread costs more than it saves).
    let ((mut diagnostics, typed), naga_outcome) = std::thread::scope(|scope| {
        let worker = (expanded.text.len() >= PARALLEL_FROM_BYTES)
            .then(|| {
                std::thread::Builder::new()
                    .name("shadelab-check".into())
                    .stack_size(limits::CHECK_STACK_BYTES)
                    .spawn_scoped(scope, ours)
                    .ok()
            })
            .flatten();
        let naga_outcome = can_parse.then(|| run_naga(&bridged, stage));
        let mine = match worker {
            Some(handle) => handle.join().unwrap_or_else(|p| panic::resume_unwind(p)),
            None => ours(),
        };
        (mine, naga_outcome)
    });
    let mut why = Vec::new();
    let mut layouts_left_to_driver = Vec::new();
    if let Some(b) = too_long_for_naga {
        cannot_check(
            &mut diagnostics,
            &mut why,
            format!(
                "a function of more than {} tokens in reasonable time",
                limits::MAX_NAGA_FUNCTION_TOKENS
            ),
            Some(locate(expanded, b.line, b.column)),
        );
    }
    // The checker knows where a type goes wrong; naga's validator reports
    // the same mistake later (at a use, or at the function). Its parse
    // errors stay: they are positioned at the token.
    let checker_failed = !typed.errors.is_empty();
    diagnostics.extend(typed.errors);
    // naga's errors come after ours, in naga's order: its parse errors
    // often land a token late, and its validation spans are often a
    // function or an unrelated declaration.
    let mut naga_parse = Vec::new();
    let mut late = Vec::new();
    // An extension none of our judges models brings built-ins, qualifiers
    // and types they would reject: the driver decides, and our complaints
    // become notes.
    let extensions = unmodelled_extensions(&expanded.text, &tokens);
    for (name, line, column) in &extensions {
        cannot_check(
            &mut diagnostics,
            &mut why,
            format!("the extension `{name}`"),
            Some(locate(expanded, *line, *column)),
        );
    }
    if !extensions.is_empty() {
        for d in diagnostics.iter_mut().filter(|d| d.is_error()) {
            d.severity = Severity::Note;
            d.message = format!("(not blocking: shader is unchecked) {}", d.message);
        }
    }
    let lint_failed = diagnostics.iter().any(Diagnostic::is_error);

    for s in &bridged.stand_ins {
        diagnostics.push(
            Diagnostic::new(
                Severity::Note,
                Origin::Naga,
                format!(
                    "naga checks {} with element 0 standing in: the types of the use, not which element it reads (the driver judges that; `export` refuses this shader)",
                    s.construct
                ),
            )
            .at(locate(expanded, s.line, s.column)),
        );
    }
    for u in &bridged.unsupported {
        cannot_check(
            &mut diagnostics,
            &mut why,
            u.construct.clone(),
            Some(locate(expanded, u.line, u.column)),
        );
    }
    // Valid constructs the checker typed but naga's front end cannot read:
    // said again in words naga reads, and judged by naga once more; where
    // that cannot be done, the driver decides.
    let rebridged = rewritten(expanded, &tokens, &parsed, stage, &typed.beyond_naga);
    let (bridged, naga_outcome, beyond_naga) = match rebridged {
        Some(rebridged) => {
            let outcome = can_parse.then(|| run_naga(&rebridged, stage));
            (rebridged, outcome, false)
        }
        None => (bridged, naga_outcome, !typed.beyond_naga.is_empty()),
    };
    if beyond_naga {
        for r in &typed.beyond_naga {
            if !why.iter().any(|u| u.what == r.what) {
                let location = Some(r.location.clone());
                cannot_check(&mut diagnostics, &mut why, r.what.into(), location);
            }
        }
    }
    let mut unchecked = !bridged.unsupported.is_empty()
        || !extensions.is_empty()
        || too_long_for_naga.is_some()
        || beyond_naga;

    let mut module = None;
    if let Some(outcome) = naga_outcome {
        match outcome {
            Ok(m) => {
                // naga read past it (a construct the bridge blanked or
                // rewrote): the semicolon is missing all the same, unless
                // an extension we do not model brings syntax of its own.
                if let (Some(semicolon), true) = (&typed.missing_semicolon, extensions.is_empty()) {
                    diagnostics.push(semicolon.clone());
                }
                module = Some(m);
            }
            Err(failure) => {
                let in_validation = failure.in_validation;
                let rest_checked = failure.rest_checked;
                let errors = if checker_failed && in_validation {
                    Vec::new()
                } else {
                    failure.errors
                };
                // Two parsers that both stop, ours wanting a `;` at a line's
                // end: the semicolon is missing there, even in a shader
                // whose other complaints are demoted (unchecked).
                let mut ours = None;
                if let Some(semicolon) = &typed.missing_semicolon
                    && !in_validation
                    && !errors.is_empty()
                {
                    ours = semicolon.location.clone();
                    diagnostics.push(semicolon.clone());
                }
                // After the checker's missing `;`, naga's other parse errors
                // are its reading of the same mistake.
                let after_semicolon = ours.is_some();
                for NagaError {
                    span,
                    message,
                    class,
                } in errors
                {
                    let location = span.map(|(start, _)| {
                        let (line, column) = position(&bridged, start);
                        locate(expanded, line, column)
                    });
                    if class == Class::BlockLayout && rest_checked {
                        let mut d = Diagnostic::new(
                            Severity::Note,
                            Origin::Naga,
                            format!(
                                "naga cannot check {BLOCK_LAYOUT}: the driver judges the layout; naga checked the rest of the shader with the block as plain variables"
                            ),
                        );
                        if let Some(l) = &location {
                            d = d.at(l.clone());
                        }
                        diagnostics.push(d);
                        layouts_left_to_driver.push(Unchecked {
                            what: BLOCK_LAYOUT.into(),
                            location,
                        });
                        continue;
                    }
                    if matches!(
                        class,
                        Class::AggregateComparison | Class::BlockLayout | Class::Panic
                    ) {
                        // Valid GLSL that naga cannot type, or a crash of
                        // naga's own: the driver decides.
                        let what = match class {
                            Class::BlockLayout => BLOCK_LAYOUT,
                            Class::Panic => "this shader: naga panicked on it",
                            _ => "`==`/`!=` on a struct or an array",
                        };
                        unchecked = true;
                        cannot_check(&mut diagnostics, &mut why, what.into(), location);
                        continue;
                    }
                    let mut d = Diagnostic::error(Origin::Naga, bridged.user_message(&message));
                    let mut is_semicolon = false;
                    match span {
                        Some((start, end)) => {
                            // A missing `;` belongs after the previous token,
                            // not at the next one (often a line later).
                            // Only when the next token is on a later line: a `;`
                            // missing at a line's end. On the same line the
                            // found token is the mistake itself (`float a = 1.0;`
                            // in a struct), and naga's place is right.
                            let head = &bridged.text[..start.min(bridged.text.len())];
                            let gap_has_newline = head[head.trim_end().len()..].contains('\n');
                            let missing_semicolon =
                                class == Class::MissingSemicolon && gap_has_newline;
                            is_semicolon = missing_semicolon;
                            let (start, end) = if missing_semicolon {
                                let next = bridged
                                    .text
                                    .get(start..end.min(bridged.text.len()))
                                    .unwrap_or("")
                                    .to_string();
                                let before = end_of_previous_code(&bridged.text, start);
                                d.message = if next.trim().is_empty() {
                                    "missing semicolon (`;`)".to_string()
                                } else {
                                    bridged.user_message(&format!(
                                        "missing semicolon (`;`) before `{}`",
                                        next.trim()
                                    ))
                                };
                                (before, before)
                            } else {
                                (start, end)
                            };
                            let (line, column) = position(&bridged, start);
                            d = d
                                .at(locate(expanded, line, column))
                                .with_length(end.saturating_sub(start) as u32);
                        }
                        None => {
                            // Entry-point errors carry no span: point at `main`.
                            if let Some(offset) = main_offset(&bridged.text) {
                                let (line, column) = position(&bridged, offset);
                                d = d.at(locate(expanded, line, column));
                            }
                        }
                    }
                    if class == Class::UndefinedConstant {
                        // GLSL leaves the value undefined; the shader is not
                        // ill-formed. naga gave no module, so the rest of the
                        // shader is unchecked.
                        d.severity = Severity::Warning;
                        d.message = format!(
                            "{}: the value is undefined in GLSL; naga stops here, so the shader is unchecked",
                            d.message
                        );
                        unchecked = true;
                        why.push(Unchecked {
                            what: "a constant whose value is undefined (naga stops there)".into(),
                            location: d.location.clone(),
                        });
                    } else if unchecked
                        && !(extensions.is_empty()
                            && !in_validation
                            && d.location.is_some()
                            && d.location == typed.wanted_token_at)
                    {
                        // naga's complaint may be about the very construct it
                        // cannot model; not where both parsers stop wanting
                        // a token (a syntax error is one in any shader).
                        d.severity = Severity::Note;
                        d.message = format!("(not blocking: shader is unchecked) {}", d.message);
                    }
                    let same_line = |a: &Option<Location>, b: &Option<Location>| matches!((a, b), (Some(a), Some(b)) if a.file == b.file && a.line == b.line);
                    if is_semicolon && same_line(&ours, &d.location) {
                        // The checker said it already, at the same place.
                        continue;
                    }
                    // The same mistake, seen by the checker or the lint at
                    // the same token and reported first: once is enough.
                    let said = d.is_error()
                        && d.location.is_some()
                        && diagnostics
                            .iter()
                            .any(|o| o.is_error() && o.location == d.location);
                    if said {
                        continue;
                    }
                    if in_validation && d.is_error() {
                        late.push(d);
                    } else if d.is_error() {
                        if !after_semicolon {
                            naga_parse.push(d);
                        }
                    } else {
                        diagnostics.push(d);
                    }
                }
            }
        }
    }

    sort_errors(expanded, &mut diagnostics);
    diagnostics.extend(naga_parse);
    diagnostics.extend(late);
    for d in &mut diagnostics {
        expanded.note_includes(d);
    }
    let verdict = if lint_failed || diagnostics.iter().any(Diagnostic::is_error) {
        Verdict::Error
    } else if unchecked {
        Verdict::Unchecked
    } else {
        Verdict::Ok
    };
    Validation {
        verdict,
        diagnostics,
        bridged,
        tokens,
        module,
        unchecked: why,
        layouts_left_to_driver,
        declared: typed.uniforms,
    }
}

thread_local! {
    static FRONTEND: std::cell::RefCell<Frontend> = std::cell::RefCell::new(Frontend::default());
}

/// One naga error: its span (byte offsets into the bridged text), its
/// message in GLSL words and its class, both read from naga's typed value.
#[derive(Debug, Clone)]
pub struct NagaError {
    pub span: Option<(usize, usize)>,
    pub message: String,
    pub class: Class,
}

pub type NagaErrors = Vec<NagaError>;

/// Why naga did not give a module.
#[derive(Debug)]
pub struct NagaFailure {
    pub errors: NagaErrors,
    /// The parse succeeded and the validator refused the module.
    pub in_validation: bool,
    /// The refusal was a uniform block's layout, and the module validated
    /// with its uniform blocks made plain (private) variables: the rest of
    /// the shader is checked.
    pub rest_checked: bool,
}

impl From<NagaErrors> for NagaFailure {
    fn from(errors: NagaErrors) -> Self {
        NagaFailure {
            errors,
            in_validation: false,
            rest_checked: false,
        }
    }
}

/// Puts the lint's and the checker's errors in source order (the first
/// error is the one a user reads first), leaving warnings and notes where
/// the judges put them.
fn sort_errors(expanded: &Expanded, diagnostics: &mut [Diagnostic]) {
    let mut order: Vec<Vec<u32>> = vec![Vec::new(); expanded.files.len()];
    for line in 1..=expanded.map.line_count() as u32 {
        if let Some(o) = expanded.map.origin(line) {
            let lines = &mut order[o.file];
            if lines.len() < o.line as usize {
                lines.resize(o.line as usize, line);
            }
        }
    }
    let key = |d: &Diagnostic| {
        d.location.as_ref().map_or((u32::MAX, 0), |l| {
            let file = expanded.files.iter().position(|f| f.path == l.file);
            let line = file
                .and_then(|f| order[f].get(l.line as usize - 1).copied())
                .unwrap_or(u32::MAX - 1);
            (line, l.column)
        })
    };
    let slots: Vec<usize> = (0..diagnostics.len())
        .filter(|&i| diagnostics[i].is_error())
        .collect();
    let mut errors: Vec<Diagnostic> = slots.iter().map(|&i| diagnostics[i].clone()).collect();
    errors.sort_by_key(key);
    for (slot, d) in slots.into_iter().zip(errors) {
        diagnostics[slot] = d;
    }
}

/// naga's parse and validation of bridged text, with no lint and no mapping
/// back (the benchmark's apples-to-apples line against other judges).
pub fn run_naga(bridged: &Bridged, stage: Stage) -> Result<naga::Module, NagaFailure> {
    let naga_stage = match stage {
        Stage::Vertex => naga::ShaderStage::Vertex,
        Stage::Fragment => naga::ShaderStage::Fragment,
        Stage::Geometry => unreachable!("geometry shaders never reach naga"),
    };
    let mut options = Options::from(naga_stage);
    for (k, v) in &bridged.defines {
        options.defines.insert(k.clone(), v.clone());
    }
    let text = bridged.text.as_str();
    let outcome = quietly(|| {
        panic::catch_unwind(AssertUnwindSafe(|| {
            // One front end per thread: `parse` resets it, and reusing it keeps
            // its allocations warm across saves.
            let parsed = FRONTEND.with(|f| f.borrow_mut().parse(&options, text));
            let module = match parsed {
                Ok(m) => m,
                Err(e) => {
                    return Err(NagaFailure::from(
                        e.errors
                            .iter()
                            .map(|err| {
                                let span = err.meta.to_range().map(|r| (r.start, r.end));
                                let found = span.and_then(|(a, b)| text.get(a..b)).unwrap_or("");
                                let (class, message) = naga_message::parse_error(&err.kind, found);
                                NagaError {
                                    span,
                                    message,
                                    class,
                                }
                            })
                            .collect::<NagaErrors>(),
                    ));
                }
            };
            let mut validator = Validator::new(ValidationFlags::all(), Capabilities::all());
            match validator.validate(&module) {
                Ok(_) => Ok(module),
                Err(e) => {
                    // naga attaches the enclosing item's span first and the
                    // failing expression's last (`WithSpan::and_then` puts the
                    // outer error's spans before the inner's): the last one is
                    // the expression, whatever its length.
                    let span = e
                        .spans()
                        .filter_map(|(s, _)| s.to_range())
                        .last()
                        .map(|r| (r.start, r.end));
                    let class = naga_message::validation_class(e.as_inner());
                    // naga's std140 is not GL's: judge the rest of the
                    // shader with the blocks as plain variables.
                    let rest_checked = class == Class::BlockLayout && {
                        let mut plain = module.clone();
                        for (_, g) in plain.global_variables.iter_mut() {
                            if g.space == naga::AddressSpace::Uniform {
                                g.space = naga::AddressSpace::Private;
                                g.binding = None;
                            }
                        }
                        validator.validate(&plain).is_ok()
                    };
                    Err(NagaFailure {
                        errors: vec![NagaError {
                            span,
                            message: naga_message::describe(e.as_inner(), &module),
                            class,
                        }],
                        in_validation: true,
                        rest_checked,
                    })
                }
            }
        }))
    });
    match outcome {
        Ok(result) => result,
        Err(payload) => {
            // A panic may have left the front end half-way; start afresh.
            FRONTEND.with(|f| *f.borrow_mut() = Frontend::default());
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(NagaFailure::from(vec![NagaError {
                span: None,
                message: format!("internal error: naga panicked ({what}); the driver decides"),
                class: Class::Panic,
            }]))
        }
    }
}

thread_local! {
    /// Set while naga runs under `catch_unwind`: its panics become
    /// diagnostics, so the panic hook keeps quiet about them.
    static QUIET_PANICS: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with the panic hook silent on this thread (installed once,
/// around whatever hook was there; other threads' panics still print).
fn quietly<R>(f: impl FnOnce() -> R) -> R {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !QUIET_PANICS.get() {
                previous(info);
            }
        }));
    });
    let was = QUIET_PANICS.replace(true);
    let r = f();
    QUIET_PANICS.set(was);
    r
}

/// The shader bridged again with the checker's typed rewrites, when it
/// needs some and all of them can be made.
fn rewritten(
    expanded: &Expanded,
    tokens: &[token::Token],
    parsed: &syntax::Parsed,
    stage: Stage,
    rewrites: &[check::NagaRewrite],
) -> Option<Bridged> {
    if rewrites.is_empty() {
        return None;
    }
    let mut extra = Vec::new();
    for r in rewrites {
        extra.extend(r.edits.clone()?);
    }
    bridge::bridge_tokens_with(&expanded.text, tokens, stage, parsed, extra)
}

/// Extensions whose features the bridge, the lint and the checker model:
/// locations, uniform blocks, `gl_FragCoord` layouts, instancing, and
/// 420pack's relaxations (see [`check::Dialect`]).
const MODELLED_EXTENSIONS: &[&str] = &[
    check::PACK420,
    "GL_ARB_explicit_attrib_location",
    "GL_ARB_separate_shader_objects",
    "GL_ARB_explicit_uniform_location",
    "GL_ARB_fragment_coord_conventions",
    "GL_ARB_uniform_buffer_object",
    "GL_ARB_draw_instanced",
];

/// The extensions a shader enables (`#extension NAME : enable|require|warn`)
/// that [`MODELLED_EXTENSIONS`] does not list, with their expanded line and column.
fn unmodelled_extensions(text: &str, tokens: &[token::Token]) -> Vec<(String, u32, u32)> {
    let mut out = Vec::new();
    let code: Vec<&token::Token> = tokens.iter().filter(|t| !t.is_trivia()).collect();
    for (k, t) in code.iter().enumerate() {
        if !(t.directive && t.text(text) == "extension") {
            continue;
        }
        let (Some(name), Some(colon), Some(behavior)) =
            (code.get(k + 1), code.get(k + 2), code.get(k + 3))
        else {
            continue;
        };
        let (name_text, behavior) = (name.text(text), behavior.text(text));
        if colon.text(text) != ":"
            || behavior == "disable"
            || name_text == "all"
            || MODELLED_EXTENSIONS.contains(&name_text)
        {
            continue;
        }
        out.push((name_text.to_string(), name.line, name.column));
    }
    out
}

/// The end of the last code token before `offset`: after white space and
/// comments, where a missing `;` belongs.
fn end_of_previous_code(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    token::tokenize(&text[..offset])
        .iter()
        .rev()
        .find(|t| !t.is_trivia())
        .map_or(0, |t| t.end)
}

/// The byte offset of `main` in `void main(`, if there is one.
fn main_offset(text: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = text[from..].find("main") {
        let at = from + i;
        let before = text[..at].trim_end();
        let after = text[at + 4..].trim_start();
        if after.starts_with('(') && before.ends_with(|c: char| c.is_ascii_alphanumeric()) {
            return Some(at);
        }
        from = at + 4;
    }
    None
}

/// 1-based (line, column) in the bridged text for a byte offset, with the
/// column mapped back to the expanded text.
fn position(bridged: &Bridged, offset: usize) -> (u32, u32) {
    let offset = offset.min(bridged.text.len());
    let before = &bridged.text[..offset];
    let line = before.matches('\n').count() as u32 + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = (offset - line_start) as u32 + 1;
    (line, bridged.columns.to_input(line, column))
}

fn locate(expanded: &Expanded, line: u32, column: u32) -> Location {
    expanded.locate(line, column).unwrap_or_else(|| Location {
        file: expanded.files[0].path.clone(),
        line,
        column,
    })
}

/// Where a naga-free judge (lint) found something, in user terms.
pub fn user_location(expanded: &Expanded, line: u32, column: u32) -> Location {
    locate(expanded, line, column)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::source::{MemoryLoader, expand_text};
    use std::path::Path;

    #[test]
    fn a_mistake_two_judges_see_alike_is_reported_once() {
        let src =
            "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(undefinedThing);\n}\n";
        let e = expand_text(
            Path::new("t.frag"),
            src.into(),
            &mut MemoryLoader::default(),
        )
        .unwrap();
        let v = validate(&e, Stage::Fragment);
        let errors: Vec<_> = v.diagnostics.iter().filter(|d| d.is_error()).collect();
        assert_eq!(errors.len(), 1, "{errors:#?}");
        assert_eq!(errors[0].line(), Some(4));
        assert!(errors[0].message.contains("undefinedThing"));
    }
}
