//! The interpreter of naga IR functions.
//!
//! A fragment runs as a 2×2 quad of invocations in lockstep, as a GPU runs
//! it: every value is kept per lane, every statement runs under a mask of
//! the lanes that reach it, and an `Emit` evaluates each expression for all
//! active lanes before the next expression. A derivative (or an implicit
//! level of detail) is then the difference of values the other lanes
//! computed at the same point of the same pass, which is what a GPU's quad
//! gives. We chose this over running the lanes one after another and
//! replaying recorded values, because lockstep needs one pass whatever
//! the nesting of derivatives, and a lane that does not reach a derivative
//! (non-uniform control flow) is known there and then. A vertex runs as one
//! lane.
//!
//! Values are evaluated when their `Emit` runs and kept per frame; the
//! expressions naga never emits (constants, variables' pointers, function
//! arguments) are evaluated on first use.

use std::collections::HashMap;
use std::rc::Rc;

use naga::{
    AddressSpace, Block, DerivativeAxis, DerivativeControl, Expression, Function, Handle,
    ImageQuery, Literal, Module, SampleLevel, ShaderStage, Span, Statement, SwitchValue, TypeInner,
};

use super::math::{self, Fault, Notes};
use super::texture::{self, LodFormula, Texture};
use super::trace::{EntryKind, Flag, FlagKind, SpanMap, Trace, TraceEntry};
use super::value::{Pointer, Root, Scalar, Value, Vector};

/// Lanes of a quad.
pub const LANES: usize = 4;

/// A set of lanes, bit `i` for lane `i`.
pub type Mask = u8;

/// How derivatives are taken within the quad. GL lets the implementation
/// choose, for `dFdx`/`dFdy` without a suffix and for implicit levels of
/// detail separately. Mesa's llvmpipe (measured in tests/probe_gpu.rs)
/// takes fine ones for `dFdx` and coarse ones for levels of detail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivatives {
    /// One difference per quad: lane 1 − lane 0 across, lane 2 − lane 0 up.
    Coarse,
    /// Per row and column of the quad.
    Fine,
}

/// Why a run stopped before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopKind {
    /// Something the probe does not model.
    NotModelled,
    /// GLSL leaves the result undefined and no GPU's answer can be predicted.
    Undefined,
    /// The loop budget or the call depth ran out.
    Limit,
    /// The inputs do not give what the shader reads (a texture not given).
    Input,
}

impl StopKind {
    pub fn as_str(self) -> &'static str {
        match self {
            StopKind::NotModelled => "not modelled",
            StopKind::Undefined => "undefined",
            StopKind::Limit => "limit",
            StopKind::Input => "input",
        }
    }
}

/// A run that stopped: what, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    pub kind: StopKind,
    pub what: String,
    pub span: Span,
    pub location: Option<crate::diag::Location>,
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.kind.as_str(), self.what)?;
        if let Some(l) = &self.location {
            write!(f, " (at {l})")?;
        }
        Ok(())
    }
}

/// Calls nested deeper than this stop the run (naga forbids recursion;
/// this guards the interpreter's own stack all the same).
const MAX_CALL_DEPTH: usize = 64;
/// Blocks nested deeper than this (across calls) stop the run: the
/// interpreter recurses once per block (about 2.5 KiB of stack a block in
/// a debug build, so 512 fit a 2 MiB thread). One function's GLSL nesting
/// is held to 200 levels before naga sees it (`glsl::limits`), two naga
/// blocks a level (an `if` and its braces).
const MAX_NESTING: u32 = 512;
/// Non-emitted expressions nested deeper than this stop the run.
const MAX_CONSTANT_DEPTH: u32 = 64;

/// What a run needs besides the module.
pub(crate) struct Setup<'a> {
    pub module: &'a Module,
    pub info: &'a naga::valid::ModuleInfo,
    pub stage: ShaderStage,
    pub textures: HashMap<Handle<naga::GlobalVariable>, &'a Texture>,
    pub derivatives: Derivatives,
    /// The derivatives an implicit level of detail takes, and its formula.
    pub lod_derivatives: Derivatives,
    pub lod: LodFormula,
    pub probed_lane: usize,
    /// The entry point's index in the module.
    pub entry_index: usize,
    pub spans: Option<&'a SpanMap>,
    pub loop_budget: u64,
}

struct Frame<'a> {
    function: &'a Function,
    handle: Option<Handle<Function>>,
    args: Vec<[Option<Value>; LANES]>,
    locals: Vec<[Value; LANES]>,
    values: Vec<[Option<Value>; LANES]>,
    emitted: Rc<Vec<bool>>,
    result: [Option<Value>; LANES],
}

/// Where an expression lives.
#[derive(Clone, Copy)]
enum Arena {
    /// The module's constant expressions.
    Global,
    /// The running function's.
    Local,
}

pub(crate) struct Machine<'a> {
    s: Setup<'a>,
    globals: Vec<[Value; LANES]>,
    global_values: Vec<Option<Value>>,
    frames: Vec<Frame<'a>>,
    emitted: HashMap<Option<Handle<Function>>, Rc<Vec<bool>>>,
    killed: Mask,
    /// Lanes other than the probed one that stopped (a derivative they
    /// could not take, a division by zero): they leave the quad, and only
    /// a derivative that needs them stops the run.
    lost: Mask,
    break_mask: Mask,
    continue_mask: Mask,
    iterations: Vec<u32>,
    iterations_left: u64,
    statement_span: Span,
    constant_depth: u32,
    nesting: u32,
    pub trace: Trace,
    pub flags: Vec<Flag>,
}

type Run<T> = Result<T, Stop>;

/// What the entry point left: its result per lane and the lanes discarded.
pub(crate) struct Finished {
    pub result: [Option<Value>; LANES],
    pub killed: Mask,
}

impl<'a> Machine<'a> {
    /// A machine whose globals hold `initial` (per global: uniforms,
    /// private values set by the caller) and zero or their initialiser
    /// otherwise.
    pub fn new(
        s: Setup<'a>,
        initial: &HashMap<Handle<naga::GlobalVariable>, Value>,
    ) -> Run<Machine<'a>> {
        let budget = s.loop_budget;
        let mut m = Machine {
            global_values: vec![None; s.module.global_expressions.len()],
            s,
            globals: Vec::new(),
            frames: Vec::new(),
            emitted: HashMap::new(),
            killed: 0,
            lost: 0,
            break_mask: 0,
            continue_mask: 0,
            iterations: Vec::new(),
            iterations_left: budget,
            statement_span: Span::UNDEFINED,
            constant_depth: 0,
            nesting: 0,
            trace: Trace::default(),
            flags: Vec::new(),
        };
        let module = m.s.module;
        for (h, g) in module.global_variables.iter() {
            let value = match (initial.get(&h), g.space, g.init) {
                (Some(v), _, _) => v.clone(),
                (None, AddressSpace::Handle, _) => Value::Resource(h),
                (None, _, Some(init)) => m.value(Arena::Global, 0, init)?,
                (None, _, None) => match Value::zero(module, g.ty) {
                    Some(z) => z,
                    // A global the probe cannot hold (a runtime-sized
                    // buffer): reading it stops the run.
                    None => Value::Composite(Vec::new()),
                },
            };
            m.globals.push(std::array::from_fn(|_| value.clone()));
        }
        Ok(m)
    }

    fn stop(&self, kind: StopKind, what: impl Into<String>, span: Span) -> Stop {
        let span = if span.is_defined() {
            span
        } else {
            self.statement_span
        };
        Stop {
            kind,
            what: what.into(),
            span,
            location: self.s.spans.and_then(|m| m.locate(span)),
        }
    }

    fn fault(&self, f: Fault, span: Span) -> Stop {
        match f {
            Fault::NotModelled(w) => self.stop(StopKind::NotModelled, w, span),
            Fault::Undefined(w) => self.stop(StopKind::Undefined, w, span),
            Fault::Limit(w) => self.stop(StopKind::Limit, w, span),
        }
    }

    fn frame(&self) -> &Frame<'a> {
        self.frames.last().expect("a frame while running")
    }

    fn frame_mut(&mut self) -> &mut Frame<'a> {
        self.frames.last_mut().expect("a frame while running")
    }

    fn probed(&self, mask: Mask) -> bool {
        mask & (1 << self.s.probed_lane) != 0
    }

    /// Which expressions of a function some `Emit` evaluates.
    fn emitted_of(&mut self, handle: Option<Handle<Function>>, f: &Function) -> Rc<Vec<bool>> {
        if let Some(e) = self.emitted.get(&handle) {
            return e.clone();
        }
        fn walk(block: &Block, out: &mut Vec<bool>) {
            for s in block.iter() {
                match s {
                    Statement::Emit(range) => {
                        for h in range.clone() {
                            if let Some(slot) = out.get_mut(h.index()) {
                                *slot = true;
                            }
                        }
                    }
                    Statement::Block(b) => walk(b, out),
                    Statement::If { accept, reject, .. } => {
                        walk(accept, out);
                        walk(reject, out);
                    }
                    Statement::Switch { cases, .. } => {
                        cases.iter().for_each(|c| walk(&c.body, out))
                    }
                    Statement::Loop {
                        body, continuing, ..
                    } => {
                        walk(body, out);
                        walk(continuing, out);
                    }
                    _ => {}
                }
            }
        }
        let mut out = vec![false; f.expressions.len()];
        walk(&f.body, &mut out);
        let out = Rc::new(out);
        self.emitted.insert(handle, out.clone());
        out
    }

    /// Runs an entry point under `mask` with per-lane arguments.
    pub fn run_entry(
        &mut self,
        index: usize,
        args: Vec<[Option<Value>; LANES]>,
        mask: Mask,
    ) -> Run<Finished> {
        let module = self.s.module;
        let ep = module
            .entry_points
            .get(index)
            .ok_or_else(|| self.stop(StopKind::Input, "no such entry point", Span::UNDEFINED))?;
        self.call(&ep.function, None, args, mask)?;
        let frame = self.frames.pop().expect("the entry point's frame");
        Ok(Finished {
            result: frame.result,
            killed: self.killed,
        })
    }

    /// Pushes a frame for `f` and runs its body; the frame stays pushed
    /// for the caller to take the result from.
    fn call(
        &mut self,
        f: &'a Function,
        handle: Option<Handle<Function>>,
        args: Vec<[Option<Value>; LANES]>,
        mask: Mask,
    ) -> Run<Mask> {
        if self.frames.len() >= MAX_CALL_DEPTH {
            return Err(self.stop(
                StopKind::Limit,
                format!("calls nested deeper than {MAX_CALL_DEPTH}"),
                Span::UNDEFINED,
            ));
        }
        let emitted = self.emitted_of(handle, f);
        let empty = || -> [Option<Value>; LANES] { Default::default() };
        self.frames.push(Frame {
            function: f,
            handle,
            args,
            locals: Vec::with_capacity(f.local_variables.len()),
            values: (0..f.expressions.len()).map(|_| empty()).collect(),
            emitted,
            result: Default::default(),
        });
        for (local_handle, local) in f.local_variables.iter() {
            let value = match local.init {
                Some(init) => self.value_of(Arena::Local, 0, init, true)?,
                None => Value::zero(self.s.module, local.ty).ok_or_else(|| {
                    self.stop(
                        StopKind::NotModelled,
                        "a local variable of this type",
                        Span::UNDEFINED,
                    )
                })?,
            };
            if let (Some(init), Some(name), true) = (local.init, &local.name, self.probed(mask)) {
                let span = f.local_variables.get_span(local_handle);
                if span.is_defined() {
                    let entry =
                        self.entry(EntryKind::Store, name.clone(), value.clone(), init, span);
                    self.push_entry(entry);
                }
            }
            self.frame_mut()
                .locals
                .push(std::array::from_fn(|_| value.clone()));
        }
        let (saved_break, saved_continue) = (self.break_mask, self.continue_mask);
        let out = self.block(&f.body, mask);
        self.break_mask = saved_break;
        self.continue_mask = saved_continue;
        out?;
        Ok(mask & !(self.killed | self.lost))
    }

    /// Runs a block for the lanes in `mask`; returns the lanes that reach
    /// its end (the others broke, continued, returned or were discarded).
    fn block(&mut self, block: &'a Block, mask: Mask) -> Run<Mask> {
        if self.nesting >= MAX_NESTING {
            return Err(self.stop(
                StopKind::Limit,
                format!("blocks nested deeper than {MAX_NESTING}"),
                Span::UNDEFINED,
            ));
        }
        self.nesting += 1;
        let out = self.statements(block, mask);
        self.nesting -= 1;
        out
    }

    fn statements(&mut self, block: &'a Block, mut mask: Mask) -> Run<Mask> {
        for (statement, span) in block.span_iter() {
            if mask == 0 {
                break;
            }
            if span.is_defined() {
                self.statement_span = *span;
            }
            mask = self.statement(statement, *span, mask)? & !self.lost;
        }
        Ok(mask)
    }

    fn statement(&mut self, statement: &'a Statement, span: Span, mask: Mask) -> Run<Mask> {
        match statement {
            Statement::Emit(range) => self.emit_range(range.clone(), mask),
            Statement::Block(b) => self.block(b, mask),
            Statement::If {
                condition,
                accept,
                reject,
            } => {
                let mut yes = 0;
                for lane in lanes(mask) {
                    if self.bool_of(lane, *condition)? {
                        yes |= 1 << lane;
                    }
                }
                let a = self.block(accept, yes)?;
                let r = self.block(reject, mask & !yes)?;
                Ok(a | r)
            }
            Statement::Switch { selector, cases } => self.switch(*selector, cases, mask),
            Statement::Loop {
                body,
                continuing,
                break_if,
            } => self.run_loop(body, continuing, *break_if, span, mask),
            Statement::Break => {
                self.break_mask |= mask;
                Ok(0)
            }
            Statement::Continue => {
                self.continue_mask |= mask;
                Ok(0)
            }
            Statement::Return { value } => self.return_values(*value, mask),
            Statement::Kill => {
                self.killed |= mask;
                Ok(0)
            }
            Statement::Store { pointer, value } => self.store(*pointer, *value, span, mask),
            Statement::Call {
                function,
                arguments,
                result,
            } => self.call_statement(*function, arguments, *result, span, mask),
            Statement::ControlBarrier(_) | Statement::MemoryBarrier(_) => {
                Err(self.stop(StopKind::NotModelled, "barriers (compute shaders)", span))
            }
            Statement::ImageStore { .. }
            | Statement::ImageAtomic { .. }
            | Statement::Atomic { .. } => {
                Err(self.stop(StopKind::NotModelled, "image stores and atomics", span))
            }
            other => Err(self.stop(
                StopKind::NotModelled,
                format!("the statement {}", statement_name(other)),
                span,
            )),
        }
    }

    // The statements' bodies live apart from `statement`, which recurses
    // once per nested block: its frame stays small (debug builds do not
    // share stack slots between match arms).

    #[inline(never)]
    fn emit_range(&mut self, range: naga::Range<Expression>, mask: Mask) -> Run<Mask> {
        for h in range {
            self.emit(h, mask)?;
        }
        Ok(mask)
    }

    #[inline(never)]
    fn return_values(&mut self, value: Option<Handle<Expression>>, mask: Mask) -> Run<Mask> {
        if let Some(v) = value {
            for lane in lanes(mask) {
                let r = self.value(Arena::Local, lane, v)?;
                self.frame_mut().result[lane] = Some(r);
            }
        }
        Ok(0)
    }

    #[inline(never)]
    fn store(
        &mut self,
        pointer: Handle<Expression>,
        value: Handle<Expression>,
        span: Span,
        mask: Mask,
    ) -> Run<Mask> {
        for lane in lanes(mask) {
            let p = self.value(Arena::Local, lane, pointer)?;
            let v = self.value(Arena::Local, lane, value)?;
            let Value::Pointer(p) = p else {
                return Err(self.stop(
                    StopKind::NotModelled,
                    "a store through a non-pointer",
                    span,
                ));
            };
            let probed = lane == self.s.probed_lane;
            if probed {
                self.record_store(&p, &v, value, span);
            }
            let partial = !p.path.is_empty();
            self.write(lane, &p, v, span)?;
            if probed && partial && span.is_defined() {
                self.record_whole(lane, &p);
            }
        }
        Ok(mask)
    }

    #[inline(never)]
    fn call_statement(
        &mut self,
        function: Handle<Function>,
        arguments: &[Handle<Expression>],
        result: Option<Handle<Expression>>,
        span: Span,
        mask: Mask,
    ) -> Run<Mask> {
        let module = self.s.module;
        let callee = module
            .functions
            .try_get(function)
            .map_err(|_| self.stop(StopKind::NotModelled, "a call to a missing function", span))?;
        let mut args = Vec::with_capacity(arguments.len());
        for a in arguments {
            let mut per_lane: [Option<Value>; LANES] = Default::default();
            for lane in lanes(mask) {
                per_lane[lane] = Some(self.value(Arena::Local, lane, *a)?);
            }
            args.push(per_lane);
        }
        let out = self.call(callee, Some(function), args, mask)?;
        let frame = self.frames.pop().expect("the callee's frame");
        if let Some(r) = result {
            // Lanes that did not make this call forget an earlier one's
            // result (a derivative must not see it).
            for lane in 0..LANES {
                let v = if out & (1 << lane) != 0 {
                    Some(frame.result[lane].clone().ok_or_else(|| {
                        self.stop(
                            StopKind::NotModelled,
                            "a function that ended without returning its value",
                            span,
                        )
                    })?)
                } else {
                    None
                };
                self.frame_mut().values[r.index()][lane] = v;
            }
        }
        Ok(out)
    }

    fn switch(
        &mut self,
        selector: Handle<Expression>,
        cases: &'a [naga::SwitchCase],
        mask: Mask,
    ) -> Run<Mask> {
        let mut selected = [0i64; LANES];
        for lane in lanes(mask) {
            selected[lane] = self
                .value(Arena::Local, lane, selector)?
                .as_scalar()
                .and_then(Scalar::as_index)
                .ok_or_else(|| {
                    self.stop(
                        StopKind::NotModelled,
                        "a switch on a non-integer",
                        Span::UNDEFINED,
                    )
                })?;
        }
        let matches = |value: &SwitchValue| -> Mask {
            lanes(mask)
                .filter(|&lane| match value {
                    SwitchValue::I32(v) => selected[lane] == i64::from(*v),
                    SwitchValue::U32(v) => selected[lane] == i64::from(*v),
                    SwitchValue::Default => false,
                })
                .fold(0, |m, lane| m | 1 << lane)
        };
        let matched = cases.iter().fold(0, |m, c| m | matches(&c.value));
        let saved = std::mem::take(&mut self.break_mask);
        let mut falling = 0;
        let mut done = 0;
        let mut outcome = Ok(());
        for case in cases {
            let entering = falling
                | match case.value {
                    SwitchValue::Default => mask & !matched,
                    ref v => matches(v),
                };
            if entering == 0 && !case.fall_through {
                falling = 0;
                continue;
            }
            match self.block(&case.body, entering) {
                Ok(out) if case.fall_through => falling = out,
                Ok(out) => {
                    done |= out;
                    falling = 0;
                }
                Err(e) => {
                    outcome = Err(e);
                    break;
                }
            }
        }
        let broke = std::mem::replace(&mut self.break_mask, saved);
        outcome?;
        Ok(done | falling | broke)
    }

    fn run_loop(
        &mut self,
        body: &'a Block,
        continuing: &'a Block,
        break_if: Option<Handle<Expression>>,
        span: Span,
        mask: Mask,
    ) -> Run<Mask> {
        let saved_break = std::mem::take(&mut self.break_mask);
        let saved_continue = self.continue_mask;
        self.iterations.push(0);
        let mut active = mask;
        let mut left = 0;
        let outcome = (|| -> Run<()> {
            while active != 0 {
                if self.iterations_left == 0 {
                    return Err(self.stop(
                        StopKind::Limit,
                        format!(
                            "loops ran more than {} iterations in all",
                            self.s.loop_budget
                        ),
                        span,
                    ));
                }
                self.iterations_left -= 1;
                self.continue_mask = 0;
                let through = self.block(body, active)? | self.continue_mask;
                let mut next = self.block(continuing, through)?;
                if let Some(b) = break_if {
                    for lane in lanes(next) {
                        if self.bool_of(lane, b)? {
                            left |= 1 << lane;
                            next &= !(1 << lane);
                        }
                    }
                }
                active = next & !(self.killed | self.lost);
                if let Some(i) = self.iterations.last_mut() {
                    *i += 1;
                }
            }
            Ok(())
        })();
        self.iterations.pop();
        let broke = std::mem::replace(&mut self.break_mask, saved_break);
        self.continue_mask = saved_continue;
        outcome?;
        Ok((broke | left) & !(self.killed | self.lost))
    }

    fn bool_of(&mut self, lane: usize, h: Handle<Expression>) -> Run<bool> {
        self.value(Arena::Local, lane, h)?
            .as_scalar()
            .and_then(Scalar::as_bool)
            .ok_or_else(|| {
                self.stop(
                    StopKind::NotModelled,
                    "a condition that is not a bool",
                    Span::UNDEFINED,
                )
            })
    }

    /// Evaluates `h` for every lane in `mask`; the other lanes forget
    /// their value, so that a derivative sees who took part.
    fn emit(&mut self, h: Handle<Expression>, mask: Mask) -> Run<()> {
        let f = self.frame().function;
        let expr = &f.expressions[h];
        let span = f.expressions.get_span(h);
        for lane in 0..LANES {
            let v = if mask & !self.lost & (1 << lane) != 0 {
                let mut notes = Notes::new();
                let v = match self.eval(Arena::Local, lane, expr, span, &mut notes) {
                    Ok(v) => v,
                    Err(stop) if lane != self.s.probed_lane && stop.kind != StopKind::Input => {
                        self.lost |= 1 << lane;
                        self.frame_mut().values[h.index()][lane] = None;
                        continue;
                    }
                    Err(stop) => return Err(stop),
                };
                if lane == self.s.probed_lane {
                    for n in notes {
                        self.flag(FlagKind::Undefined, n, span, Some(h));
                    }
                }
                Some(v)
            } else {
                None
            };
            self.frame_mut().values[h.index()][lane] = v;
        }
        if self.probed(mask) {
            self.inspect(h, expr, span);
        }
        Ok(())
    }

    /// Flags the probed lane's first NaN or infinity where it arises, and
    /// records named expressions.
    fn inspect(&mut self, h: Handle<Expression>, expr: &Expression, span: Span) {
        let lane = self.s.probed_lane;
        let Some(v) = self.frame().values[h.index()][lane].clone() else {
            return;
        };
        if !v.is_finite() && produces_values(expr) {
            let inputs_finite = operands(expr).into_iter().all(|o| {
                self.frame()
                    .values
                    .get(o.index())
                    .and_then(|per_lane| per_lane[lane].as_ref())
                    .is_none_or(Value::is_finite)
            });
            if inputs_finite {
                let (kind, what) = if v.has_nan() {
                    (FlagKind::NaN, "NaN")
                } else {
                    (FlagKind::Inf, "an infinity")
                };
                self.flag(
                    kind,
                    format!("{what} first appears here: {v}"),
                    span,
                    Some(h),
                );
            }
        }
        if let Some(name) = self.frame().function.named_expressions.get(&h) {
            let entry = self.entry(EntryKind::Named, name.clone(), v, h, span);
            self.push_entry(entry);
        }
    }

    fn flag(
        &mut self,
        what: FlagKind,
        message: String,
        span: Span,
        expression: Option<Handle<Expression>>,
    ) {
        let span = if span.is_defined() {
            span
        } else {
            self.statement_span
        };
        if self.flags.iter().any(|f| f.what == what && f.span == span) || self.flags.len() >= 64 {
            return;
        }
        self.flags.push(Flag {
            what,
            message,
            span,
            location: self.s.spans.and_then(|m| m.locate(span)),
            function: self.frames.last().and_then(|f| f.handle),
            expression,
        });
    }

    fn entry(
        &self,
        kind: EntryKind,
        name: String,
        value: Value,
        expression: Handle<Expression>,
        span: Span,
    ) -> TraceEntry {
        let span = if span.is_defined() {
            span
        } else {
            self.statement_span
        };
        TraceEntry {
            kind,
            name,
            type_name: type_name(&value).or_else(|| self.declared_type(expression)),
            value,
            function: self.frame().handle,
            expression,
            span,
            location: self.s.spans.and_then(|m| m.locate(span)),
            iterations: self.iterations.clone(),
            call_depth: self.frames.len().saturating_sub(1) as u32,
            whole: None,
        }
    }

    /// The name of an expression's type from naga's analysis (a struct's
    /// name, `array`), for values without a short GLSL spelling.
    fn declared_type(&self, expression: Handle<Expression>) -> Option<String> {
        let info = match self.frame().handle {
            Some(h) => &self.s.info[h],
            None => self.s.info.get_entry_point(self.s.entry_index),
        };
        let module = self.s.module;
        match &info[expression].ty {
            naga::proc::TypeResolution::Handle(h) => {
                Some(module.types[*h].name.clone().unwrap_or_else(
                    || match module.types[*h].inner {
                        TypeInner::Array { .. } => "array".into(),
                        _ => "struct".into(),
                    },
                ))
            }
            naga::proc::TypeResolution::Value(_) => None,
        }
    }

    fn push_entry(&mut self, entry: TraceEntry) {
        if self.trace.entries.len() >= Trace::MAX_ENTRIES {
            self.trace.truncated = true;
        } else {
            self.trace.entries.push(entry);
        }
    }

    fn record_store(&mut self, p: &Pointer, v: &Value, value: Handle<Expression>, span: Span) {
        // The entry point's wrapper (inputs into globals, outputs out) has
        // no span: it is naga's, not a line of the user's.
        if !span.is_defined() {
            return;
        }
        let Some(name) = self.pointer_name(p) else {
            return;
        };
        let entry = self.entry(EntryKind::Store, name, v.clone(), value, span);
        self.push_entry(entry);
    }

    /// After a store to a part (`c.x = …`), the whole variable's value on
    /// the entry just recorded.
    fn record_whole(&mut self, lane: usize, p: &Pointer) {
        let root = Pointer {
            root: p.root,
            path: Vec::new(),
        };
        let whole = self.read(lane, &root, Span::UNDEFINED).ok();
        if let Some(e) = self.trace.entries.last_mut()
            && e.kind == EntryKind::Store
        {
            e.whole = whole;
        }
    }

    /// `color`, `m.albedo`, `lights[2].x`: a pointer as the user writes it.
    fn pointer_name(&self, p: &Pointer) -> Option<String> {
        let module = self.s.module;
        let (name, mut ty) = match p.root {
            Root::Local { frame, var } => {
                let f = self.frames.get(frame as usize)?.function;
                let l = f.local_variables.try_get(var).ok()?;
                (l.name.clone()?, l.ty)
            }
            Root::Global(g) => {
                let g = module.global_variables.try_get(g).ok()?;
                (g.name.clone()?, g.ty)
            }
        };
        let mut out = match self.s.spans {
            Some(m) => m.user_name(&name).to_string(),
            None => name,
        };
        for &i in &p.path {
            match &module.types[ty].inner {
                TypeInner::Struct { members, .. } => {
                    let m = members.get(i as usize)?;
                    out.push('.');
                    out.push_str(m.name.as_deref().unwrap_or("?"));
                    ty = m.ty;
                }
                TypeInner::Array { base, .. } => {
                    out.push_str(&format!("[{i}]"));
                    ty = *base;
                }
                TypeInner::Matrix { rows, scalar, .. } => {
                    out.push_str(&format!("[{i}]"));
                    ty = module.types.get(&naga::Type {
                        name: None,
                        inner: TypeInner::Vector {
                            size: *rows,
                            scalar: *scalar,
                        },
                    })?;
                }
                TypeInner::Vector { .. } => {
                    out.push('.');
                    out.push(*['x', 'y', 'z', 'w'].get(i as usize)?);
                }
                _ => return None,
            }
        }
        Some(out)
    }

    /// The value of `h` for `lane`: cached when emitted, evaluated on first
    /// use when naga never emits it.
    fn value(&mut self, arena: Arena, lane: usize, h: Handle<Expression>) -> Run<Value> {
        self.value_of(arena, lane, h, false)
    }

    /// [`Self::value`]; with `constant`, an expression is evaluated now even
    /// where an `Emit` covers it too (a local's initialiser, which naga
    /// requires to be constant, may sit in an emitted range).
    fn value_of(
        &mut self,
        arena: Arena,
        lane: usize,
        h: Handle<Expression>,
        constant: bool,
    ) -> Run<Value> {
        match arena {
            Arena::Global => {
                if let Some(Some(v)) = self.global_values.get(h.index()) {
                    return Ok(v.clone());
                }
                let module = self.s.module;
                let expr = module.global_expressions.try_get(h).map_err(|_| {
                    self.stop(StopKind::NotModelled, "a missing constant", Span::UNDEFINED)
                })?;
                let v = self.nested(arena, lane, expr, Span::UNDEFINED)?;
                self.global_values[h.index()] = Some(v.clone());
                Ok(v)
            }
            Arena::Local => {
                let frame = self.frame();
                if let Some(v) = &frame.values[h.index()][lane] {
                    return Ok(v.clone());
                }
                if frame.emitted[h.index()] && !constant {
                    return Err(self.stop(
                        StopKind::NotModelled,
                        "a value used where it was not computed (naga's IR out of order)",
                        Span::UNDEFINED,
                    ));
                }
                let f = frame.function;
                let expr = &f.expressions[h];
                let v = self.nested(arena, lane, expr, f.expressions.get_span(h))?;
                self.frame_mut().values[h.index()][lane] = Some(v.clone());
                Ok(v)
            }
        }
    }

    fn nested(
        &mut self,
        arena: Arena,
        lane: usize,
        expr: &'a Expression,
        span: Span,
    ) -> Run<Value> {
        if self.constant_depth >= MAX_CONSTANT_DEPTH {
            return Err(self.stop(StopKind::Limit, "constants nested too deeply", span));
        }
        self.constant_depth += 1;
        let mut notes = Notes::new();
        let v = self.eval(arena, lane, expr, span, &mut notes);
        self.constant_depth -= 1;
        v
    }

    fn eval(
        &mut self,
        arena: Arena,
        lane: usize,
        expr: &'a Expression,
        span: Span,
        notes: &mut Notes,
    ) -> Run<Value> {
        let module = self.s.module;
        let nm = |what: &str| Fault::NotModelled(what.to_string());
        let faulted = |m: &Self, r: math::Outcome| r.map_err(|f| m.fault(f, span));
        if matches!(arena, Arena::Global) && !constant_kind(expr) {
            return Err(self.stop(
                StopKind::NotModelled,
                "a constant expression of this kind",
                span,
            ));
        }
        Ok(match expr {
            Expression::Literal(l) => match *l {
                Literal::F32(x) => Value::from(x),
                Literal::I32(x) => Value::from(x),
                Literal::U32(x) => Value::from(x),
                Literal::Bool(x) => Value::from(x),
                other => {
                    return Err(self.stop(
                        StopKind::NotModelled,
                        format!("the literal {other:?}"),
                        span,
                    ));
                }
            },
            Expression::Constant(c) => {
                let c = module
                    .constants
                    .try_get(*c)
                    .map_err(|_| self.stop(StopKind::NotModelled, "a missing constant", span))?;
                self.value(Arena::Global, lane, c.init)?
            }
            Expression::Override(_) => {
                return Err(self.stop(StopKind::NotModelled, "pipeline overrides", span));
            }
            Expression::ZeroValue(ty) => Value::zero(module, *ty).ok_or_else(|| {
                self.stop(StopKind::NotModelled, "a zero value of this type", span)
            })?,
            Expression::Compose { ty, components } => {
                let mut parts = Vec::with_capacity(components.len());
                for c in components {
                    parts.push(self.value(arena, lane, *c)?);
                }
                compose(module, *ty, parts).ok_or_else(|| {
                    self.stop(StopKind::NotModelled, "a constructor of this shape", span)
                })?
            }
            Expression::Access { base, index } => {
                let b = self.value(arena, lane, *base)?;
                let i = self
                    .value(arena, lane, *index)?
                    .as_scalar()
                    .and_then(Scalar::as_index)
                    .ok_or_else(|| {
                        self.stop(
                            StopKind::NotModelled,
                            "an index that is not an integer",
                            span,
                        )
                    })?;
                let i = u32::try_from(i).map_err(|_| {
                    self.stop(
                        StopKind::Undefined,
                        format!("the index {i} is out of bounds"),
                        span,
                    )
                })?;
                self.access(b, i, span)?
            }
            Expression::AccessIndex { base, index } => {
                let b = self.value(arena, lane, *base)?;
                self.access(b, *index, span)?
            }
            Expression::Splat { size, value } => {
                let v = self.value(arena, lane, *value)?;
                let s = v.as_scalar().ok_or_else(|| {
                    self.stop(StopKind::NotModelled, "a splat of a non-scalar", span)
                })?;
                Value::Vector(Vector::new(&vec![s; *size as usize]).expect("2 to 4 of one kind"))
            }
            Expression::Swizzle {
                size,
                vector,
                pattern,
            } => {
                let v = self.value(arena, lane, *vector)?;
                let c = v.scalars().ok_or_else(|| {
                    self.stop(StopKind::NotModelled, "a swizzle of a non-vector", span)
                })?;
                let picked: Option<Vec<Scalar>> = pattern[..*size as usize]
                    .iter()
                    .map(|p| c.get(*p as usize).copied())
                    .collect();
                let picked = picked.ok_or_else(|| {
                    self.stop(StopKind::NotModelled, "a swizzle past the vector", span)
                })?;
                Value::Vector(Vector::new(&picked).ok_or_else(|| {
                    self.stop(StopKind::NotModelled, "a swizzle of this size", span)
                })?)
            }
            Expression::FunctionArgument(i) => self
                .frame()
                .args
                .get(*i as usize)
                .and_then(|a| a[lane].clone())
                .ok_or_else(|| {
                    self.stop(StopKind::Input, format!("argument {i} was not given"), span)
                })?,
            Expression::GlobalVariable(g) => {
                let var = module
                    .global_variables
                    .try_get(*g)
                    .map_err(|_| self.stop(StopKind::NotModelled, "a missing global", span))?;
                if var.space == AddressSpace::Handle {
                    Value::Resource(*g)
                } else {
                    Value::Pointer(Pointer {
                        root: Root::Global(*g),
                        path: Vec::new(),
                    })
                }
            }
            Expression::LocalVariable(l) => Value::Pointer(Pointer {
                root: Root::Local {
                    frame: (self.frames.len() - 1) as u32,
                    var: *l,
                },
                path: Vec::new(),
            }),
            Expression::Load { pointer } => {
                let p = self.value(arena, lane, *pointer)?;
                match p {
                    Value::Pointer(p) => self.read(lane, &p, span)?,
                    _ => {
                        return Err(self.stop(
                            StopKind::NotModelled,
                            "a load through a non-pointer",
                            span,
                        ));
                    }
                }
            }
            Expression::Unary { op, expr } => {
                let v = self.value(arena, lane, *expr)?;
                faulted(self, math::unary(*op, &v))?
            }
            Expression::Binary { op, left, right } => {
                let (a, b) = (
                    self.value(arena, lane, *left)?,
                    self.value(arena, lane, *right)?,
                );
                faulted(self, math::binary(*op, &a, &b, notes))?
            }
            Expression::Select {
                condition,
                accept,
                reject,
            } => {
                let c = self.value(arena, lane, *condition)?;
                let (a, r) = (
                    self.value(arena, lane, *accept)?,
                    self.value(arena, lane, *reject)?,
                );
                select(&c, a, r).ok_or_else(|| {
                    self.stop(StopKind::NotModelled, "a select of these shapes", span)
                })?
            }
            Expression::Relational { fun, argument } => {
                let v = self.value(arena, lane, *argument)?;
                faulted(self, math::relational(*fun, &v))?
            }
            Expression::Math {
                fun,
                arg,
                arg1,
                arg2,
                arg3,
            } => {
                let mut args = Vec::with_capacity(4);
                for a in [Some(*arg), *arg1, *arg2, *arg3].into_iter().flatten() {
                    args.push(self.value(arena, lane, a)?);
                }
                faulted(self, math::math(*fun, &args, notes))?
            }
            Expression::As { expr, target } => {
                let v = self.value(arena, lane, *expr)?;
                faulted(self, math::convert(&v, *target, notes))?
            }
            Expression::Bitcast { expr, ty } => {
                let v = self.value(arena, lane, *expr)?;
                let target = match module.types[*ty].inner {
                    TypeInner::Scalar(s) | TypeInner::Vector { scalar: s, .. } => s,
                    _ => return Err(self.fault(nm("a bitcast to this type"), span)),
                };
                faulted(self, math::bitcast(&v, target))?
            }
            Expression::Derivative { axis, ctrl, expr } => {
                self.derivative(*axis, *ctrl, *expr, lane, span)?
            }
            Expression::ImageSample {
                image,
                sampler,
                gather,
                coordinate,
                array_index,
                offset,
                level,
                depth_ref,
                clamp_to_edge,
            } => {
                if gather.is_some() || array_index.is_some() || *clamp_to_edge {
                    return Err(self.stop(
                        StopKind::NotModelled,
                        "textureGather, array textures and clamp-to-edge sampling",
                        span,
                    ));
                }
                let _ = sampler;
                self.sample(lane, *image, *coordinate, *offset, *level, *depth_ref, span)?
            }
            Expression::ImageLoad {
                image,
                coordinate,
                array_index,
                sample,
                level,
            } => {
                if array_index.is_some() || sample.is_some() {
                    return Err(self.stop(
                        StopKind::NotModelled,
                        "texelFetch of array or multisample textures",
                        span,
                    ));
                }
                let (t, class, dim) = self.texture_of(lane, *image, span)?;
                if dim != naga::ImageDimension::D2 {
                    return Err(self.stop(StopKind::NotModelled, "texelFetch of a cube map", span));
                }
                let c = self.value(arena, lane, *coordinate)?;
                let c: Vec<i64> = c
                    .scalars()
                    .and_then(|s| s.iter().map(|x| x.as_index()).collect())
                    .ok_or_else(|| {
                        self.stop(
                            StopKind::NotModelled,
                            "texelFetch with these coordinates",
                            span,
                        )
                    })?;
                let lod = match level {
                    Some(l) => self
                        .value(arena, lane, *l)?
                        .as_scalar()
                        .and_then(Scalar::as_index)
                        .unwrap_or(0),
                    None => 0,
                };
                if c.len() != 2 {
                    return Err(self.stop(
                        StopKind::NotModelled,
                        "texelFetch of a texture that is not 2D",
                        span,
                    ));
                }
                let texel = t.fetch(c[0], c[1], lod).ok_or_else(|| {
                    self.stop(
                        StopKind::Undefined,
                        format!(
                            "texelFetch at ({}, {}) level {lod} is outside the texture",
                            c[0], c[1]
                        ),
                        span,
                    )
                })?;
                texel_value(texel, class)
            }
            Expression::ImageQuery { image, query } => {
                let (t, ..) = self.texture_of(lane, *image, span)?;
                match query {
                    ImageQuery::Size { level } => {
                        let lod = match level {
                            Some(l) => self
                                .value(arena, lane, *l)?
                                .as_scalar()
                                .and_then(Scalar::as_index)
                                .unwrap_or(0),
                            None => 0,
                        };
                        let [w, h] = t.size(lod).ok_or_else(|| {
                            self.stop(
                                StopKind::Undefined,
                                format!("textureSize of level {lod}, past the texture's levels"),
                                span,
                            )
                        })?;
                        Value::Vector(
                            Vector::new(&[Scalar::U32(w), Scalar::U32(h)]).expect("two uints"),
                        )
                    }
                    ImageQuery::NumLevels => Value::from(t.level_count()),
                    _ => return Err(self.stop(StopKind::NotModelled, "this texture query", span)),
                }
            }
            Expression::CallResult(_) => {
                return Err(self.stop(
                    StopKind::NotModelled,
                    "a call's result before the call",
                    span,
                ));
            }
            other => {
                return Err(self.stop(
                    StopKind::NotModelled,
                    format!("the expression {}", expression_name(other)),
                    span,
                ));
            }
        })
    }

    fn access(&self, base: Value, index: u32, span: Span) -> Run<Value> {
        match base {
            Value::Pointer(mut p) => {
                p.path.push(index);
                Ok(Value::Pointer(p))
            }
            other => other.component(index as usize).ok_or_else(|| {
                self.stop(
                    StopKind::Undefined,
                    format!("the index {index} is out of bounds"),
                    span,
                )
            }),
        }
    }

    fn read(&self, lane: usize, p: &Pointer, span: Span) -> Run<Value> {
        let root = match p.root {
            Root::Local { frame, var } => self
                .frames
                .get(frame as usize)
                .and_then(|f| f.locals.get(var.index())),
            Root::Global(g) => self.globals.get(g.index()),
        };
        root.and_then(|r| r[lane].at_path(&p.path))
            .ok_or_else(|| self.stop(StopKind::Undefined, "a read out of bounds", span))
    }

    fn write(&mut self, lane: usize, p: &Pointer, v: Value, span: Span) -> Run<()> {
        let root = match p.root {
            Root::Local { frame, var } => self
                .frames
                .get_mut(frame as usize)
                .and_then(|f| f.locals.get_mut(var.index())),
            Root::Global(g) => self.globals.get_mut(g.index()),
        };
        if root.is_some_and(|r| r[lane].set_path(&p.path, v)) {
            Ok(())
        } else {
            Err(self.stop(StopKind::Undefined, "a write out of bounds", span))
        }
    }

    /// The quad's values of `h` (all four lanes), or why not.
    fn quad_values(&self, h: Handle<Expression>, span: Span) -> Run<[Value; LANES]> {
        let frame = self.frame();
        let per_lane = frame.values.get(h.index()).cloned().unwrap_or_default();
        if per_lane.iter().any(Option::is_none) {
            return Err(self.stop(
                StopKind::NotModelled,
                if self.s.stage == ShaderStage::Fragment {
                    "a derivative where part of the quad does not run this code (non-uniform control flow: undefined in GLSL)"
                } else {
                    "derivatives outside a fragment shader"
                },
                span,
            ));
        }
        Ok(per_lane.map(|v| v.expect("checked")))
    }

    /// dFdx/dFdy of `v` (given for all lanes) at `lane`, component-wise.
    fn differences(
        &self,
        quad: &[Value; LANES],
        axis: DerivativeAxis,
        fine: bool,
        lane: usize,
        span: Span,
    ) -> Run<Value> {
        let pair = |step: usize| -> (usize, usize) {
            if fine {
                (lane & !step, lane | step)
            } else {
                (0, step)
            }
        };
        let diff = |(a, b): (usize, usize)| -> Run<Vec<f32>> {
            let (x, y) = (quad[a].to_f32s(), quad[b].to_f32s());
            match (x, y) {
                (Some(x), Some(y)) if x.len() == y.len() => {
                    Ok(y.iter().zip(&x).map(|(q, p)| q - p).collect())
                }
                _ => Err(self.stop(
                    StopKind::NotModelled,
                    "a derivative of a non-float value",
                    span,
                )),
            }
        };
        let d = match axis {
            DerivativeAxis::X => diff(pair(1))?,
            DerivativeAxis::Y => diff(pair(2))?,
            DerivativeAxis::Width => {
                let (dx, dy) = (diff(pair(1))?, diff(pair(2))?);
                dx.iter().zip(&dy).map(|(a, b)| a.abs() + b.abs()).collect()
            }
        };
        Ok(match &quad[lane] {
            Value::Scalar(_) | Value::Vector(_) => Value::floats(&d),
            _ => return Err(self.stop(StopKind::NotModelled, "a derivative of this type", span)),
        })
    }

    fn derivative(
        &self,
        axis: DerivativeAxis,
        ctrl: DerivativeControl,
        h: Handle<Expression>,
        lane: usize,
        span: Span,
    ) -> Run<Value> {
        let quad = self.quad_values(h, span)?;
        let fine = match ctrl {
            DerivativeControl::Fine => true,
            DerivativeControl::Coarse => false,
            DerivativeControl::None => self.s.derivatives == Derivatives::Fine,
        };
        self.differences(&quad, axis, fine, lane, span)
    }

    fn texture_of(
        &mut self,
        lane: usize,
        image: Handle<Expression>,
        span: Span,
    ) -> Run<(&'a Texture, naga::ImageClass, naga::ImageDimension)> {
        let Value::Resource(g) = self.value(Arena::Local, lane, image)? else {
            return Err(self.stop(StopKind::NotModelled, "an image that is not a global", span));
        };
        let module = self.s.module;
        let (class, dim) = match module
            .global_variables
            .try_get(g)
            .map(|v| &module.types[v.ty].inner)
        {
            Ok(TypeInner::Image {
                dim: dim @ (naga::ImageDimension::D2 | naga::ImageDimension::Cube),
                arrayed: false,
                class:
                    class @ (naga::ImageClass::Sampled { multi: false, .. }
                    | naga::ImageClass::Depth { multi: false }),
            }) => (*class, *dim),
            _ => {
                return Err(self.stop(
                    StopKind::NotModelled,
                    "textures other than 2D and cube maps (3D, 1D, arrays, multisample)",
                    span,
                ));
            }
        };
        let texture = self.s.textures.get(&g).copied().ok_or_else(|| {
            let name = module.global_variables[g].name.clone().unwrap_or_default();
            self.stop(
                StopKind::Input,
                format!("no texture was given for `{name}`"),
                span,
            )
        })?;
        let cube = dim == naga::ImageDimension::Cube;
        if cube == texture.faces.is_empty() {
            let name = module.global_variables[g].name.clone().unwrap_or_default();
            let what = if cube {
                "a 2D texture bound to the cube sampler"
            } else {
                "a cube map bound to the 2D sampler"
            };
            return Err(self.stop(StopKind::Input, format!("{what} `{name}`"), span));
        }
        Ok((texture, class, dim))
    }

    #[allow(clippy::too_many_arguments)]
    fn sample(
        &mut self,
        lane: usize,
        image: Handle<Expression>,
        coordinate: Handle<Expression>,
        offset: Option<Handle<Expression>>,
        level: SampleLevel,
        depth_ref: Option<Handle<Expression>>,
        span: Span,
    ) -> Run<Value> {
        let (t, class, dim) = self.texture_of(lane, image, span)?;
        let cube = dim == naga::ImageDimension::Cube;
        if !matches!(
            class,
            naga::ImageClass::Depth { .. }
                | naga::ImageClass::Sampled {
                    kind: naga::ScalarKind::Float,
                    ..
                }
        ) {
            // GL requires nearest filtering of integer textures; texelFetch
            // reads them.
            return Err(self.stop(
                StopKind::NotModelled,
                "filtered lookups of integer textures (texelFetch reads them)",
                span,
            ));
        }
        let st = |m: &Self, v: &Value| -> Run<[f32; 2]> {
            match v.to_f32s().as_deref() {
                Some([s, t]) => Ok([*s, *t]),
                _ => Err(m.stop(
                    StopKind::NotModelled,
                    "texture coordinates that are not a vec2",
                    span,
                )),
            }
        };
        let direction = |m: &Self, v: &Value| -> Run<[f32; 3]> {
            match v.to_f32s().as_deref() {
                Some([x, y, z]) => Ok([*x, *y, *z]),
                _ => Err(m.stop(
                    StopKind::NotModelled,
                    "cube coordinates that are not a vec3",
                    span,
                )),
            }
        };
        let raw = self.value(Arena::Local, lane, coordinate)?;
        // A cube lookup works on the face the probed direction picks; its
        // neighbours are projected on that face for the derivatives.
        let (coord, face) = if cube {
            let d = direction(self, &raw)?;
            let (face, st) = texture::cube_face(d);
            (st, Some((face, d)))
        } else {
            (st(self, &raw)?, None)
        };
        if cube && (offset.is_some() || matches!(level, SampleLevel::Gradient { .. })) {
            return Err(self.stop(
                StopKind::NotModelled,
                "textureGrad and offsets on cube maps",
                span,
            ));
        }
        let offset = match offset {
            Some(o) => {
                let o = self.value(Arena::Local, lane, o)?;
                match o
                    .scalars()
                    .map(|s| s.iter().map(|x| x.as_index()).collect::<Option<Vec<_>>>())
                {
                    Some(Some(v)) if v.len() == 2 => [v[0] as i32, v[1] as i32],
                    _ => {
                        return Err(self.stop(
                            StopKind::NotModelled,
                            "a texture offset that is not an ivec2",
                            span,
                        ));
                    }
                }
            }
            None => [0, 0],
        };
        let reference = match depth_ref {
            Some(d) => {
                if t.sampler.compare.is_none() {
                    return Err(self.stop(
                        StopKind::Undefined,
                        "a shadow sampler on a texture without compare mode",
                        span,
                    ));
                }
                Some(
                    self.value(Arena::Local, lane, d)?
                        .as_scalar()
                        .and_then(Scalar::as_f32)
                        .ok_or_else(|| {
                            self.stop(
                                StopKind::NotModelled,
                                "a depth reference that is not a float",
                                span,
                            )
                        })?,
                )
            }
            None => None,
        };
        let float = |m: &mut Self, h: Handle<Expression>| -> Run<f32> {
            m.value(Arena::Local, lane, h)?
                .as_scalar()
                .and_then(Scalar::as_f32)
                .ok_or_else(|| {
                    m.stop(
                        StopKind::NotModelled,
                        "a level of detail that is not a float",
                        span,
                    )
                })
        };
        let implicit = |m: &mut Self| -> Run<f32> {
            // Vertex shaders have no derivatives: GL takes level 0 there.
            if m.s.stage != ShaderStage::Fragment || !t.needs_lod() {
                return Ok(0.0);
            }
            let mut quad = m.quad_values(coordinate, span)?;
            if let Some((f, _)) = face {
                for v in quad.iter_mut() {
                    *v = Value::floats(&texture::on_face(f, direction(m, v)?));
                }
            }
            let fine = m.s.lod_derivatives == Derivatives::Fine;
            let d = |m: &Self, axis| -> Run<[f32; 2]> {
                st(m, &m.differences(&quad, axis, fine, lane, span)?)
            };
            let (dx, dy) = (d(m, DerivativeAxis::X)?, d(m, DerivativeAxis::Y)?);
            Ok(t.lod_from_derivatives(dx, dy, m.s.lod))
        };
        let (lambda, bias) = match level {
            SampleLevel::Auto => (implicit(self)?, 0.0),
            SampleLevel::Zero => (0.0, 0.0),
            SampleLevel::Exact(l) => (float(self, l)?, 0.0),
            SampleLevel::Bias(b) => {
                let b = float(self, b)?;
                (implicit(self)?, b)
            }
            SampleLevel::Gradient { x, y } => {
                let (gx, gy) = (
                    self.value(Arena::Local, lane, x)?,
                    self.value(Arena::Local, lane, y)?,
                );
                let (gx, gy) = (st(self, &gx)?, st(self, &gy)?);
                (t.lod_from_derivatives(gx, gy, self.s.lod), 0.0)
            }
        };
        let texel = match face {
            Some((_, d)) => t.sample_cube(d, lambda, bias, reference),
            None => t.sample(coord, lambda, bias, offset, reference),
        };
        Ok(texel_value(texel, class))
    }
}

/// A texel as the IR types it: one float from a depth texture (compared
/// or not), four components of the texture's kind otherwise (integer
/// textures hold their integers as exact floats).
fn texel_value(texel: [f32; 4], class: naga::ImageClass) -> Value {
    match class {
        naga::ImageClass::Depth { .. } => Value::from(texel[0]),
        naga::ImageClass::Sampled {
            kind: naga::ScalarKind::Sint,
            ..
        } => Value::Vector(Vector::new(&texel.map(|x| Scalar::I32(x as i32))).expect("four ints")),
        naga::ImageClass::Sampled {
            kind: naga::ScalarKind::Uint,
            ..
        } => Value::Vector(Vector::new(&texel.map(|x| Scalar::U32(x as u32))).expect("four uints")),
        _ => Value::floats(&texel),
    }
}

/// The lanes of a mask, in order.
pub fn lanes(mask: Mask) -> impl Iterator<Item = usize> {
    (0..LANES).filter(move |l| mask & (1 << l) != 0)
}

fn compose(module: &Module, ty: Handle<naga::Type>, parts: Vec<Value>) -> Option<Value> {
    match &module.types[ty].inner {
        TypeInner::Vector { size, .. } => {
            let mut c = Vec::with_capacity(4);
            for p in &parts {
                c.extend_from_slice(p.scalars()?);
            }
            (c.len() == *size as usize).then_some(())?;
            Vector::new(&c).map(Value::Vector)
        }
        TypeInner::Matrix { columns, rows, .. } => {
            let cols: Vec<Vec<f32>> = parts.iter().map(|p| p.to_f32s()).collect::<Option<_>>()?;
            if cols.len() != *columns as usize || cols.iter().any(|c| c.len() != *rows as usize) {
                return None;
            }
            let slices: Vec<&[f32]> = cols.iter().map(Vec::as_slice).collect();
            Value::matrix(&slices)
        }
        TypeInner::Array { .. } | TypeInner::Struct { .. } => Some(Value::Composite(parts)),
        TypeInner::Scalar(_) => parts.into_iter().next(),
        _ => None,
    }
}

fn select(condition: &Value, accept: Value, reject: Value) -> Option<Value> {
    match condition {
        Value::Scalar(Scalar::Bool(b)) => Some(if *b { accept } else { reject }),
        Value::Vector(c) => {
            let (a, r) = (accept.scalars()?, reject.scalars()?);
            let picked: Option<Vec<Scalar>> = c
                .components()
                .iter()
                .enumerate()
                .map(|(i, b)| Some(if b.as_bool()? { *a.get(i)? } else { *r.get(i)? }))
                .collect();
            Vector::new(&picked?).map(Value::Vector)
        }
        _ => None,
    }
}

/// The kinds of expression a constant (the module's arena) may hold.
fn constant_kind(e: &Expression) -> bool {
    matches!(
        e,
        Expression::Literal(_)
            | Expression::Constant(_)
            | Expression::ZeroValue(_)
            | Expression::Compose { .. }
            | Expression::Splat { .. }
            | Expression::Swizzle { .. }
            | Expression::Access { .. }
            | Expression::AccessIndex { .. }
            | Expression::Unary { .. }
            | Expression::Binary { .. }
            | Expression::Select { .. }
            | Expression::Relational { .. }
            | Expression::Math { .. }
            | Expression::As { .. }
    )
}

/// Whether a NaN in this expression's value may start there (a load or a
/// constructor only carries one along).
fn produces_values(e: &Expression) -> bool {
    matches!(
        e,
        Expression::Binary { .. }
            | Expression::Unary { .. }
            | Expression::Math { .. }
            | Expression::As { .. }
            | Expression::Bitcast { .. }
            | Expression::Derivative { .. }
            | Expression::ImageSample { .. }
            | Expression::ImageLoad { .. }
    )
}

/// The operands of the expressions [`produces_values`] admits.
fn operands(e: &Expression) -> Vec<Handle<Expression>> {
    match e {
        Expression::Binary { left, right, .. } => vec![*left, *right],
        Expression::Unary { expr, .. }
        | Expression::As { expr, .. }
        | Expression::Bitcast { expr, .. }
        | Expression::Derivative { expr, .. } => vec![*expr],
        Expression::Math {
            arg,
            arg1,
            arg2,
            arg3,
            ..
        } => [Some(*arg), *arg1, *arg2, *arg3]
            .into_iter()
            .flatten()
            .collect(),
        Expression::ImageSample { coordinate, .. } | Expression::ImageLoad { coordinate, .. } => {
            vec![*coordinate]
        }
        _ => Vec::new(),
    }
}

/// The GLSL spelling of a value's type, when it has a short one.
pub fn type_name(v: &Value) -> Option<String> {
    Some(match v {
        Value::Scalar(Scalar::F32(_)) => "float".into(),
        Value::Scalar(Scalar::I32(_)) => "int".into(),
        Value::Scalar(Scalar::U32(_)) => "uint".into(),
        Value::Scalar(Scalar::Bool(_)) => "bool".into(),
        Value::Vector(v) => {
            let prefix = match v.components()[0] {
                Scalar::F32(_) => "",
                Scalar::I32(_) => "i",
                Scalar::U32(_) => "u",
                Scalar::Bool(_) => "b",
            };
            format!("{prefix}vec{}", v.len())
        }
        Value::Matrix(m) if m.columns == m.rows => format!("mat{}", m.columns),
        Value::Matrix(m) => format!("mat{}x{}", m.columns, m.rows),
        _ => return None,
    })
}

fn statement_name(s: &Statement) -> &'static str {
    match s {
        Statement::WorkGroupUniformLoad { .. } => "workgroupUniformLoad",
        Statement::RayQuery { .. }
        | Statement::RayPipelineFunction(_)
        | Statement::HitObject { .. } => "ray tracing",
        Statement::SubgroupBallot { .. }
        | Statement::SubgroupGather { .. }
        | Statement::SubgroupCollectiveOperation { .. }
        | Statement::SubgroupBallotFindBit { .. } => "subgroup operations",
        Statement::CooperativeStore { .. } => "cooperative matrices",
        Statement::DebugPrintf { .. } => "debugPrintf",
        _ => "this statement",
    }
}

fn expression_name(e: &Expression) -> &'static str {
    match e {
        Expression::ArrayLength(_) => "the length of a runtime-sized array",
        Expression::AtomicResult { .. } => "atomics",
        Expression::WorkGroupUniformLoadResult { .. } => "workgroupUniformLoad",
        Expression::SubgroupBallotResult | Expression::SubgroupOperationResult { .. } => {
            "subgroup operations"
        }
        Expression::CooperativeLoad { .. } | Expression::CooperativeMultiplyAdd { .. } => {
            "cooperative matrices"
        }
        _ => "ray tracing",
    }
}
