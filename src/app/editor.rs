//! "Open in editor": a command template such as `code -g {file}:{line}:{col}`
//! (from `--editor` or `$SHADELAB_EDITOR`), else `$VISUAL` / `$EDITOR` with
//! the position syntax their program is known to take. The command is run
//! without a shell: the template is split into words first and the
//! placeholders are filled in per word, so a path with spaces stays one
//! argument.

use std::path::Path;

/// A parsed editor command: its words, placeholders still in them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EditorCommand {
    words: Vec<String>,
}

/// A program and its arguments, ready for `std::process::Command`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Invocation {
    pub program: String,
    pub args: Vec<String>,
}

impl std::fmt::Display for Invocation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.program)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EditorError {
    #[error(
        "no editor: set $VISUAL or $EDITOR, or pass --editor 'code -g {{file}}:{{line}}:{{col}}'"
    )]
    NotConfigured,
    #[error("editor command `{0}`: a quote is not closed")]
    UnclosedQuote(String),
    #[error("editor command `{0}` is empty")]
    Empty(String),
}

/// Programs that take `+LINE FILE`.
const PLUS_LINE: &[&str] = &[
    "vi",
    "vim",
    "nvim",
    "gvim",
    "nano",
    "emacs",
    "emacsclient",
    "gedit",
    "mousepad",
    "kak",
    "micro",
    "joe",
    "ne",
];
/// Programs that take `FILE:LINE:COL`.
const FILE_LINE_COL: &[&str] = &["subl", "sublime_text", "zed", "hx", "helix"];
/// Programs that take `-g FILE:LINE:COL`.
const GOTO_FLAG: &[&str] = &["code", "code-insiders", "codium", "vscodium", "cursor"];

impl EditorCommand {
    /// A template: words split at whitespace (single or double quotes group
    /// words), `{file}`, `{line}` and `{col}` filled in when run; without a
    /// `{file}` the file is the last argument.
    pub fn parse(template: &str) -> Result<EditorCommand, EditorError> {
        let words = split_words(template)?;
        if words.is_empty() {
            return Err(EditorError::Empty(template.to_string()));
        }
        Ok(EditorCommand { words })
    }

    /// `$VISUAL`/`$EDITOR` as the user set it (`vim`, `code --wait`): a
    /// template when it has a `{file}`, else its program's position syntax
    /// is added (the file alone for a program not known here).
    pub fn from_editor_variable(value: &str) -> Result<EditorCommand, EditorError> {
        let mut command = EditorCommand::parse(value)?;
        if command.words.iter().any(|w| w.contains("{file}")) {
            return Ok(command);
        }
        let program = Path::new(&command.words[0])
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tail: &[&str] = if PLUS_LINE.contains(&program.as_str()) {
            &["+{line}", "{file}"]
        } else if FILE_LINE_COL.contains(&program.as_str()) {
            &["{file}:{line}:{col}"]
        } else if GOTO_FLAG.contains(&program.as_str()) {
            &["-g", "{file}:{line}:{col}"]
        } else {
            &["{file}"]
        };
        command.words.extend(tail.iter().map(|s| s.to_string()));
        Ok(command)
    }

    /// The command to use: `configured` (`--editor`), else
    /// `$SHADELAB_EDITOR` (a template), else `$VISUAL`, else `$EDITOR`, as
    /// `var` reads them.
    pub fn resolve(
        configured: Option<&str>,
        var: impl Fn(&str) -> Option<String>,
    ) -> Result<EditorCommand, EditorError> {
        let set = |name: &str| var(name).filter(|v| !v.trim().is_empty());
        if let Some(template) = configured
            .map(str::to_string)
            .or_else(|| set("SHADELAB_EDITOR"))
        {
            return EditorCommand::parse(&template);
        }
        match set("VISUAL").or_else(|| set("EDITOR")) {
            Some(value) => EditorCommand::from_editor_variable(&value),
            None => Err(EditorError::NotConfigured),
        }
    }

    /// The program and arguments that open `file` at `line` and `column`.
    pub fn invocation(&self, file: &Path, line: u32, column: u32) -> Invocation {
        let file_text = file.display().to_string();
        let fill = |w: &str| {
            w.replace("{file}", &file_text)
                .replace("{line}", &line.to_string())
                .replace("{col}", &column.to_string())
        };
        let mut words: Vec<String> = self.words.iter().map(|w| fill(w)).collect();
        if !self.words.iter().any(|w| w.contains("{file}")) {
            words.push(file_text);
        }
        let program = words.remove(0);
        Invocation {
            program,
            args: words,
        }
    }
}

fn split_words(text: &str) -> Result<Vec<String>, EditorError> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut quote: Option<char> = None;
    for c in text.chars() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => word.push(c),
            None if c == '\'' || c == '"' => {
                quote = Some(c);
                in_word = true;
            }
            None if c.is_whitespace() => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            None => {
                word.push(c);
                in_word = true;
            }
        }
    }
    if quote.is_some() {
        return Err(EditorError::UnclosedQuote(text.to_string()));
    }
    if in_word {
        words.push(word);
    }
    Ok(words)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(command: &EditorCommand, file: &str) -> Vec<String> {
        let i = command.invocation(Path::new(file), 12, 7);
        std::iter::once(i.program).chain(i.args).collect()
    }

    #[test]
    fn templates_fill_each_word_and_keep_paths_whole() {
        let code = EditorCommand::parse("code -g {file}:{line}:{col}").unwrap();
        assert_eq!(
            run(&code, "/my shaders/pbr.frag"),
            ["code", "-g", "/my shaders/pbr.frag:12:7"]
        );
        let quoted =
            EditorCommand::parse("'/opt/My Editor/edit' --line={line} \"{file}\"").unwrap();
        assert_eq!(
            run(&quoted, "/a.frag"),
            ["/opt/My Editor/edit", "--line=12", "/a.frag"]
        );
        // No {file}: the file goes last.
        let plain = EditorCommand::parse("gedit").unwrap();
        assert_eq!(run(&plain, "/a.frag"), ["gedit", "/a.frag"]);
        assert_eq!(
            EditorCommand::parse("code '-g").unwrap_err(),
            EditorError::UnclosedQuote("code '-g".into())
        );
        assert!(matches!(
            EditorCommand::parse("  "),
            Err(EditorError::Empty(_))
        ));
    }

    #[test]
    fn editor_variables_get_their_programs_position_syntax() {
        let from = |v: &str| run(&EditorCommand::from_editor_variable(v).unwrap(), "/a.frag");
        assert_eq!(from("vim"), ["vim", "+12", "/a.frag"]);
        assert_eq!(from("/usr/bin/nvim"), ["/usr/bin/nvim", "+12", "/a.frag"]);
        assert_eq!(
            from("code --wait"),
            ["code", "--wait", "-g", "/a.frag:12:7"]
        );
        assert_eq!(from("hx"), ["hx", "/a.frag:12:7"]);
        assert_eq!(from("unknown-editor"), ["unknown-editor", "/a.frag"]);
        assert_eq!(from("ed {file}"), ["ed", "/a.frag"]);
    }

    #[test]
    fn resolution_order() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        let all: &[(&str, &str)] = &[
            ("SHADELAB_EDITOR", "zed {file}:{line}"),
            ("VISUAL", "vim"),
            ("EDITOR", "nano"),
        ];
        let first = |c: Result<EditorCommand, EditorError>| run(&c.unwrap(), "/f")[0].clone();
        assert_eq!(
            first(EditorCommand::resolve(Some("kate"), env(all))),
            "kate"
        );
        assert_eq!(first(EditorCommand::resolve(None, env(all))), "zed");
        assert_eq!(first(EditorCommand::resolve(None, env(&all[1..]))), "vim");
        assert_eq!(
            first(EditorCommand::resolve(
                None,
                env(&[("VISUAL", " "), ("EDITOR", "nano")])
            )),
            "nano"
        );
        assert_eq!(
            EditorCommand::resolve(None, env(&[])),
            Err(EditorError::NotConfigured)
        );
    }
}
