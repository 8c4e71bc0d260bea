//! What naga-after-the-bridge accepts but GLSL ≤ 3.30 rejects.
//!
//! naga checks Vulkan GLSL 450, which is looser than 1.30–3.30 in places
//! (implicit int→uint, extra constructor arguments, reserved words). Each rule
//! here is a rule of the user's GLSL version, checked on tokens.

use super::bridge::Bridged;
use super::source::Expanded;
use super::token::{self, Kind, Token};
use super::validate::user_location;
use crate::diag::{Diagnostic, Origin};
use crate::stage::Stage;

pub fn lint(expanded: &Expanded, bridged: &Bridged, stage: Stage) -> Vec<Diagnostic> {
    let tokens = token::tokenize(&expanded.text);
    let mut l = Linter {
        src: &expanded.text,
        expanded,
        bridged,
        stage,
        code: tokens
            .iter()
            .copied()
            .filter(|t| !t.is_trivia() && !t.directive)
            .collect(),
        out: Vec::new(),
    };
    l.version();
    l.out
}

struct Linter<'a> {
    src: &'a str,
    expanded: &'a Expanded,
    bridged: &'a Bridged,
    #[allow(dead_code)]
    stage: Stage,
    code: Vec<Token>,
    out: Vec<Diagnostic>,
}

impl Linter<'_> {
    fn error_at(&mut self, tok: Token, message: impl Into<String>) {
        let loc = user_location(self.expanded, tok.line, tok.column);
        self.out.push(
            Diagnostic::error(Origin::Lint, message)
                .at(loc)
                .with_length((tok.end - tok.start) as u32),
        );
    }

    fn version(&mut self) {
        match self.bridged.version {
            None => {
                let first = self.code.first().copied();
                let d = Diagnostic::error(
                    Origin::Lint,
                    "missing #version: without one a shader is GLSL 1.10; write `#version 330 core`",
                );
                let d = match first {
                    Some(t) => d.at(user_location(self.expanded, t.line, t.column)),
                    None => d.at(user_location(self.expanded, 1, 1)),
                };
                self.out.push(d);
            }
            Some(v)
                if !matches!(
                    v.number,
                    110 | 120 | 130 | 140 | 150 | 330 | 400 | 410 | 420 | 430 | 440 | 450 | 460
                ) =>
            {
                self.out.push(
                    Diagnostic::error(
                        Origin::Lint,
                        format!("#version {}: no such GLSL version", v.number),
                    )
                    .at(user_location(self.expanded, v.line, 1)),
                );
            }
            _ => {}
        }
        let _ = (self.src, Kind::Ident);
    }
}
