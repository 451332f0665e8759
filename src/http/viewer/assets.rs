//! The viewer's static asset table: every file the browser may load, embedded
//! with `include_bytes!`, with its content type and a content-hash ETag.

use std::sync::LazyLock;

use sha2::{Digest, Sha256};

/// One embedded file.
#[derive(Debug)]
pub struct Asset {
    /// Path below `/viewer/`.
    pub path: &'static str,
    /// `Content-Type`.
    pub content_type: &'static str,
    /// The file.
    pub body: &'static [u8],
}

/// `text/javascript`, which browsers require of module scripts.
const JS: &str = "text/javascript; charset=utf-8";
/// Style sheets.
const CSS: &str = "text/css; charset=utf-8";
/// The page.
const HTML: &str = "text/html; charset=utf-8";

/// Builds the table from paths relative to `src/http/viewer/`.
macro_rules! assets {
    ($($path:literal => $kind:expr),* $(,)?) => {
        &[$(Asset { path: $path, content_type: $kind, body: include_bytes!($path) }),*]
    };
}

/// Every asset of the viewer. A test checks that it lists every file of the
/// folder and that every module import resolves to an entry.
pub static ASSETS: &[Asset] = assets![
    "index.html" => HTML,
    "viewer.css" => CSS,
    "main.js" => JS,
    "app-state.js" => JS,
    "constants.js" => JS,
    "hooks.js" => JS,
    "router.js" => JS,
    "api/auth.js" => JS,
    "api/client.js" => JS,
    "api/sse.js" => JS,
    "charts/axes.js" => JS,
    "charts/convergence.js" => JS,
    "charts/heatmap.js" => JS,
    "charts/pareto.js" => JS,
    "model/plan.js" => JS,
    "model/robot-state.js" => JS,
    "model/trace-model.js" => JS,
    "pages/compare.js" => JS,
    "pages/drift.js" => JS,
    "pages/file.js" => JS,
    "pages/job.js" => JS,
    "pages/jobs.js" => JS,
    "pages/play.js" => JS,
    "pages/sheet.js" => JS,
    "pages/source.js" => JS,
    "util/dom.js" => JS,
    "util/error.js" => JS,
    "util/num.js" => JS,
    "util/sleep.js" => JS,
    "views/events.js" => JS,
    "views/gantt.js" => JS,
    "views/gap-panel.js" => JS,
    "views/help.js" => JS,
    "views/job-result.js" => JS,
    "views/player.js" => JS,
    "views/quality.js" => JS,
    "views/robot-panel.js" => JS,
    "views/side-panel.js" => JS,
    "views/table.js" => JS,
    "views/widgets.js" => JS,
];

/// The ETag of each asset, in table order: `"` + 16 bytes of its SHA-256 in hex + `"`.
static ETAGS: LazyLock<Vec<String>> = LazyLock::new(|| {
    ASSETS
        .iter()
        .map(|a| {
            let digest = Sha256::digest(a.body);
            let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
            format!("\"{hex}\"")
        })
        .collect()
});

impl Asset {
    /// The content-hash entity tag, quoted.
    pub fn etag(&self) -> &'static str {
        let i = ASSETS.iter().position(|a| std::ptr::eq(a, self)).unwrap_or(0);
        ETAGS.get(i).map(String::as_str).unwrap_or("\"\"")
    }

    /// The body as text (every asset is UTF-8).
    pub fn text(&self) -> &'static str {
        std::str::from_utf8(self.body).unwrap_or("")
    }
}

/// The asset at `path` (below `/viewer/`), if any.
pub fn asset(path: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.path == path)
}

/// One static import (or re-export) of a JS module.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Import<'a> {
    /// The module specifier, without its quotes.
    pub specifier: &'a str,
    /// Where the specifier stands in the source, bytes, without its quotes.
    pub at: std::ops::Range<usize>,
}

/// The quoted string at the start of `text` (after blanks), as its content
/// and the content's offset in `text`.
fn quoted(text: &str) -> Option<(&str, usize)> {
    let start = text.len() - text.trim_start().len();
    let quote = text[start..].chars().next().filter(|c| *c == '\'' || *c == '"')?;
    let body = &text[start + 1..];
    body.find(quote).map(|end| (&body[..end], start + 1))
}

/// The static imports of a JS module: every statement that starts a line with
/// `import ` (`import x from '…';`, `import '…';`, over several lines too) or
/// `export {` / `export *` (re-exports). An import statement whose specifier
/// cannot be read is an error, so nothing escapes the asset checks.
pub fn imports(source: &str) -> Result<Vec<Import<'_>>, String> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let reexport = line.starts_with("export {") || line.starts_with("export *");
        if !(line.starts_with("import ") || reexport) {
            continue;
        }
        let end = source[start..]
            .find(';')
            .map(|e| start + e)
            .ok_or_else(|| format!("unterminated import at byte {start}"))?;
        let statement = &source[start..end];
        // `… from '…'`, else (a bare import) the string right after `import`.
        let (text, base) = match statement.rfind(" from") {
            Some(f) if quoted(&statement[f + 5..]).is_some() => (&statement[f + 5..], start + f + 5),
            _ if !reexport => (&statement["import".len()..], start + "import".len()),
            _ => return Err(format!("cannot read the re-export at byte {start}")),
        };
        let (specifier, at) =
            quoted(text).ok_or_else(|| format!("cannot read the import at byte {start}: {statement}"))?;
        out.push(Import { specifier, at: base + at..base + at + specifier.len() });
    }
    Ok(out)
}

/// Resolves a relative specifier (`./x.js`, `../a/b.js`) against the asset
/// path of the importing module; `None` for anything else.
pub fn resolve(from: &str, specifier: &str) -> Option<String> {
    if !(specifier.starts_with("./") || specifier.starts_with("../")) {
        return None;
    }
    let mut parts: Vec<&str> = from.split('/').collect();
    parts.pop();
    for seg in specifier.split('/') {
        match seg {
            "." => {}
            ".." => {
                parts.pop()?;
            }
            s => parts.push(s),
        }
    }
    Some(parts.join("/"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::{BTreeSet, HashSet};
    use std::path::Path;

    fn files(dir: &Path, base: &Path, out: &mut BTreeSet<String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                files(&p, base, out);
            } else if p.extension().is_some_and(|x| x != "rs") {
                out.insert(p.strip_prefix(base).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }

    #[test]
    fn the_table_lists_every_file_of_the_folder_once() {
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/http/viewer");
        let mut on_disk = BTreeSet::new();
        files(&base, &base, &mut on_disk);
        let listed: BTreeSet<String> = ASSETS.iter().map(|a| a.path.to_string()).collect();
        assert_eq!(listed.len(), ASSETS.len(), "a path is listed twice");
        assert_eq!(listed, on_disk);
    }

    #[test]
    fn every_import_resolves_to_an_asset_and_every_module_is_reachable() {
        let mut seen = HashSet::new();
        let mut todo = vec!["main.js".to_string()];
        while let Some(path) = todo.pop() {
            if !seen.insert(path.clone()) {
                continue;
            }
            let a = asset(&path).unwrap_or_else(|| panic!("{path} is imported but not in the table"));
            for import in imports(a.text()).unwrap_or_else(|e| panic!("{path}: {e}")) {
                let spec = import.specifier;
                let target = resolve(&path, spec).unwrap_or_else(|| panic!("{path}: {spec} is not relative"));
                todo.push(target);
            }
        }
        for a in ASSETS.iter().filter(|a| a.path.ends_with(".js")) {
            assert!(seen.contains(a.path), "{} is never imported", a.path);
            assert_eq!(a.content_type, JS);
            assert!(a.text().starts_with("// @ts-check"), "{} is not type-checked", a.path);
        }
    }

    #[test]
    fn etags_follow_the_content() {
        let tags: HashSet<&str> = ASSETS.iter().map(Asset::etag).collect();
        assert_eq!(tags.len(), ASSETS.len());
        let tag = asset("main.js").unwrap().etag();
        assert_eq!(tag.len(), 34);
        assert!(tag.starts_with('"') && tag.ends_with('"'));
    }

    #[test]
    fn imports_and_resolution() {
        let src = "// @ts-check\nimport { a } from './x.js';\nimport './side.js';\nexport { b } from \"../y.js\";\n  import('no');\nimport {\n  c,\n  d,\n} from '../z.js';\nexport function from() {}\n";
        let found = imports(src).unwrap();
        let specs: Vec<&str> = found.iter().map(|i| i.specifier).collect();
        assert_eq!(specs, vec!["./x.js", "./side.js", "../y.js", "../z.js"]);
        assert!(found.iter().all(|i| &src[i.at.clone()] == i.specifier));
        assert!(imports("import { a } from x;\n").is_err(), "an unquoted specifier is an error");
        assert!(imports("import {\n  a,\n").is_err(), "an unterminated import is an error");
        assert_eq!(resolve("pages/job.js", "../api/client.js").as_deref(), Some("api/client.js"));
        assert_eq!(resolve("main.js", "./util/dom.js").as_deref(), Some("util/dom.js"));
        assert_eq!(resolve("main.js", "../x.js"), None);
        assert_eq!(resolve("main.js", "x.js"), None);
    }
}
